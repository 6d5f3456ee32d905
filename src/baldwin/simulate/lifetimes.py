"""Public driver of the lifetime kernels: validates inputs, derives seeds, runs, wraps the outputs."""

from __future__ import annotations

import functools
import itertools
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np

from baldwin import rng
from baldwin.backends.local import worker_threads
from baldwin.config import ScenarioConfig
from baldwin.errors import BaldwinError
from baldwin.config.genome import GenomeLayout
from baldwin.simulate import compiled
from baldwin.simulate.compiled import kernel_ready
from baldwin.store.limits import require_memory
from baldwin.learn.registry import LEARNERS
from baldwin.sim.registry import world

MAX_SEED = 2**63 - 1


@dataclass
class PopulationResult:
    """Outcome of many lifetimes; row i of every array belongs to genome i."""

    scenario: str
    """The world kind, `a` or `b`."""
    phases: list[str]
    """The environment of each phase of the schedule, in order."""
    count_names: list[str]
    """The columns of `counts` (the world's `count_names`)."""
    ticks: np.ndarray
    """(n,) int: ticks lived (the lifetime's length for a survivor)."""
    survived: np.ndarray
    """(n,) bool: the battery lasted the whole lifetime."""
    non_finite: np.ndarray
    """(n,) bool: the learner's numbers stopped being finite, which ended the lifetime as a failure."""
    mean_energy: np.ndarray
    """(n,) float: the mean normalised battery over the ticks lived (eqs. 2.1-2.4's E_avg_norm)."""
    fitness: np.ndarray
    """(n,) float: the thesis's fitness (eqs. 2.1-2.2 in A, 2.3-2.4 in B)."""
    counts: np.ndarray
    """(n, phases, len(count_names)) int: per-phase counters (decisions, ticks per action, captures, ...)."""
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    """The world's own per-lifetime arrays by name (its `ExtraColumns`), e.g. B's score."""
    learned: np.ndarray | None = None
    """(n, genes): each genome with the weights its lifetime ended with (`run_population(learned=True)`)."""

    def per_phase(self, i: int, name: str) -> list[int]:
        return [int(v) for v in self.counts[i, :, self.count_names.index(name)]]

    def lifetime(self, i: int) -> dict[str, Any]:
        """One lifetime as the record `baldwin simulate --json` prints.

        Args:
            i: the row (the genome's index).

        Returns:
            ticks, survived, non_finite, fitness, mean_energy and phases, then the world's own
            entries (per-phase action and capture counts, B's score, ...).
        """
        record = {
            "ticks": int(self.ticks[i]),
            "survived": bool(self.survived[i]),
            "non_finite": bool(self.non_finite[i]),
            "fitness": float(self.fitness[i]),
            "mean_energy": float(self.mean_energy[i]),
            "phases": list(self.phases),
        }
        record.update(world(self.scenario).describe(self, i))
        return record


def layout_for(cfg: ScenarioConfig) -> GenomeLayout:
    """The genome layout of `cfg`'s learner, with the gene ranges of its [evolution.genes]."""
    return _layout(cfg.learner.model, cfg.evolution.ranges)


@functools.lru_cache(maxsize=64)
def _layout(learner: str, ranges: tuple) -> GenomeLayout:
    return LEARNERS[learner].layout.with_ranges(ranges)


def count_names(cfg: ScenarioConfig) -> list[str]:
    """Columns of a lifetime's per-phase counters."""
    return list(world(cfg).count_names)


def lifetime_bytes(cfg: ScenarioConfig) -> int:
    """Memory one lifetime of a population costs, estimated generously: its genome, counts and results
    in a few copies (kernel outputs, concatenated chunks, per-seed means) and its row in the store."""
    n_phases = len(cfg.time.phases)
    arrays = 8 * (layout_for(cfg).size + n_phases * (world(cfg).n_counts + 4) + 16)
    return 3 * arrays + 1024


