"""The genome: one record of every evolvable value (Table 4.5), laid out as a flat float64 row.

A population is a 2-D array (individual x gene). The layout is fixed per scenario:

    genes 0..11   meta-genes: alpha1 alpha2 p1 p2 gamma en1 en2 beta1 beta2 beta3 actor_hidden critic_hidden
    actor_linear  (n_actor_out x n_state)  weights used when actor_hidden = 0
    actor_w1      (max_hidden x n_state)   input -> hidden, rows j < actor_hidden used
    actor_w2      (n_actor_out x max_hidden) hidden -> logits, columns j < actor_hidden used
    critic_linear (n_state)                used when critic_hidden = 0
    critic_w1     (max_hidden x n_state)
    critic_w2     (max_hidden)

Weights are stored for the largest architecture so every genome has the same length; hidden neuron j
keeps its own weights when the hidden-unit count mutates. Hidden-unit counts are integers stored as
floats. Genomes travel as JSON with gene names (`to_json` / `from_json`), never as pickles.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from baldwin import rng
from baldwin.errors import BaldwinError, brief
from baldwin.store.files import read_bounded

MAX_HIDDEN = 5
"""Largest hidden layer (Table 4.5: 0-5 tanh units)."""

# Meta-gene indices, identical for every scenario (the kernels read them as constants).
ALPHA1, ALPHA2, P1, P2, GAMMA, EN1, EN2, BETA1, BETA2, BETA3, ACTOR_HIDDEN, CRITIC_HIDDEN = range(12)
N_META = 12


@dataclass(frozen=True)
class Block:
    """A named group of genes sharing bounds and mutation scale."""

    name: str
    shape: tuple[int, ...]
    low: float
    high: float
    mutation_scale: float
    """s of eq. 2.6: sigma = s * (high - low). For integer genes: probability of a +-1 step."""
    integer: bool = False
    doc: str = ""
    domain: tuple[float, float] = (-math.inf, math.inf)
    """Where a range of this block may lie at all ([evolution.genes.NAME] low / high): where the
    learner means something (a discount in [0, 1], hidden units 0 to MAX_HIDDEN)."""

    @property
    def size(self) -> int:
        return int(np.prod(self.shape)) if self.shape else 1


RATE, DISCOUNT, THRESHOLD = (0.0, 10.0), (0.0, 1.0), (0.0, 10.0)
INVERSE_TEMPERATURE, UNITS, WEIGHT = (0.0, 1000.0), (0.0, float(MAX_HIDDEN)), (-1000.0, 1000.0)
"""The domains of the blocks' ranges: learning rates, the discount, the beta schedule's thresholds,
its inverse temperatures, hidden-unit counts and weights."""


def _meta_blocks() -> list[Block]:
    return [  # Table 4.5 ranges; mutation scales from 2.3.4 (gamma 5 %, learning rates and beta 20 %)
        Block("alpha1", (), 0.0, 1.0, 0.20, doc="actor learning rate, input->hidden layer", domain=RATE),
        Block("alpha2", (), 0.0, 1.0, 0.20, doc="actor learning rate, output heads", domain=RATE),
        Block("p1", (), 0.0, 1.0, 0.20, doc="critic learning rate, input->hidden layer", domain=RATE),
        Block("p2", (), 0.0, 1.0, 0.20, doc="critic learning rate, output", domain=RATE),
        Block("gamma", (), 0.0, 1.0, 0.05, doc="critic discount per second", domain=DISCOUNT),
        Block("en1", (), 0.1, 0.6, 0.10, doc="low threshold of the beta schedule", domain=THRESHOLD),
        Block("en2", (), 0.6, 0.9, 0.10, doc="high threshold of the beta schedule", domain=THRESHOLD),
        Block("beta1", (), 1.0, 10.0, 0.20, doc="inverse temperature at input 0", domain=INVERSE_TEMPERATURE),
        Block("beta2", (), 1.0, 10.0, 0.20, doc="inverse temperature at en1", domain=INVERSE_TEMPERATURE),
        Block("beta3", (), 1.0, 15.0, 0.20, doc="inverse temperature from en2 on", domain=INVERSE_TEMPERATURE),
        Block("actor_hidden", (), 0, MAX_HIDDEN, 0.20, integer=True, doc="actor tanh hidden units (0 = linear)",
              domain=UNITS),
        Block("critic_hidden", (), 0, MAX_HIDDEN, 0.20, integer=True, doc="critic tanh hidden units (0 = linear)",
              domain=UNITS),
    ]


WEIGHT_BLOCKS = {
    "actor_linear": "actor weights, linear model",
    "actor_w1": "actor input->hidden weights",
    "actor_w2": "actor hidden->logit weights",
    "critic_linear": "critic weights, linear model",
    "critic_w1": "critic input->hidden weights",
    "critic_w2": "critic hidden->value weights",
}
"""The weight blocks, in genome order, with what they hold."""
THESIS_BLOCKS = {block.name: block for block in _meta_blocks()}
"""The meta-gene blocks as the thesis states them (Table 4.5, 2.3.4)."""
BLOCK_NAMES = (*THESIS_BLOCKS, *WEIGHT_BLOCKS)
"""Every block's name, in genome order: the names [evolution.genes.NAME] takes."""


