"""The simulation seeds of each purpose, in ranges kept apart so that no claim is tested on seeds
something was tuned on (docs/assumptions.md [T-seeds]; tests/test_seed_ranges.py holds them apart).

  PROTOCOL      1000-1029  the thesis's test seeds (4.2.1): the first and last elites, and the
                           baselines and policies compared with them
  DEVELOPMENT   7000-7999  tuning and diagnostics: calibration's behaviour targets and constraints,
                           the task-design and learnability checks, the measurements the docs cite
  CONFIRMATORY  9000-9029  reserved for the project's own confirmatory claims; nothing tunes on them

Training seeds are no range: a campaign's are 63-bit hashes of (campaign seed, scenario, trial,
generation, "training", k) (evolve/campaign.py: training_seeds), so one falls in the 2,060 seeds
above with a chance of about 2e-16; the test checks that none of a full-scale campaign's does.
"""

from __future__ import annotations

PROTOCOL = range(1000, 1030)
DEVELOPMENT = range(7000, 8000)
CONFIRMATORY = range(9000, 9030)
RANGES = {"protocol": PROTOCOL, "development": DEVELOPMENT, "confirmatory": CONFIRMATORY}


def span(seeds: range) -> str:
    """'1000-1029': a range of seeds as `--seeds` reads it."""
    return f"{seeds[0]}-{seeds[-1]}"
