"""Where a population's decisions fall among the three β zones of the exploration schedule.

The kernels count, per lifetime and phase, the decisions taken with the schedule's input below
en_1 (β_1), between en_1 and en_2 (β_2) and above en_2 (β_3) (eqs. 1.4 / 3.2). A task whose random
generation never visits a zone cannot evolve that zone's temperature: calibration requires every
zone to hold at least MIN_SHARE of a random generation's decisions.
"""

from __future__ import annotations

ZONE_COLUMNS = {"below_en1": "BETA_BELOW_EN1", "en1_en2": "BETA_EN1_EN2", "above_en2": "BETA_ABOVE_EN2"}
MIN_SHARE = 0.05


def has_zone_counts(count_names) -> bool:
    return set(ZONE_COLUMNS.values()) <= set(count_names)


def beta_zone_shares(result) -> dict[str, float]:
    """Share of all decisions of a PopulationResult (every lifetime and phase) in each β zone."""
    if not has_zone_counts(result.count_names):
        raise ValueError(f"the lifetimes carry no β-zone counts ({', '.join(ZONE_COLUMNS.values())})")
    totals = {zone: float(result.counts[..., result.count_names.index(column)].sum())
              for zone, column in ZONE_COLUMNS.items()}
    decisions = sum(totals.values())
    return {zone: (count / decisions if decisions else 0.0) for zone, count in totals.items()}
