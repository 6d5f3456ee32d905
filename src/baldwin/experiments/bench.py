"""Kernel throughput in robot-ticks per second, side by side with the plain-Python reference.

Ratios measured in one run hold on a noisy machine; absolute figures do not. Compile time is
measured separately (the first call) and excluded from every rate.
"""

from __future__ import annotations

import os
import platform
import time
from dataclasses import asdict, dataclass

import numpy as np

from baldwin import rng
from baldwin.config import ScenarioConfig
from baldwin.errors import BaldwinError
from baldwin.sim.registry import world
from baldwin.backends.local import worker_threads
from baldwin.simulate import layout_for, require_lifetimes, run_population


def machine() -> str:
    """What a measurement ran on, as the benchmark scripts print it: cores, CPU model, OS, Python and
    the load average (a figure from a loaded machine says so)."""
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            model = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), model)
    except OSError:
        pass
    load = " ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "?"
    return (f"{os.cpu_count()} cores, {model}, {platform.system()} {platform.machine()}, "
            f"Python {platform.python_version()}, load average {load}")


@dataclass
class BenchResult:
    scenario: str
    threads: int
    population: int
    kernel_ticks_per_s: float
    kernel_1thread_ticks_per_s: float
    reference_ticks_per_s: float
    speedup_vs_reference: float
    parallel_speedup: float
    compile_s: float
    kernel_ticks: int
    reference_ticks: int

    def to_dict(self) -> dict:
        return asdict(self)


def _best_time(fn, repeats: int):
    """(result, shortest wall time of `repeats` runs): the least-disturbed run, as timeit reports."""
    best, out = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return out, best


DEFAULT_POPULATION = {"a": 200, "b": 2000}
"""Random Scenario B learners die within a few thousand ticks: more of them give a measurable run."""