def require_lifetimes(cfg: ScenarioConfig, n: int, what: str, fix: str) -> None:
    """Refuse `what` (n lifetimes held at once) before anything is allocated if it would not fit in memory."""
    require_memory(what, n * lifetime_bytes(cfg), fix)


def check_seed(seed: int, name: str = "seed") -> int:
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or not 0 <= seed <= MAX_SEED:
        raise BaldwinError(f"{name} must be an integer in [0, {MAX_SEED}], got {seed!r}")
    return int(seed)


def seed_keys(seeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arena and policy stream keys of each simulation seed."""
    seeds = np.asarray(seeds, dtype=np.uint64)
    return rng.stream_keys(seeds, rng.STREAM_ARENA), rng.stream_keys(seeds, rng.STREAM_POLICY)


def _seeds_of(seeds, n: int) -> np.ndarray:
    seeds = np.broadcast_to(np.asarray(seeds), (n,))
    if seeds.dtype.kind not in "iu" or (seeds.size and (int(seeds.min()) < 0 or int(seeds.max()) > MAX_SEED)):
        bad = next((s for s in seeds.tolist() if not isinstance(s, int) or not 0 <= s <= MAX_SEED), seeds)
        check_seed(bad)
    return seeds


def _checked(cfg: ScenarioConfig, genomes: np.ndarray, seeds, policy_seeds=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    layout = layout_for(cfg)
    genomes = np.ascontiguousarray(np.atleast_2d(genomes), dtype=np.float64)
    if genomes.ndim != 2 or genomes.shape[1] != layout.size:
        raise BaldwinError(f"genomes must have {layout.size} genes per row for scenario {cfg.scenario}, got shape {genomes.shape}")
    arena_keys, policy_keys = seed_keys(_seeds_of(seeds, genomes.shape[0]))
    if policy_seeds is not None:  # the action-sampling stream of another seed (--training fresh-actions)
        policy_keys = seed_keys(_seeds_of(policy_seeds, genomes.shape[0]))[1]
    return genomes, arena_keys, policy_keys


def run_population(cfg: ScenarioConfig, genomes: np.ndarray, seeds, parallel: bool = True,
                   policy_seeds=None, companions: np.ndarray | None = None, learned: bool = False) -> PopulationResult:
    """Run one lifetime per genome through the compiled kernels.

    Args:
        cfg: the scenario.
        genomes: an (n, size) array of genomes of the scenario's layout (or one genome).
        seeds (int | Sequence[int]): one simulation seed for all, or one per genome (arena, start
            pose, action sampling).
        parallel: on all cores (numba's threads) or on one.
        policy_seeds (int | Sequence[int] | None): when given, the action-sampling stream comes from
            these seeds and the arena from `seeds` (`--training fresh-actions`).
        companions: with `[robots]`, row i's learner shares its arena with the genomes
            `companions[i]` (default: clones of genome i); only its own lifetime is reported.
        learned: also return, in `result.learned`, each genome with the weights its lifetime
            ended with (a lone learner only).

    Returns:
        One row per genome; a lifetime here is bit-identical to the same lifetime run by
        `baldwin simulate`, `evolve` or `test`.

    Raises:
        BaldwinError: a genome or seed out of range, or more lifetimes than memory allows at once.
    """
    n_rows = np.shape(genomes)[0] if np.ndim(genomes) == 2 else 1
    require_lifetimes(cfg, n_rows * robot_count(cfg), f"{n_rows:,} lifetimes at once", "run fewer genomes per call")
    genomes, arena_keys, policy_keys = _checked(cfg, genomes, seeds, policy_seeds)
    outputs = lifetime_outputs(cfg, genomes.shape[0])
    inputs = (genomes, _companions(cfg, genomes, companions)) if robot_count(cfg) > 1 else (genomes,)
    if learned:
        if robot_count(cfg) > 1:
            raise BaldwinError("the weights a lifetime ends with are kept for a lone learner only: use a scenario "
                               "without [robots]")
        final = np.empty_like(genomes)
        run_rows(world(cfg).kernels(cfg).learned, (world(cfg).params(cfg),),
                 (genomes, arena_keys, policy_keys, *outputs, final), parallel)
        result = population_result(cfg, *outputs)
        result.learned = final
        return result
    run_rows(population_kernel(cfg), (world(cfg).params(cfg),), (*inputs, arena_keys, policy_keys, *outputs), parallel)
    return population_result(cfg, *outputs)


def population_kernel(cfg: ScenarioConfig):
    """The kernel `run_population` calls: with companions in each arena under `[robots]`, else the lone
    learner's of the build that runs `cfg` (WorldKind.kernels)."""
    kind = world(cfg)
    return kind.arena if robot_count(cfg) > 1 else kind.kernels(cfg).population


def run_scripted(cfg: ScenarioConfig, strategy: int, env_strategy: dict[str, str] | None, seeds: np.ndarray,
                 parallel: bool = True) -> PopulationResult:
    """One lifetime of scripted strategy number `strategy` (the world's `strategies`) per seed, the
    seeds already checked; `env_strategy` as the world's `scripted_args` take it."""
    kind = world(cfg)
    outputs = lifetime_outputs(cfg, len(seeds))
    run_rows(kind.kernels(cfg).scripted, kind.scripted_args(cfg, strategy, env_strategy), (*seed_keys(seeds), *outputs),
             parallel)
    return population_result(cfg, *outputs)


def run_rows(kernel, shared: tuple, rows: tuple, parallel: bool = True) -> None:
    """`kernel(*shared, *rows)`, where every array of `rows` holds one row per lifetime.

    On one thread, one call. In parallel, `worker_threads()` (which `--workers` sets) threads take
    one lifetime at a time, since lifetimes differ in length
    (early deaths) and one takes milliseconds where handing it out takes microseconds; the kernels
    release the GIL. Lifetimes are independent, so the rows come out the same either way.
    """
    compiled.wait(kernel)  # compiled by a helper process (simulate/ahead.py): load it from the cache instead
    n = rows[0].shape[0]
    threads = min(worker_threads(), n) if parallel else 1
    if threads <= 1:
        kernel(*shared, *rows)
        return
    next_row, stop = itertools.count(), threading.Event()

    def work() -> None:
        while not stop.is_set() and (i := next(next_row)) < n:
            kernel(*shared, *(r[i : i + 1] for r in rows))

    running = [_pool().submit(work) for _ in range(threads)]
    try:
        for each in running:
            each.result()
    finally:
        stop.set()  # after an error or an interrupt, the other threads finish their lifetime and stop


@functools.cache
def _pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=numba.config.NUMBA_NUM_THREADS, thread_name_prefix="baldwin-lifetimes")


def single_lifetime(cfg: ScenarioConfig, genome: np.ndarray, seed: int) -> PopulationResult:
    """One lone learner's lifetime, through the kernel where it is compiled or cached, else through
    the plain-Python reference: the same result bit for bit (the equivalence tests hold the two
    together) in about a second, where the kernel's first compile takes tens of seconds."""
    kind = world(cfg)
    if robot_count(cfg) > 1 or kernel_ready(kind.kernels(cfg).population):
        return run_population(cfg, genome[None, :], seed, parallel=False)
    genome = layout_for(cfg).check(np.asarray(genome, dtype=np.float64))
    return reference_result(cfg, kind.reference_module().run_lifetime(cfg, genome, check_seed(seed)))


def reference_result(cfg: ScenarioConfig, ref) -> PopulationResult:
    """A lifetime of the reference (its `run_lifetime`'s result) as the kernels' PopulationResult."""
    kind = world(cfg)
    counts = np.array([[ref.counts[name][phase] for name in kind.count_names] for phase in range(len(cfg.time.phases))],
                      dtype=np.int64)
    phase_battery = np.array([ref.phase_battery]) if kind.per_phase_battery else None
    return population_result(cfg, np.array([ref.ticks], dtype=np.int64), np.array([ref.died]), np.array([ref.non_finite]),
                             np.array([ref.battery_sum]), counts[None], phase_battery)

def robot_count(cfg: ScenarioConfig) -> int:
    """Learners in one arena ([robots] count; 1 without the section)."""
    return 1 if cfg.robots is None else cfg.robots.count


def _companions(cfg: ScenarioConfig, genomes: np.ndarray, companions: np.ndarray | None) -> np.ndarray:
    shape = (genomes.shape[0], robot_count(cfg) - 1, genomes.shape[1])
    if companions is None:
        return np.ascontiguousarray(np.broadcast_to(genomes[:, None, :], shape))
    companions = np.ascontiguousarray(companions, dtype=np.float64)
    if companions.shape != shape:
        raise BaldwinError(f"companions must have shape {shape} (genomes, robots.count - 1, genes), got {companions.shape}")
    return companions


def lifetime_outputs(cfg: ScenarioConfig, n: int) -> list[np.ndarray]:
    """Zeroed output arrays of n lifetimes, in the order the population kernels fill them: ticks,
    died, non_finite, battery_sum, counts (n, phases, columns), and where the world reports it the
    battery summed per phase (n, phases)."""
    n_phases = len(cfg.time.phases)
    kind = world(cfg)
    outputs = [np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.bool_), np.zeros(n),
               np.zeros((n, n_phases, kind.n_counts), dtype=np.int64)]
    if kind.per_phase_battery:
        outputs.append(np.zeros((n, n_phases)))
    return outputs


