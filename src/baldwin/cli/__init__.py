"""The `baldwin` command (`app.py`) and the options its commands share (`options.py`)."""

from baldwin.cli.app import app, main  # noqa: F401  (the console script is baldwin.cli:main)
