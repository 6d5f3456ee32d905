"""The eight shared numbers of Tables 4.1 / 4.3 per scenario, and the distance of a campaign to them.

A target is a statistic over the population of one generation (maximum, mean and minimum fitness,
success rate in per cent), averaged over the GA trials, in generation 1 or in the campaign's last
generation (the thesis's generation 50). Its distance term is ((got - aim) / tolerance)^2, with
aim and tolerance the centre and half-width of the agreement band of `baldwin.config.thesis` (the one
record of the thesis's numbers): the thesis value ± the issue's tolerance, except Scenario B's
generation-1 success, 0.7 % in the thesis but accepted anywhere in [0.2 %, 2 %] (aim 1.1 ± 0.9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from baldwin.config.thesis import STATISTICS, TOLERANCES, TRAINING_ROWS

GROUPS = ("gen1", "last")
OBJECTIVE = ("sum over the eight targets of ((got - aim) / tolerance)^2; aim = the thesis value "
             "(Scenario B generation-1 success: the centre 1.1 % of the accepted band [0.2 %, 2 %])")


@dataclass(frozen=True)
class Target:
    name: str
    """`gen1_max`, ..., `last_success`: generation group and statistic."""
    thesis: float
    """The thesis's value (fitness, or success in per cent)."""
    tolerance: float
    """One unit of the distance, in the target's units."""
    aim: float | None = None
    """Where the distance is measured from, when not the thesis value (a band's centre)."""
    stated: bool = True
    """Whether the tolerance is an agreement band of baldwin.config.thesis (else only the distance's scale)."""

    @property
    def centre(self) -> float:
        return self.thesis if self.aim is None else self.aim

    @property
    def group(self) -> str:
        return self.name.split("_")[0]

    def tolerances(self, got: float) -> float:
        """Signed distance from the aim in tolerances."""
        return (got - self.centre) / self.tolerance

    def within(self, got: float) -> bool:
        return abs(got - self.centre) <= self.tolerance * (1 + 1e-12)

    def to_dict(self) -> dict:
        return {"name": self.name, "thesis": self.thesis, "aim": self.centre, "tolerance": self.tolerance,
                "tolerance_stated": self.stated}


MIN_FITNESS_SCALE = 0.10
"""Tolerance of a statistic baldwin.config.thesis gives no band for (min fitness): the issue's ±0.10,
used as the distance's scale (`stated` false)."""


def _targets(scenario: str) -> tuple[Target, ...]:
    """The thesis's training rows and agreement bands (baldwin.config.thesis) as distance terms."""
    made = []
    for group, generation in zip(GROUPS, sorted(TRAINING_ROWS[scenario])):
        for statistic in STATISTICS:
            thesis = TRAINING_ROWS[scenario][generation][statistic]
            band = TOLERANCES[scenario][generation].get(statistic)
            if band is None:
                made.append(Target(f"{group}_{statistic}", thesis, MIN_FITNESS_SCALE, stated=False))
                continue
            centre, half = (band[0] + band[1]) / 2, round((band[1] - band[0]) / 2, 10)
            made.append(Target(f"{group}_{statistic}", thesis, half, None if math.isclose(centre, thesis) else centre))
    return tuple(made)


TARGETS: dict[str, tuple[Target, ...]] = {scenario: _targets(scenario) for scenario in ("a", "b")}


def generation_stats(rows: Iterable[tuple], last_generation: int) -> dict[str, float]:
    """The eight statistics from (trial, generation, max, mean, min, success rate) rows
    (generations from 0), each averaged over the trials; success in per cent."""
    stats = {}
    rows = list(rows)
    for group, generation in (("gen1", 0), ("last", last_generation)):
        chosen = np.array([r[2:6] for r in rows if r[1] == generation], dtype=float)
        if len(chosen) == 0:
            raise ValueError(f"no trial reached generation {generation + 1}")
        means = chosen.mean(axis=0)
        for statistic, value in zip(STATISTICS, means):
            stats[f"{group}_{statistic}"] = float(100 * value if statistic == "success" else value)
    return stats


def distances(stats: dict[str, float], targets: tuple[Target, ...]) -> dict[str, float]:
    """The objective (`total`) and its generation-1 and last-generation parts."""
    parts = {group: 0.0 for group in GROUPS}
    for target in targets:
        parts[target.group] += target.tolerances(stats[target.name]) ** 2
    return {**parts, "total": parts["gen1"] + parts["last"]}


def residuals(stats: dict[str, float], targets: tuple[Target, ...]) -> list[dict]:
    """Per target: the value, its residual to the thesis (target units) and to the aim (tolerances)."""
    return [{**t.to_dict(), "value": stats[t.name], "residual": stats[t.name] - t.thesis,
             "residual_tolerances": t.tolerances(stats[t.name]), "within": t.within(stats[t.name])}
            for t in targets]
