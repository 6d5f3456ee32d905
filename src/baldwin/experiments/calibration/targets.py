"""The thesis's shared numbers per scenario, and the distance of a campaign to them: the eight of
Tables 4.1 / 4.3, and for Scenario A the twelve medians of Table 4.11.

A target is a statistic over the population of one generation (maximum, mean and minimum fitness,
success rate in per cent), averaged over the GA trials, in generation 1 or in the campaign's last
generation (the thesis's generation 50). Its distance term is ((got - aim) / tolerance)^2, with
aim and tolerance the centre and half-width of the agreement band of `baldwin.config.thesis` (the one
record of the thesis's numbers): the thesis value ± the project's agreement tolerance, except Scenario B's
generation-1 success, 0.7 % in the thesis but accepted anywhere in [0.2 %, 2 %] (aim 1.1 ± 0.9).

A behaviour target is the median, over the last-generation elites' lifetimes on the behaviour seeds,
of one action's decisions in one phase. Its distance term is (log((got + 1) / (thesis + 1)) /
log(factor))^2: one unit at the agreement factor of `baldwin.config.thesis` (2 for WAIT, 3 for SEARCH
and CAPTURE), so that a median off by the same factor costs the same whatever its size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from baldwin.config.thesis import BEHAVIOUR, BEHAVIOUR_A, BEHAVIOUR_FACTORS, STATISTICS, TOLERANCES, TRAINING_ROWS
from baldwin.experiments.seeds import DEVELOPMENT

GROUPS = ("gen1", "last", "behaviour")
OBJECTIVE = ("sum over the training targets of ((got - aim) / tolerance)^2, aim = the thesis value "
             "(Scenario B generation-1 success: the centre 1.1 % of the accepted band [0.2 %, 2 %]); "
             "Scenario A adds, over Table 4.11's twelve medians, (log((got + 1) / (thesis + 1)) / log(factor))^2")
BEHAVIOUR_SEEDS = DEVELOPMENT[:30]
"""Simulation seeds on which the behaviour targets run each trial's last elite: as many as the test
protocol's, from the development range (7000-7029), so that calibrating does not tune to the test."""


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
    log: bool = False
    """A behaviour target: the tolerance is a factor, and the distance is measured in log ratios."""

    @property
    def centre(self) -> float:
        return self.thesis if self.aim is None else self.aim

    @property
    def group(self) -> str:
        return self.name.split("_")[0]

    def tolerances(self, got: float) -> float:
        """Signed distance from the aim in tolerances."""
        if self.log:
            return math.log((got + 1) / (self.centre + 1)) / math.log(self.tolerance)
        return (got - self.centre) / self.tolerance

    def within(self, got: float) -> bool:
        if self.log:  # the agreement factor on the median itself
            return self.centre / self.tolerance <= got <= self.centre * self.tolerance
        return abs(got - self.centre) <= self.tolerance * (1 + 1e-12)

    def to_dict(self) -> dict:
        return {"name": self.name, "thesis": self.thesis, "aim": self.centre, "tolerance": self.tolerance,
                "tolerance_stated": self.stated, **({"log": True} if self.log else {})}


MIN_FITNESS_SCALE = 0.10
"""Tolerance of a statistic baldwin.config.thesis gives no band for (min fitness): the project's ±0.10,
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
    made += [Target(behaviour_name(phase, action), row[action][2], BEHAVIOUR_FACTORS[action], log=True)
             for phase, row in BEHAVIOUR.get(scenario, {}).items() for action in row]
    return tuple(made)


def behaviour_name(phase: int, action: str) -> str:
    """The target of Table 4.11's median of `action` decisions in phase `phase` (from 1)."""
    return f"behaviour_p{phase}_{action.lower()}"


def behaviour_stats(per_phase: dict[str, np.ndarray]) -> dict[str, float]:
    """The behaviour statistics from each action's decisions per lifetime and phase, (lifetimes, phases)."""
    return {behaviour_name(phase, action): float(np.median(per_phase[action][:, phase - 1]))
            for phase, row in BEHAVIOUR_A.items() for action in row}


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
    return {**parts, "total": sum(parts.values())}


def residuals(stats: dict[str, float], targets: tuple[Target, ...]) -> list[dict]:
    """Per target: the value, its residual to the thesis (target units) and to the aim (tolerances)."""
    return [{**t.to_dict(), "value": stats[t.name], "residual": stats[t.name] - t.thesis,
             "residual_tolerances": t.tolerances(stats[t.name]), "within": t.within(stats[t.name])}
            for t in targets]