def population_result(cfg: ScenarioConfig, ticks, died, non_finite, battery_sum, counts, phase_battery=None) -> PopulationResult:
    """Survival, mean energy and fitness (eqs. 2.1-2.4) of raw lifetime outputs."""
    kind = world(cfg)
    mean_energy = battery_sum / (np.maximum(ticks, 1) * cfg.battery.capacity_units)
    survived = ~died & ~non_finite & (ticks >= cfg.time.lifetime_ticks)
    result = PopulationResult(
        scenario=cfg.scenario,
        phases=list(cfg.time.phases),
        count_names=list(kind.count_names),
        ticks=ticks,
        survived=survived,
        non_finite=non_finite,
        mean_energy=mean_energy,
        fitness=np.empty(0),
        counts=counts,
    )
    kind.finish(cfg, result, phase_battery)
    return result


def decision_log(cfg: ScenarioConfig, genome: np.ndarray, seed: int, max_decisions: int = 1_000_000) -> dict[str, Any]:
    """One lifetime with its decision sequence: the kernel's view for equivalence tests.

    Args:
        cfg: the scenario (a lone learner: no `[robots]`).
        genome: one genome of the scenario's layout.
        seed: the simulation seed.
        max_decisions: room for this many decisions.

    Returns:
        The kernel's raw outputs: `ticks`, `died`, `non_finite`, `battery_sum` (units summed over
        the ticks lived), `counts` (phases x count columns), `decisions` (rows of (start tick,
        action) in A and (start tick, action, target) in B) and, in B, `phase_battery`.
    """
    genomes, arena_keys, policy_keys = _checked(cfg, genome, check_seed(seed))
    n_phases, kind = len(cfg.time.phases), world(cfg)
    counts = np.zeros((n_phases, kind.n_counts), dtype=np.int64)
    log = np.zeros((max_decisions, kind.decision_width), dtype=np.int64)
    extra = {"phase_battery": np.zeros(n_phases)} if kind.per_phase_battery else {}
    out = kind.kernels(cfg).lifetime(kind.params(cfg)[0], genomes[0], arena_keys[0], policy_keys[0], counts, *extra.values(), log)
    ticks, died, non_finite, battery_sum, n = out
    return {
        "ticks": int(ticks),
        "died": bool(died),
        "non_finite": bool(non_finite),
        "battery_sum": float(battery_sum),
        "counts": counts,
        "decisions": log[: min(n, max_decisions)],
        **extra,
    }
