"""Public driver of the lifetime kernels: validates inputs, derives seeds, runs, wraps the outputs."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np

from baldwin import rng
from baldwin.config import COLOURS, ScenarioConfig
from baldwin.errors import BaldwinError
from baldwin.evolve.genome import LAYOUTS, GenomeLayout
from baldwin.fitness import capture_score, fitness_a, fitness_b, phase_energy
from baldwin.limits import require_memory
from baldwin.sim import lifetime_a, lifetime_b, scenario_a, scenario_b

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
    extra: dict[str, np.ndarray] = field(default_factory=dict)  # scenario-specific per-lifetime arrays

    def per_phase(self, i: int, name: str) -> list[int]:
        return [int(v) for v in self.counts[i, :, self.count_names.index(name)]]

    def lifetime(self, i: int) -> dict[str, Any]:
        """Row i as a plain dict with per-phase action and capture counts."""
        record = {
            "ticks": int(self.ticks[i]),
            "survived": bool(self.survived[i]),
            "non_finite": bool(self.non_finite[i]),
            "fitness": float(self.fitness[i]),
            "mean_energy": float(self.mean_energy[i]),
            "phases": list(self.phases),
        }
        if self.scenario == "a":
            record["actions"] = {name: self.per_phase(i, name) for name in scenario_a.ACTION_NAMES}
            record["captures"] = self.per_phase(i, "CAPTURED")
            record["penalties"] = self.per_phase(i, "PENALTY")
        else:
            record["actions"] = {name: self.per_phase(i, name) for name in scenario_b.ACTION_NAMES}
            record["targets"] = {c: self.per_phase(i, f"TARGET_{c}") for c in COLOURS}
            captures = {c: self.per_phase(i, f"CAPTURED_{c}") for c in COLOURS}
            captures["correct"] = [int(v) for v in self.extra["correct_per_phase"][i]]
            captures["wrong"] = [int(v) for v in self.extra["wrong_per_phase"][i]]
            record["captures"] = captures
            record["penalties"] = self.per_phase(i, "PENALTY")
            record["score"] = float(self.extra["score"][i])
            record["phase_energy"] = [float(v) for v in self.extra["phase_energy"][i]]
        return record


def layout_for(cfg: ScenarioConfig) -> GenomeLayout:
    return LAYOUTS[cfg.scenario]


def count_names(cfg: ScenarioConfig) -> list[str]:
    """Columns of a lifetime's per-phase counters."""
    return list((scenario_a if cfg.scenario == "a" else scenario_b).COUNT_NAMES)


def lifetime_bytes(cfg: ScenarioConfig) -> int:
    """Memory one lifetime of a population costs, estimated generously: its genome, counts and results
    in a few copies (kernel outputs, concatenated chunks, per-seed means) and its row in the store."""
    module = scenario_a if cfg.scenario == "a" else scenario_b
    n_phases = len(cfg.time.phases)
    arrays = 8 * (layout_for(cfg).size + n_phases * (module.N_COUNTS + 4) + 16)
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


def _checked(cfg: ScenarioConfig, genomes: np.ndarray, seeds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    layout = layout_for(cfg)
    genomes = np.ascontiguousarray(np.atleast_2d(genomes), dtype=np.float64)
    if genomes.ndim != 2 or genomes.shape[1] != layout.size:
        raise BaldwinError(f"genomes must have {layout.size} genes per row for scenario {cfg.scenario}, got shape {genomes.shape}")
    seeds = np.broadcast_to(np.asarray(seeds), (genomes.shape[0],))
    if seeds.dtype.kind not in "iu" or (seeds.size and (int(seeds.min()) < 0 or int(seeds.max()) > MAX_SEED)):
        bad = next((s for s in seeds.tolist() if not isinstance(s, int) or not 0 <= s <= MAX_SEED), seeds)
        check_seed(bad)
    return (genomes, *seed_keys(seeds))


def run_population(cfg: ScenarioConfig, genomes: np.ndarray, seeds, parallel: bool = True) -> PopulationResult:
    """Run one lifetime per genome row; `seeds` is one simulation seed or one per genome."""
    n_rows = np.shape(genomes)[0] if np.ndim(genomes) == 2 else 1
    require_lifetimes(cfg, n_rows, f"{n_rows:,} lifetimes at once", "run fewer genomes per call")
    genomes, arena_keys, policy_keys = _checked(cfg, genomes, seeds)
    outputs = lifetime_outputs(cfg, genomes.shape[0])
    if cfg.scenario == "a":
        params = scenario_a.params_a(cfg)
        kernel = lifetime_a.population_a_parallel if parallel else lifetime_a.population_a_serial
    else:
        params = scenario_b.params_b(cfg)
        kernel = lifetime_b.population_b_parallel if parallel else lifetime_b.population_b_serial
    # lifetimes differ in length (early deaths): hand them out one at a time to whichever core is
    # free (a lifetime takes milliseconds, the hand-out microseconds)
    with numba.parallel_chunksize(1):
        kernel(params, genomes, arena_keys, policy_keys, *outputs)
    return population_result(cfg, *outputs)


def lifetime_outputs(cfg: ScenarioConfig, n: int) -> list[np.ndarray]:
    """Zeroed output arrays of n lifetimes, in the order the population kernels fill them: ticks,
    died, non_finite, battery_sum, counts (n, phases, columns), and in B phase_battery."""
    n_phases = len(cfg.time.phases)
    module = scenario_a if cfg.scenario == "a" else scenario_b
    outputs = [np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.bool_), np.zeros(n),
               np.zeros((n, n_phases, module.N_COUNTS), dtype=np.int64)]
    if cfg.scenario == "b":
        outputs.append(np.zeros((n, n_phases)))
    return outputs


