"""`[evolution]`: how learners are evolved, as data: the optimizer, the GA's population structure
(2.3.1), its crossover (2.3.4) and, under `[evolution.genes.NAME]`, the range and mutation scale of
any gene block (Table 4.5, eq. 2.6). Every key defaults to the thesis's value, and a section at its
defaults is not serialised, so a scenario without one keeps its stored config and hash."""

from __future__ import annotations

from typing import Any, ClassVar, Literal

from pydantic import Field, model_validator

from baldwin.config.genome import BLOCK_NAMES, LAYOUT_A
from baldwin.config.ranges import number
from baldwin.config.sections import Name, Section

OPTIMIZERS = ("ga", "cmaes", "random-search")
"""The optimizers `[evolution] optimizer` and `baldwin evolve --optimizer` take (evolve/optimizers.py)."""
CROSSOVERS = ("uniform", "none")
LEARNING = ("on", "off", "lamarckian")
"""What lifetime learning does (`[evolution] learning`, `baldwin evolve --learning`)."""
MIN_POPULATION = 5
MAX_POPULATION = 1_000_000
MAX_RANGE = 1000.0
"""Largest magnitude of a gene range's bound (a weight of 1000 saturates every tanh)."""

THESIS_RANGES = {block.name: block for block in LAYOUT_A.blocks}
"""Every block's thesis range and mutation scale (the same in both world kinds)."""


class GeneRange(Section):
    """`[evolution.genes.NAME]`: the range and mutation scale of gene block NAME (`gamma`, `alpha1`,
    ..., `actor_w1`, ...); a key left out keeps the thesis's value."""

    low: number(-MAX_RANGE, MAX_RANGE) | None = None
    """Least value of the block's genes: where the first generation and the immigrants are drawn
    from and mutation is clamped to (default: Table 4.5's)."""
    high: number(-MAX_RANGE, MAX_RANGE) | None = None
    """Greatest value of the block's genes (default: Table 4.5's)."""
    mutation_scale: number(0, 1) | None = None
    """s of eq. 2.6, sigma = s (high - low); for the hidden-unit counts the probability of a +-1
    step (default: 2.3.4's)."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {"low": None, "high": None, "mutation_scale": None}


class EvolutionConfig(Section):
    """`[evolution]`: the optimizer and the GA's settings (2.3.1, 2.3.4), each defaulting to the thesis's."""

    optimizer: Literal[OPTIMIZERS] = "ga"
    """Who proposes each generation: 'ga', the thesis's genetic algorithm (2.3); 'cmaes', CMA-ES with
    margin (the cmaes package's CMAwM) on the genes scaled to their ranges; 'random-search', fresh
    random genomes (docs/optimizers.md). Every optimizer keeps the best elite_fraction of a generation
    unchanged in the next."""
    learning: Literal[LEARNING] = "on"
    """Lifetime learning: 'on', the thesis's hybrid (learning changes a lifetime's copy of the weights,
    never the genome: Baldwinian); 'off', the four learning rates held at 0 in every lifetime (the
    evolved initial weights are the policy); 'lamarckian', on, and the weights a training lifetime
    ends with are written back into the genome before selection (the GA only; docs/assumptions.md
    [learning-arms])."""
    population: number(MIN_POPULATION, MAX_POPULATION, integer=True) = 100
    """Individuals per generation (thesis, 2.3.1: 100; `--population` and `reproduce --scale` set their own)."""
    elite_fraction: number(0, 1) = 0.10
    """Share of a generation copied unchanged into the next, best first (thesis, 2.3.1: 10 %)."""
    parent_fraction: number(0, 1, low_open=True) = 0.40
    """With the GA: the best share that parents are drawn from (thesis, 2.3.1: 40 %)."""
    immigrant_fraction: number(0, 1) = 0.20
    """With the GA: the share of fresh random genomes (thesis, 2.3.1: 20 %)."""
    crossover: Literal[CROSSOVERS] = "uniform"
    """With the GA: 'uniform' takes each gene from either parent with probability 1/2 (2.3.4);
    'none' makes a child a copy of its first parent before mutation."""
    cmaes_sigma: number(0, 1, low_open=True) = 0.1
    """With CMA-ES: the initial step size, as a fraction of every gene's range (not in the thesis:
    docs/assumptions.md [cmaes])."""
    genes: dict[Name, GeneRange] = Field(default_factory=dict)
    """Per gene block, its range and mutation scale."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {}
    """Every key at its default (set below, from the fields)."""

    @model_validator(mode="after")
    def _consistent(self) -> EvolutionConfig:
        if self.learning == "lamarckian" and self.optimizer != "ga":
            raise ValueError(f"evolution: learning = 'lamarckian' writes learned weights back for the GA to breed "
                             f"from; it does not combine with optimizer = {self.optimizer!r}")
        if self.elite_fraction + self.immigrant_fraction > 1:
            raise ValueError(f"evolution: elite_fraction + immigrant_fraction = "
                             f"{self.elite_fraction + self.immigrant_fraction:g} leaves no room for offspring: "
                             "their sum must be at most 1")
        for name, given in self.genes.items():
            if name not in THESIS_RANGES:
                raise ValueError(f"evolution.genes.{name}: unknown gene block (known: {', '.join(BLOCK_NAMES)})")
            block = THESIS_RANGES[name]
            low = block.low if given.low is None else given.low
            high = block.high if given.high is None else given.high
            first, last = block.domain
            for key, value in (("low", low), ("high", high)):
                if not first <= value <= last:
                    raise ValueError(f"evolution.genes.{name}.{key} = {value:g}: {name} must lie in "
                                     f"[{first:g}, {last:g}]")
                if block.integer and value != int(value):
                    raise ValueError(f"evolution.genes.{name}.{key} = {value:g}: {name} counts units, so "
                                     "its bounds must be integers")
            if low > high:
                raise ValueError(f"evolution.genes.{name}: low = {low:g} is above high = {high:g}"
                                 + ("" if given.low is not None and given.high is not None
                                    else f" (the thesis's {'high' if given.high is None else 'low'} of {name})"))
        return self

    @property
    def ranges(self) -> tuple[tuple[str, float | None, float | None, float | None], ...]:
        """(block, low, high, mutation_scale) of every block given, in genome order (`GenomeLayout`)."""
        return tuple((name, g.low, g.high, g.mutation_scale) for name in BLOCK_NAMES
                     if (g := self.genes.get(name)) is not None)


EvolutionConfig.LEFT_OUT = {name: field.get_default(call_default_factory=True)
                            for name, field in EvolutionConfig.model_fields.items()}
