"""Optimizers in ask/tell form, the thesis's GA one of them (docs/optimizers.md).

A campaign (campaign.py) evaluates a generation, `tell`s the optimizer its fitness and `ask`s it for
the next generation with that generation's key. Every optimizer starts from the same random first
generation (`GenomeLayout.random`) and puts the best `GAConfig.n_elite` genomes of a generation,
unchanged, first in the next one, so a generation's elite is the best genome seen so far under a
fixed training seed, and every optimizer runs exactly the GA's lifetimes (the campaign reuses the
carried elites' lifetimes, as it does the GA's). They differ in how they propose the rest:

    ga             offspring and immigrants (ga.py: 2.3.1, 2.3.4, eqs. 2.5, 2.6)
    random-search  fresh random genomes from the first generation's distribution
    cmaes          samples of CMA-ES with margin (the cmaes package's CMAwM: the hidden-unit genes
                   are integers) on the genes scaled to [0, 1] by their ranges

An optimizer's state is whatever `tell` returns. The GA and random search keep none beyond the
next generation, which the store holds. CMA-ES's state (its mean, step size, covariance, paths and
its margin's corrections) is rebuilt on resume by `restore`, which replays its tells from the stored
generations: `ask` reseeds CMA-ES's generator from the generation's key, so a replay draws every
sample again bit for bit, and `restore` refuses a store whose samples the replay does not give.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from baldwin import rng
from baldwin.config.evolution import OPTIMIZERS
from baldwin.config.genome import GenomeLayout
from baldwin.errors import BaldwinError
from baldwin.evolve.ga import GAConfig, next_population, ranking

WORST = 1e300
"""What CMA-ES (a minimiser of -fitness) is told for a non-finite fitness: worse than any finite one."""


@dataclass(frozen=True)
class Told:
    """A generation and its fitness: what an optimizer is told."""

    population: np.ndarray
    fitness: np.ndarray


class Optimizer:
    """The interface: `tell` a generation's fitness, `ask` for the next generation."""

    name = ""

    def __init__(self, layout: GenomeLayout, ga: GAConfig):
        self.layout, self.ga = layout, ga

    def tell(self, state: Any, population: np.ndarray, fitness: np.ndarray) -> Any:
        """The state after an evaluated generation (`state` None before the first)."""
        return Told(population, fitness)

    def ask(self, state: Any, key: int) -> np.ndarray:
        """The next generation, (population, genes): the elites first, then the proposals."""
        raise NotImplementedError

    def restore(self, history: Iterable[tuple[np.ndarray, np.ndarray]], keys: list[int], pending: np.ndarray) -> Any:
        """The state in which a stopped campaign resumes: after the last stored generation's tell
        and the ask that made `pending`, the next generation the store holds. `history` gives every
        stored (population, fitness) in order, `keys` the key each one's ask had. Stateless
        optimizers read nothing."""
        return None

    def elites(self, told: Told) -> np.ndarray:
        return told.population[ranking(told.fitness)[: self.ga.n_elite]]


class GeneticAlgorithm(Optimizer):
    """The thesis's GA (ga.py): elites, offspring of the best parents, random immigrants."""

    name = "ga"

    def ask(self, state: Told, key: int) -> np.ndarray:
        return next_population(self.layout, self.ga, state.population, state.fitness, key)


class RandomSearch(Optimizer):
    """Fresh random genomes each generation beside the elites: what evolution adds is measured
    against it at the GA's number of lifetimes."""

    name = "random-search"

    def ask(self, state: Told, key: int) -> np.ndarray:
        fresh = self.layout.random(rng.derive_key(key, "random-search"), self.ga.population - self.ga.n_elite)
        return np.concatenate([self.elites(state), fresh])


@dataclass
class _CMAState:
    """CMA-ES and its last ask: what it will be told about (its own encoding of each sample)."""

    cma: Any
    asked: np.ndarray | None = None
    told: Told | None = None


