"""The former home of `baldwin.config.genome`, kept so that `from baldwin.genome import ...` still works."""

from baldwin.config.genome import *  # noqa: F401,F403
