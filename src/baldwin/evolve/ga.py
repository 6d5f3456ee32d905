"""The thesis's genetic algorithm (2.3.1, 2.3.4) in ask/tell form with explicit state and RNG.

A generation is evaluated, then `next_population` builds the next one:

    elite      the best 10 % copied unchanged                                   (2.3.1)
    offspring  70 %: two parents drawn uniformly from the best 40 %, uniform
               crossover (each gene 50/50), then additive Gaussian mutation
               x' = clamp(x + N(0, sigma^2)), sigma = s (max - min)               (eqs. 2.5, 2.6)
    immigrants 20 %: random genomes                                             (2.3.1)

Discrete genes (hidden-unit counts) mutate by a step of +-1 with probability s (their block's
`mutation_scale`), clamped to their range. Non-finite fitness ranks below every finite one and
ties keep index order, so the result is a pure function of (population, fitness, key).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np

from baldwin import rng
from baldwin.config import EvolutionConfig
from baldwin.config.genome import GenomeLayout


@dataclass(frozen=True)
class GAConfig:
    """How a campaign evolves: its optimizer and the population structure of 2.3.1 (each generation
    keeps its elites, breeds children of the best parents and takes in random immigrants). A
    scenario's [evolution] section gives every value (`from_evolution`)."""

    population: int = 100
    """Individuals per generation."""
    elite_fraction: float = 0.10
    """Best share copied unchanged."""
    parent_fraction: float = 0.40
    """Best share that parents are drawn from."""
    immigrant_fraction: float = 0.20
    """Share of fresh random genomes."""
    crossover: str = "uniform"
    """'uniform' (2.3.4) or 'none'."""
    optimizer: str = "ga"
    """Who proposes each generation: the thesis's GA, CMA-ES or random search."""
    learning: str = "on"
    """Lifetime learning: on (the thesis's), off (learning rates held at 0) or lamarckian (the weights a
    training lifetime ends with written back into the genome; the GA only)."""
    cmaes_sigma: float = 0.1
    """CMA-ES's initial step size, a fraction of every gene's range."""

    ADDED = ("crossover", "optimizer", "learning", "cmaes_sigma")
    """Fields added after runs were stored: kept out of the stored config at their defaults."""

    @classmethod
    def from_evolution(cls, evolution: EvolutionConfig, population: int | None = None,
                       optimizer: str | None = None, learning: str | None = None) -> "GAConfig":
        """A scenario's [evolution] settings, with what the command line chose instead (None: the section's)."""
        values = {f.name: getattr(evolution, f.name) for f in fields(cls)}
        chosen = {"population": population, "optimizer": optimizer, "learning": learning}
        values.update({k: v for k, v in chosen.items() if v is not None})
        return cls(**values)

    def stored(self) -> dict:
        """The record as a run's config keeps it (the added fields only where they are not the default)."""
        values = asdict(self)
        return {k: v for k, v in values.items() if not (k in self.ADDED and v == getattr(GAConfig, k))}

    @property
    def n_elite(self) -> int:
        return int(round(self.elite_fraction * self.population))

    @property
    def n_immigrants(self) -> int:
        return int(round(self.immigrant_fraction * self.population))

    @property
    def n_offspring(self) -> int:
        return self.population - self.n_elite - self.n_immigrants

    @property
    def n_parents(self) -> int:
        return max(1, int(round(self.parent_fraction * self.population)))


def ranking(fitness: np.ndarray) -> np.ndarray:
    """Indices from best to worst; non-finite fitness last; equal fitness in index order."""
    score = np.where(np.isfinite(fitness), fitness, -np.inf)
    return np.argsort(-score, kind="stable")


def mutate(layout: GenomeLayout, genomes: np.ndarray, key: int) -> np.ndarray:
    """Additive Gaussian mutation of the continuous genes (eqs. 2.5, 2.6), +-1 steps of the discrete."""
    n, size = genomes.shape
    sigma = layout.mutation_scale * (layout.high - layout.low)  # eq. 2.6
    noise = rng.normals(rng.derive_key(key, "gauss"), n * size).reshape(n, size) * sigma
    u = rng.uniforms(rng.derive_key(key, "steps"), 2 * n * size).reshape(2, n, size)
    step = np.where(u[0] < layout.mutation_scale, np.where(u[1] < 0.5, -1.0, 1.0), 0.0)
    mutated = genomes + np.where(layout.integer, step, noise)  # eq. 2.5 before the clamp
    return np.clip(mutated, layout.low, layout.high)


def crossover(parents_a: np.ndarray, parents_b: np.ndarray, key: int, kind: str = "uniform") -> np.ndarray:
    """Uniform crossover: each gene from either parent with probability 1/2 (2.3.4); 'none': the first parent."""
    if kind == "none":
        return parents_a.copy()
    take_a = rng.uniforms(key, parents_a.size).reshape(parents_a.shape) < 0.5
    return np.where(take_a, parents_a, parents_b)


def next_population(layout: GenomeLayout, ga: GAConfig, population: np.ndarray, fitness: np.ndarray,
                    key: int) -> np.ndarray:
    """The next generation from an evaluated one; rows: elites, offspring, immigrants."""
    if population.shape != (ga.population, layout.size) or fitness.shape != (ga.population,):
        raise ValueError("population and fitness do not match the GA configuration")
    order = ranking(fitness)
    elite = population[order[: ga.n_elite]]
    pool = population[order[: ga.n_parents]]
    picks = rng.uniforms(rng.derive_key(key, "parents"), 2 * ga.n_offspring)
    index = np.minimum((picks * len(pool)).astype(np.int64), len(pool) - 1).reshape(2, ga.n_offspring)
    children = crossover(pool[index[0]], pool[index[1]], rng.derive_key(key, "crossover"), ga.crossover)
    offspring = mutate(layout, children, rng.derive_key(key, "mutation"))
    immigrants = layout.random(rng.derive_key(key, "immigrants"), ga.n_immigrants)
    return np.concatenate([elite, offspring, immigrants])