class CMAES(Optimizer):
    """CMA-ES with margin on the free genes (those whose range is not one value), each scaled to
    [0, 1]; it starts at the first generation's best genome with step size `GAConfig.cmaes_sigma`
    and samples population - n_elite genomes a generation."""

    name = "cmaes"

    def __init__(self, layout: GenomeLayout, ga: GAConfig):
        super().__init__(layout, ga)
        self.free = np.flatnonzero(layout.high > layout.low)
        self.span = (layout.high - layout.low)[self.free]
        self.n_samples = ga.population - ga.n_elite
        if self.n_samples < 2:
            raise BaldwinError(f"--optimizer cmaes needs at least 2 samples a generation: --population "
                               f"{ga.population} with {ga.n_elite} elites leaves {self.n_samples}")

    def _scaled(self, genomes: np.ndarray) -> np.ndarray:
        return (genomes[..., self.free] - self.layout.low[self.free]) / self.span

    def _genomes(self, scaled: np.ndarray) -> np.ndarray:
        genomes = np.tile(self.layout.low, (len(scaled), 1))
        values = self.layout.low[self.free] + scaled * self.span
        integer = self.layout.integer[self.free]
        values[:, integer] = np.round(values[:, integer])
        genomes[:, self.free] = np.clip(values, self.layout.low[self.free], self.layout.high[self.free])
        return genomes

    def _start(self, told: Told) -> Any:
        from cmaes import CMAwM

        best = self._scaled(told.population[ranking(told.fitness)[0]])
        bounds = np.tile([0.0, 1.0], (len(self.free), 1))
        steps = np.where(self.layout.integer[self.free], 1.0 / self.span, 0.0)
        return CMAwM(mean=best, sigma=self.ga.cmaes_sigma, bounds=bounds, steps=steps, seed=0,
                     population_size=self.n_samples, n_max_resampling=0)  # a sample out of bounds is clipped

    def tell(self, state: _CMAState | None, population: np.ndarray, fitness: np.ndarray) -> _CMAState:
        told = Told(population, fitness)
        if state is None:  # the shared random first generation: CMA-ES starts at its best
            return _CMAState(self._start(told), told=told)
        values = np.where(np.isfinite(fitness), -fitness, WORST)[self.ga.n_elite:]
        state.cma.tell([(x, float(v)) for x, v in zip(state.asked, values)])
        return _CMAState(state.cma, told=told)

    def ask(self, state: _CMAState, key: int) -> np.ndarray:
        state.cma.reseed_rng(rng.derive_key(key, "cmaes") & 0xFFFFFFFF)
        drawn = [state.cma.ask() for _ in range(self.n_samples)]
        state.asked = np.array([told for _, told in drawn])
        samples = self._genomes(np.array([shown for shown, _ in drawn]))
        return np.concatenate([self.elites(state.told), samples])

    def restore(self, history, keys, pending) -> _CMAState:
        state = None
        asked = None
        for generation, (population, fitness) in enumerate(history):
            if asked is not None and not np.array_equal(asked, population):
                raise _replay_differs(generation)
            state = self.tell(state, population, fitness)
            asked = self.ask(state, keys[generation])
        if not np.array_equal(asked, pending):
            raise _replay_differs(len(keys))
        return state


def _replay_differs(generation: int) -> BaldwinError:
    return BaldwinError(f"CMA-ES's replay of its samples differs from the stored generation {generation + 1} "
                        "(a store made by another version of cmaes or baldwin?): evolve into a new --out")


OPTIMIZER_CLASSES = {cls.name: cls for cls in (GeneticAlgorithm, CMAES, RandomSearch)}
assert tuple(OPTIMIZER_CLASSES) == OPTIMIZERS


def optimizer_for(layout: GenomeLayout, ga: GAConfig) -> Optimizer:
    """The optimizer `ga.optimizer` names, over `layout`'s genes."""
    if ga.optimizer not in OPTIMIZER_CLASSES:
        raise BaldwinError(f"--optimizer must be one of {', '.join(OPTIMIZERS)}, got {ga.optimizer!r}")
    return OPTIMIZER_CLASSES[ga.optimizer](layout, ga)
