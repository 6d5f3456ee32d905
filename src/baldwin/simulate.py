"""Public driver of the lifetime kernels: validates inputs, derives seeds, runs, wraps the outputs."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from baldwin import rng
from baldwin.config import ScenarioConfig
from baldwin.errors import BaldwinError
from baldwin.evolve.genome import LAYOUT_A, GenomeLayout
from baldwin.fitness import fitness_a
from baldwin.sim import lifetime_a, scenario_a

MAX_SEED = 2**63 - 1


@dataclass
class PopulationResult:
    """Outcome of many lifetimes; row i belongs to genome i."""

    scenario: str
    phases: list[str]
    count_names: list[str]
    ticks: np.ndarray
    survived: np.ndarray
    non_finite: np.ndarray
    mean_energy: np.ndarray
    fitness: np.ndarray
    counts: np.ndarray  # (n, phase, count column)

    def lifetime(self, i: int) -> dict[str, Any]:
        """Row i as a plain dict with per-phase action and capture counts."""
        per = lambda col: [int(v) for v in self.counts[i, :, col]]  # noqa: E731
        names = self.count_names
        return {
            "ticks": int(self.ticks[i]),
            "survived": bool(self.survived[i]),
            "non_finite": bool(self.non_finite[i]),
            "fitness": float(self.fitness[i]),
            "mean_energy": float(self.mean_energy[i]),
            "phases": list(self.phases),
            "actions": {name: per(c) for c, name in enumerate(names) if name in scenario_a.ACTION_NAMES},
            "captures": per(names.index("CAPTURED")),
            "penalties": per(names.index("PENALTY")),
        }


def layout_for(cfg: ScenarioConfig) -> GenomeLayout:
    return LAYOUT_A


def check_seed(seed: int, name: str = "seed") -> int:
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or not 0 <= seed <= MAX_SEED:
        raise BaldwinError(f"{name} must be an integer in [0, {MAX_SEED}], got {seed!r}")
    return int(seed)


def seed_keys(seeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arena and policy stream keys of each simulation seed."""
    arena = np.array([rng.stream_key(int(s), rng.STREAM_ARENA) for s in seeds], dtype=np.uint64)
    policy = np.array([rng.stream_key(int(s), rng.STREAM_POLICY) for s in seeds], dtype=np.uint64)
    return arena, policy


def run_population(cfg: ScenarioConfig, genomes: np.ndarray, seeds, parallel: bool = True) -> PopulationResult:
    """Run one lifetime per genome row; `seeds` is one simulation seed or one per genome."""
    layout = layout_for(cfg)
    genomes = np.ascontiguousarray(np.atleast_2d(genomes), dtype=np.float64)
    if genomes.ndim != 2 or genomes.shape[1] != layout.size:
        raise BaldwinError(f"genomes must have {layout.size} genes per row for scenario {cfg.scenario}, got shape {genomes.shape}")
    n = genomes.shape[0]
    seeds = np.broadcast_to(np.asarray(seeds, dtype=object), (n,))
    for s in seeds:
        check_seed(s)
    arena_keys, policy_keys = seed_keys(seeds)
    params = scenario_a.params_a(cfg)
    ticks = np.zeros(n, dtype=np.int64)
    died = np.zeros(n, dtype=np.bool_)
    non_finite = np.zeros(n, dtype=np.bool_)
    battery_sum = np.zeros(n)
    counts = np.zeros((n, len(cfg.time.phases), scenario_a.N_COUNTS), dtype=np.int64)
    kernel = lifetime_a.population_a_parallel if parallel else lifetime_a.population_a_serial
    # lifetimes differ in length (early deaths): hand them out one at a time to whichever core is
    # free (a lifetime takes milliseconds, the hand-out microseconds)
    with numba.parallel_chunksize(1):
        kernel(params, genomes, arena_keys, policy_keys, ticks, died, non_finite, battery_sum, counts)
    mean_energy = battery_sum / (np.maximum(ticks, 1) * cfg.battery.capacity_units)
    lifetime_ticks = cfg.time.lifetime_ticks
    survived = ~died & ~non_finite & (ticks >= lifetime_ticks)
    return PopulationResult(
        scenario=cfg.scenario,
        phases=list(cfg.time.phases),
        count_names=list(scenario_a.COUNT_NAMES),
        ticks=ticks,
        survived=survived,
        non_finite=non_finite,
        mean_energy=mean_energy,
        fitness=fitness_a(survived, ticks, lifetime_ticks, mean_energy),
        counts=counts,
    )


def decision_log(cfg: ScenarioConfig, genome: np.ndarray, seed: int, max_decisions: int = 1_000_000) -> dict[str, Any]:
    """One lifetime with its (start tick, action) sequence: the kernel's view for equivalence tests."""
    genome = layout_for(cfg).check(genome)
    arena_keys, policy_keys = seed_keys(np.array([check_seed(seed)], dtype=object))
    params = scenario_a.params_a(cfg)
    counts = np.zeros((len(cfg.time.phases), scenario_a.N_COUNTS), dtype=np.int64)
    log = np.zeros((max_decisions, 2), dtype=np.int64)
    ticks, died, non_finite, battery_sum, n = lifetime_a.lifetime_a(
        params[0], genome, arena_keys[0], policy_keys[0], counts, log
    )
    return {
        "ticks": int(ticks),
        "died": bool(died),
        "non_finite": bool(non_finite),
        "battery_sum": float(battery_sum),
        "counts": counts,
        "decisions": log[: min(n, max_decisions)],
    }
