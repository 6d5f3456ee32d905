"""The scales of a reproduction (`baldwin reproduce --scale`): how many trials, generations and
individuals each scenario's campaign has, and the test seeds its elites meet afterwards."""

from __future__ import annotations

from dataclasses import dataclass

from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import CampaignConfig
from baldwin.evolve.ga import GAConfig
from baldwin.protocol import TEST_SEEDS


@dataclass(frozen=True)
class Scale:
    trials: int
    generations: int
    population: int
    test_seeds: str = TEST_SEEDS

    def campaign(self, seed: int) -> CampaignConfig:
        return CampaignConfig(trials=self.trials, generations=self.generations, seed=seed)

    def ga(self) -> GAConfig:
        return GAConfig(population=self.population)


SCALES = {
    "full": Scale(10, 50, 100),  # the thesis's 10 x 50 x 100, on its 30 test seeds
    "quick": Scale(5, 20, 40),
}
"""--scale NAME -> its scale."""


def scale_of(name: str) -> Scale:
    """The scale called `name`, refused with the names there are."""
    if name not in SCALES:
        raise BaldwinError(f"--scale must be one of {', '.join(SCALES)}, got {name!r}")
    return SCALES[name]


REPRODUCED = ("a", "b")
"""The scenarios `reproduce --scenario both` runs."""


def reproduced_scenarios(choice: str) -> tuple[str, ...]:
    """`--scenario a`, `b` or `both` -> the scenarios to reproduce, in order."""
    if choice == "both":
        return REPRODUCED
    if choice not in REPRODUCED:
        raise BaldwinError(f"--scenario must be a, b or both, got {choice!r}")
    return (choice,)