class GenomeLayout:
    """Gene layout of one scenario's learner: block slices, bounds, mutation scales, JSON I/O."""

    WEIGHT_LOW, WEIGHT_HIGH, WEIGHT_MUTATION_SCALE = -0.5, 0.5, 0.10

    def __init__(self, scenario: str, n_state: int, n_actor_out: int,
                 ranges: tuple[tuple[str, float | None, float | None, float | None], ...] = ()):
        """`ranges`: (block, low, high, mutation_scale) that replace the thesis's values, None
        keeping one ([evolution.genes.NAME] of a scenario; `layout_for` builds the layout)."""
        self.scenario = scenario
        self.n_state = n_state
        self.n_actor_out = n_actor_out
        self.ranges = ranges
        h = MAX_HIDDEN
        w = (self.WEIGHT_LOW, self.WEIGHT_HIGH, self.WEIGHT_MUTATION_SCALE)
        shapes = {"actor_linear": (n_actor_out, n_state), "actor_w1": (h, n_state), "actor_w2": (n_actor_out, h),
                  "critic_linear": (n_state,), "critic_w1": (h, n_state), "critic_w2": (h,)}
        blocks = {**THESIS_BLOCKS, **{name: Block(name, shapes[name], *w, doc=doc, domain=WEIGHT)
                                      for name, doc in WEIGHT_BLOCKS.items()}}
        for name, low, high, scale in ranges:
            given = {k: v for k, v in (("low", low), ("high", high), ("mutation_scale", scale)) if v is not None}
            blocks[name] = replace(blocks[name], **given)
        self.blocks: tuple[Block, ...] = tuple(blocks.values())
        self.slices: dict[str, slice] = {}
        start = 0
        for block in self.blocks:
            self.slices[block.name] = slice(start, start + block.size)
            start += block.size
        self.size = start
        self.low = np.concatenate([np.full(b.size, b.low, dtype=np.float64) for b in self.blocks])
        self.high = np.concatenate([np.full(b.size, b.high, dtype=np.float64) for b in self.blocks])
        self.mutation_scale = np.concatenate([np.full(b.size, b.mutation_scale) for b in self.blocks])
        self.integer = np.concatenate([np.full(b.size, b.integer, dtype=bool) for b in self.blocks])

    def offset(self, name: str) -> int:
        return self.slices[name].start

    def with_ranges(self, ranges: tuple[tuple[str, float | None, float | None, float | None], ...]) -> "GenomeLayout":
        """This layout with other gene ranges (see `__init__`); the same object when there are none."""
        return GenomeLayout(self.scenario, self.n_state, self.n_actor_out, ranges) if ranges else self

    # --- creation -------------------------------------------------------------------------

    def random(self, key: int, n: int) -> np.ndarray:
        """Random genomes, as the GA's first generation and `--genome random` draw them.

        Args:
            key: the random stream (`baldwin.rng.derive_key(...)`), so a draw is reproducible.
            n: how many genomes.

        Returns:
            An (n, size) float64 array, each gene uniform within its bounds (an integer gene
            uniform over its values).
        """
        u = rng.uniforms(key, n * self.size).reshape(n, self.size)
        span = np.where(self.integer, self.high - self.low + 1.0, self.high - self.low)
        pop = self.low + u * span
        pop[:, self.integer] = np.minimum(np.floor(pop[:, self.integer]), self.high[self.integer])
        return pop

    # --- validation and JSON --------------------------------------------------------------

    def check(self, genome: np.ndarray, source: str = "genome") -> np.ndarray:
        """Check a genome against this layout.

        Args:
            genome: one genome, any array-like of `size` numbers.
            source: what it came from, named in a refusal.

        Returns:
            The genome as a float64 row.

        Raises:
            BaldwinError: a wrong shape, or the first gene out of its bounds, not finite, or not an
                integer where one is required.
        """
        genome = np.asarray(genome, dtype=np.float64)
        if genome.shape != (self.size,):
            raise BaldwinError(f"{source}: expected {self.size} genes for scenario {self.scenario}, got shape {genome.shape}")
        for block in self.blocks:
            values = genome[self.slices[block.name]]
            bad = ~np.isfinite(values) | (values < block.low) | (values > block.high)
            if block.integer:
                bad |= values != np.round(values)
            if bad.any():
                i = int(np.argmax(bad))
                kind = "an integer in" if block.integer else "a number in"
                where = block.name if block.size == 1 else f"{block.name}[{i}]"
                raise BaldwinError(f"{source}: gene {where} = {float(values[i])!r} must be {kind} [{block.low}, {block.high}]")
        return genome

    def to_dict(self, genome: np.ndarray) -> dict[str, Any]:
        """A genome as its JSON object, genes by block name (the file `export-genome` writes).

        Args:
            genome: one genome of this layout.

        Returns:
            `{"scenario": ..., "genes": {block name: number or nested lists}}`.
        """
        genes: dict[str, Any] = {}
        for block in self.blocks:
            values = genome[self.slices[block.name]]
            if block.integer:
                genes[block.name] = int(values[0])
            elif block.size == 1 and not block.shape:
                genes[block.name] = float(values[0])
            else:
                genes[block.name] = values.reshape(block.shape).tolist()
        return {"scenario": self.scenario, "genes": genes}

    def to_json(self, genome: np.ndarray) -> str:
        return json.dumps(self.to_dict(genome), indent=2)

    def from_dict(self, data: Any, source: str = "genome") -> np.ndarray:
        """The inverse of `to_dict`, checked.

        Args:
            data: a genome's JSON object.
            source: what it came from, named in a refusal.

        Returns:
            The genome as a float64 row.

        Raises:
            BaldwinError: another scenario's genome, unknown or missing genes, a gene of the wrong
                shape or type, or one out of its bounds.
        """
        if not isinstance(data, dict) or not isinstance(data.get("genes"), dict):
            raise BaldwinError(f'{source}: expected a JSON object {{"scenario": ..., "genes": {{...}}}}')
        if data.get("scenario", self.scenario) != self.scenario:
            raise BaldwinError(f"{source}: genome is for scenario {data.get('scenario')!r}, not {self.scenario!r}")
        genes = data["genes"]
        unknown = sorted(set(genes) - set(self.slices))
        missing = [b.name for b in self.blocks if b.name not in genes]
        if unknown or missing:
            what = f"unknown genes {unknown}" if unknown else f"missing genes {missing}"
            raise BaldwinError(f"{source}: {what}")
        genome = np.empty(self.size)
        for block in self.blocks:
            value = genes[block.name]
            if not _numbers(value):
                raise BaldwinError(f"{source}: gene {block.name} = {brief(json.dumps(value), 40)} must be numeric "
                                   "(JSON numbers, not strings or booleans)")
            try:
                values = np.asarray(value, dtype=np.float64)
            except (TypeError, ValueError, OverflowError):
                raise BaldwinError(f"{source}: gene {block.name} must be numbers of shape {list(block.shape)}") from None
            if values.shape != block.shape:
                raise BaldwinError(f"{source}: gene {block.name} has shape {list(values.shape)}, expected {list(block.shape)}")
            genome[self.slices[block.name]] = values.ravel()
        return self.check(genome, source)

    def load(self, path: str | Path) -> np.ndarray:
        return self.from_dict(read_genome_json(path), str(path))


