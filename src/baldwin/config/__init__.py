"""Configuration: the validated scenario records (TOML in, clear errors out) and what they are built from.

`scenario.py` holds the records and their loading, `sections.py` the sections every scenario shares,
`ranges.py` the numeric ranges of Table 4.5, `genome.py` the genome layouts (the contract between
learner, kernels and GA) and `thesis.py` the thesis's own numbers. `baldwin.config` re-exports the
scenario records, so `from baldwin.config import load_scenario` reads as before.
"""

from baldwin.config.scenario import *  # noqa: F401,F403
