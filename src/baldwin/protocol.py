"""The former home of `baldwin.experiments.protocol`, kept so that `from baldwin.protocol import ...` still works."""

from baldwin.experiments.protocol import *  # noqa: F401,F403