def _bench_population(cfg: ScenarioConfig, population: int | None, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(genomes, seeds) of a benchmark: random genomes (Table 4.5 ranges), one simulation seed each."""
    population = population or DEFAULT_POPULATION[cfg.scenario]
    require_lifetimes(cfg, population, f"a benchmark of --population {population:,}", "benchmark fewer genomes")
    genomes = layout_for(cfg).random(rng.derive_key("bench", seed), population)
    return genomes, np.arange(seed, seed + population)


def run_bench(cfg: ScenarioConfig, population: int | None = None, reference_lifetimes: int = 4,
              reference_ticks: int = 3000, repeats: int = 9, seed: int = 0) -> BenchResult:
    """Random genomes (Table 4.5 ranges), each on its own simulation seed, full lifetimes."""
    genomes, seeds = _bench_population(cfg, population, seed)
    population = len(seeds)

    start = time.perf_counter()
    run_population(cfg, genomes[:2], seeds[:2], parallel=True)
    run_population(cfg, genomes[:2], seeds[:2], parallel=False)
    compile_s = time.perf_counter() - start

    parallel, t_par = _best_time(lambda: run_population(cfg, genomes, seeds, parallel=True), repeats)
    serial, t_ser = _best_time(lambda: run_population(cfg, genomes, seeds, parallel=False), repeats)
    if not np.array_equal(parallel.fitness, serial.fitness):
        raise RuntimeError("parallel and serial kernels disagree: please report this bug")

    def reference_run():
        reference = world(cfg).reference_module()
        return sum(reference.run_lifetime(cfg, genomes[i], int(seeds[i]), max_ticks=reference_ticks).ticks
                   for i in range(min(reference_lifetimes, population)))

    ref_ticks, t_ref = _best_time(reference_run, max(1, repeats // 3))

    kernel_ticks = int(parallel.ticks.sum())
    k_rate, s_rate, r_rate = kernel_ticks / t_par, kernel_ticks / t_ser, ref_ticks / t_ref
    return BenchResult(
        scenario=cfg.scenario,
        threads=worker_threads(),
        population=population,
        kernel_ticks_per_s=k_rate,
        kernel_1thread_ticks_per_s=s_rate,
        reference_ticks_per_s=r_rate,
        speedup_vs_reference=k_rate / r_rate,
        parallel_speedup=k_rate / s_rate,
        compile_s=compile_s,
        kernel_ticks=kernel_ticks,
        reference_ticks=ref_ticks,
    )


VECTOR_SIZES = (1, 64, 1024)


def run_vector_bench(cfg: ScenarioConfig, sizes=VECTOR_SIZES, decisions: int = 20_000, seed: int = 0) -> list[dict]:
    """Decisions per second of the vector env (envs/vector.py) with uniformly random actions, for
    each number of worlds: about `decisions` decisions each, compile excluded, next-step autoreset on."""
    import gymnasium as gym

    rows = []
    for n in sizes:
        venv = gym.make_vec(world(cfg).env_id, num_envs=n, vectorization_mode="vector_entry_point", scenario=cfg)
        venv.reset(seed=seed)
        venv.action_space.seed(seed)
        steps = max(2, decisions // n)
        actions = [venv.action_space.sample() for _ in range(steps)]
        venv.step(actions[0])  # compiled (or loaded from the cache) before timing
        start = time.perf_counter()
        ticks = 0
        for a in actions:
            ticks += int(venv.step(a)[4]["ticks"].sum())
        elapsed = time.perf_counter() - start
        rows.append({"num_envs": n, "steps_per_s": steps / elapsed, "decisions_per_s": steps * n / elapsed,
                     "robot_ticks_per_s": ticks / elapsed})
    return rows


@dataclass
class OptionCost:
    """Throughput of a scenario with an optional world feature on (docs/scenarios.md) beside the same
    population in the plain scenario, both on all cores, timed alternately (best of each)."""

    option: str
    kernel_ticks_per_s: float
    plain_ticks_per_s: float
    relative_throughput: float  # option / plain

    def to_dict(self) -> dict:
        return asdict(self)


def run_option_bench(plain: ScenarioConfig, options: dict[str, ScenarioConfig], population: int | None = None,
                     repeats: int = 5, seed: int = 0) -> list[OptionCost]:
    """The cost of each option: the plain scenario and the option's timed in turn, `repeats` times."""
    genomes, seeds = _bench_population(plain, population, seed)
    costs = []
    for name, cfg in options.items():
        if cfg.scenario != plain.scenario:
            raise BaldwinError(f"--option {name} is a Scenario {cfg.scenario.upper()} task: compare it with "
                               f"--scenario {cfg.scenario}")
        run_population(cfg, genomes[:2], seeds[:2])  # compile
        best = {"plain": (float("inf"), 0), "option": (float("inf"), 0)}
        for _ in range(repeats):
            for key, c in (("plain", plain), ("option", cfg)):
                start = time.perf_counter()
                ticks = int(run_population(c, genomes, seeds).ticks.sum())
                best[key] = min(best[key], (time.perf_counter() - start, ticks))
        rate = {key: ticks / t for key, (t, ticks) in best.items()}
        if cfg.robots is not None and cfg.robots.on:  # the kernels report the evaluated learner's ticks only
            name = f"{name} (ticks of 1 learner in {cfg.robots.count})"
        costs.append(OptionCost(name, rate["option"], rate["plain"], rate["option"] / rate["plain"]))
    return costs


def vector_table(cfg: ScenarioConfig, rows: list[dict]):
    """run_vector_bench's rows as a table for the terminal."""
    from rich.table import Table

    table = Table("worlds", "steps/s", "decisions/s", "robot-ticks/s", title=f"Scenario {cfg.scenario}: vector env, random actions")
    for row in rows:
        table.add_row(f"{row['num_envs']:,}", f"{row['steps_per_s']:,.0f}", f"{row['decisions_per_s']:,.0f}",
                      f"{row['robot_ticks_per_s']:,.0f}")
    return table


def bench_tables(cfg: ScenarioConfig, result: BenchResult, reference_ticks: int, costs: list[OptionCost]) -> list:
    """The kernel-versus-reference figures (and each option's cost) as what the terminal shows."""
    from rich.markup import escape
    from rich.table import Table

    table = Table("measure", "robot-ticks/s", "ratio", title=f"Scenario {cfg.scenario}: {result.population} random genomes")
    table.add_row(f"kernel, {result.threads} threads", f"{result.kernel_ticks_per_s:,.0f}", f"{result.speedup_vs_reference:,.0f}x reference")
    table.add_row("kernel, 1 thread", f"{result.kernel_1thread_ticks_per_s:,.0f}", f"{result.parallel_speedup:.2f}x from threads")
    table.add_row(f"reference ({reference_ticks} ticks each)", f"{result.reference_ticks_per_s:,.0f}", "1x")
    shown = [table, f"compile (excluded): {result.compile_s:.1f} s"]
    if costs:
        table = Table("option", "robot-ticks/s", "plain", "relative", title="optional world features, all cores, timed in turn")
        for c in costs:
            table.add_row(escape(c.option), f"{c.kernel_ticks_per_s:,.0f}", f"{c.plain_ticks_per_s:,.0f}", f"{c.relative_throughput:.2f}")
        shown.append(table)
    return shown
