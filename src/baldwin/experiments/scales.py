"""The scales of a reproduction (`baldwin reproduce --scale`): how many trials, generations and
individuals each scenario's campaign has, and the test seeds its elites meet afterwards."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from baldwin.config import EvolutionConfig, ScenarioConfig, load_scenario
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import CampaignConfig
from baldwin.evolve.ga import GAConfig
from baldwin.experiments.protocol import TEST_SEEDS


@dataclass(frozen=True)
class Scale:
    trials: int
    generations: int
    population: int
    test_seeds: str = TEST_SEEDS

    def campaign(self, seed: int) -> CampaignConfig:
        return CampaignConfig(trials=self.trials, generations=self.generations, seed=seed)

    def ga(self, scenario: ScenarioConfig | None = None) -> GAConfig:
        """The GA of this scale: the scenario's [evolution] settings (the thesis's without one) at this
        scale's population."""
        evolution = scenario.evolution if scenario is not None else EvolutionConfig()
        return GAConfig.from_evolution(evolution, population=self.population)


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


def reproduced_scenarios(choice: str) -> tuple[tuple[str, ScenarioConfig], ...]:
    """`--scenario a`, `b`, `both`, a shipped task's name or a TOML file -> (run directory name,
    scenario config) of each scenario to reproduce, in order, every one loaded (and checked) before
    any work."""
    if choice == "both":
        return tuple((name, load_scenario(name)) for name in REPRODUCED)
    if not choice.strip():
        raise BaldwinError("--scenario is empty: give a, b, both, a shipped task's name or a scenario TOML file")
    return ((Path(choice).stem if choice.endswith(".toml") else choice, load_scenario(choice)),)