def _numbers(value: Any) -> bool:
    """A JSON number or nested lists of them (a bool or a string is not a gene value)."""
    if isinstance(value, list):
        return all(_numbers(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)


MAX_GENOME_FILE_BYTES = 10_000_000


def read_genome_json(path: str | Path) -> dict:
    """The JSON object of a genome file; one-line errors for a missing, unreadable or malformed file."""
    raw = read_bounded(path, MAX_GENOME_FILE_BYTES, "genome file")
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as err:
        raise BaldwinError(f"genome file {path}: not valid JSON ({type(err).__name__})") from None
    if not isinstance(data, dict):
        raise BaldwinError(f'genome file {path}: expected a JSON object {{"scenario": ..., "genes": {{...}}}}')
    return data


def load_genome(path: str | Path) -> tuple[str, np.ndarray]:
    """Read a genome file of either world kind.

    Args:
        path: a genome JSON file (as `baldwin export-genome` writes it).

    Returns:
        (world kind, genome): the file's "scenario" key (`a` when absent) and its genes as a
        float64 row of that kind's layout.

    Raises:
        BaldwinError: a missing, oversized or malformed file, or genes its layout refuses.
    """
    data = read_genome_json(path)
    scenario = data.get("scenario", "a")
    if not isinstance(scenario, str) or scenario not in LAYOUTS:
        raise BaldwinError(f"genome file {path}: scenario = {brief(json.dumps(scenario), 40)} must be one of "
                           f"{', '.join(LAYOUTS)}")
    return scenario, LAYOUTS[scenario].from_dict(data, str(path))


LAYOUT_A = GenomeLayout("a", n_state=3, n_actor_out=3)
LAYOUT_B = GenomeLayout("b", n_state=5, n_actor_out=5)  # logits: SEARCH CAPTURE | YELLOW RED GREEN
LAYOUT_A_BEARING = GenomeLayout("a_bearing", n_state=4, n_actor_out=3)  # Model A with the bearing as a 4th input
LAYOUTS = {"a": LAYOUT_A, "b": LAYOUT_B, "a_bearing": LAYOUT_A_BEARING}
"""Every learner's layout by its id: a genome file's "scenario" key names one."""
