"""The former home of `baldwin.experiments.baselines`, kept so that `from baldwin.baselines import ...` still works."""

from baldwin.experiments.baselines import *  # noqa: F401,F403