def population_result(cfg: ScenarioConfig, ticks, died, non_finite, battery_sum, counts, phase_battery=None) -> PopulationResult:
    """Survival, mean energy and fitness (eqs. 2.1-2.4) of raw lifetime outputs."""
    module = scenario_a if cfg.scenario == "a" else scenario_b
    lifetime_ticks = cfg.time.lifetime_ticks
    capacity = cfg.battery.capacity_units
    mean_energy = battery_sum / (np.maximum(ticks, 1) * capacity)
    survived = ~died & ~non_finite & (ticks >= lifetime_ticks)
    result = PopulationResult(
        scenario=cfg.scenario,
        phases=list(cfg.time.phases),
        count_names=list(module.COUNT_NAMES),
        ticks=ticks,
        survived=survived,
        non_finite=non_finite,
        mean_energy=mean_energy,
        fitness=np.empty(0),
        counts=counts,
    )
    if cfg.scenario == "a":
        result.fitness = fitness_a(survived, ticks, lifetime_ticks, mean_energy)
        return result
    captured = counts[:, :, scenario_b.COUNT_CAPTURED : scenario_b.COUNT_CAPTURED + scenario_b.N_COLOURS]
    rewarded = np.array([COLOURS.index(cfg.envs[name].rewarded_colour) for name in cfg.time.phases])
    correct = np.take_along_axis(captured, rewarded[None, :, None], axis=2)[:, :, 0]
    wrong = captured.sum(axis=2) - correct
    energy = phase_energy(phase_battery, ticks, cfg.time.phase_lengths, capacity, cfg.fitness.phase_energy_over)
    score = capture_score(correct.sum(axis=1), wrong.sum(axis=1), cfg.fitness.no_capture_score)
    result.fitness = fitness_b(survived, ticks, lifetime_ticks, energy.mean(axis=1), score)
    result.extra = {"correct_per_phase": correct, "wrong_per_phase": wrong, "score": score, "phase_energy": energy}
    return result


def decision_log(cfg: ScenarioConfig, genome: np.ndarray, seed: int, max_decisions: int = 1_000_000) -> dict[str, Any]:
    """One lifetime with its decision sequence: the kernel's view for equivalence tests.

    `decisions` rows are (start tick, action) in A and (start tick, action, target) in B.
    """
    genomes, arena_keys, policy_keys = _checked(cfg, genome, check_seed(seed))
    n_phases = len(cfg.time.phases)
    if cfg.scenario == "a":
        counts = np.zeros((n_phases, scenario_a.N_COUNTS), dtype=np.int64)
        log = np.zeros((max_decisions, 2), dtype=np.int64)
        out = lifetime_a.lifetime_a(scenario_a.params_a(cfg)[0], genomes[0], arena_keys[0], policy_keys[0], counts, log)
        extra = {}
    else:
        counts = np.zeros((n_phases, scenario_b.N_COUNTS), dtype=np.int64)
        phase_battery = np.zeros(n_phases)
        log = np.zeros((max_decisions, 3), dtype=np.int64)
        out = lifetime_b.lifetime_b(scenario_b.params_b(cfg)[0], genomes[0], arena_keys[0], policy_keys[0],
                                    counts, phase_battery, log)
        extra = {"phase_battery": phase_battery}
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
