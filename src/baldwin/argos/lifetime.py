"""One lifetime in ARGoS3: write its experiment, run `argos3`, read the loop functions' result and
give it the shape of `baldwin simulate --json` (fitness by the same code as the project's kernels)."""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from baldwin.argos.experiment import experiment
from baldwin.argos.install import Argos
from baldwin.config import ScenarioConfig
from baldwin.errors import BaldwinError
from baldwin.sim.registry import world
from baldwin.store import records
from baldwin.simulate.lifetimes import PopulationResult, count_names, population_result

TIMEOUT_S = 3600


def raw_lifetime(argos: Argos, cfg: ScenarioConfig, genome: np.ndarray, seed: int, occlusions: bool | None = None) -> dict[str, Any]:
    """The loop functions' result of one lifetime: ticks, died, non_finite, battery_sum, counts
    (phase x column), phase_battery, decisions [(tick, action, target)], the learner's poses
    [(tick, x, y, yaw)] every POSE_EVERY_TICKS, and targets_moved_max_m."""
    with tempfile.TemporaryDirectory(prefix="baldwin-argos-") as tmp:
        out = Path(tmp) / "result.json"
        spec = Path(tmp) / "lifetime.argos"
        spec.write_text(experiment(cfg, genome, seed, argos.library, out, occlusions))
        try:
            done = subprocess.run([str(argos.executable), "-n", "-z", "-c", str(spec)], capture_output=True, text=True,
                                  env=argos.environment(), timeout=TIMEOUT_S, cwd=tmp)
        except subprocess.TimeoutExpired:
            raise BaldwinError(f"argos3 did not finish one lifetime in {TIMEOUT_S} s (seed {seed})") from None
        if done.returncode < 0:  # killed (by the OS for memory, or by hand): said as such, not as its empty output
            raise BaldwinError(f"argos3 was killed by signal {-done.returncode} on seed {seed}; rerun the command "
                               "(the lifetimes already kept are not run again)")
        if done.returncode != 0 or not out.is_file():
            lines = [line for line in (done.stderr + done.stdout).splitlines() if line.strip()]
            fatal = [line.replace("[FATAL]", "").strip() for line in lines if "[FATAL]" in line]
            raise BaldwinError(f"argos3 failed on seed {seed}: {(fatal or lines or ['no output'])[-1].strip()[:300]}")
        return parsed(cfg, out.read_text(), "argos3's result")


def result_schema(cfg: ScenarioConfig) -> records.Schema:
    """Every field of a lifetime result as the loop functions write it (and `argos compare` keeps it),
    with its type and range in `cfg`'s world."""
    kind, lifetime = world(cfg), cfg.time.lifetime_ticks
    phases, capacity = len(cfg.time.phases), cfg.battery.capacity_units * (1 + 1e-6)
    return {
        "ticks": records.integer(0, lifetime), "died": records.boolean, "non_finite": records.boolean,
        "battery_sum": records.number(0, capacity * lifetime), "battery": records.number(0, capacity),
        "counts": records.array((phases, len(count_names(cfg))), integral=True, low=0, high=lifetime),
        "phase_battery": records.array((phases,), low=0, high=capacity * lifetime),
        "decisions": records.array((None, 3), integral=True, columns=[
            (0, lifetime), (0, len(kind.action_names) - 1), (-1, max(len(kind.target_names), 1) - 1)]),
        "poses": records.array((None, 4), columns=[(0, lifetime), (None, None), (None, None), (None, None)]),
        "targets_moved_max_m": records.number(0),
    }


def parsed(cfg: ScenarioConfig, text: str, what: str) -> dict[str, Any]:
    """A lifetime result as the loop functions write it, checked whole against `result_schema` (every
    field present, of its type, in range; decisions and poses within its ticks), its arrays as numpy
    arrays."""
    fix = "not a lifetime result of this scenario (rerun `baldwin argos compare` to run it again)"
    raw = records.parse(text, result_schema(cfg), what, fix)
    for name in ("decisions", "poses"):
        if len(raw[name]) and raw[name][:, 0].max() > raw["ticks"]:
            raise BaldwinError(f"{what}: {name} hold a tick past the lifetime's {raw['ticks']}: {fix}")
    return raw


def as_population(cfg: ScenarioConfig, raws: list[dict[str, Any]]) -> PopulationResult:
    """Raw ARGoS3 lifetimes as the kernels' PopulationResult (survival, mean energy, fitness)."""
    stack = lambda key, dtype: np.array([r[key] for r in raws], dtype=dtype)  # noqa: E731
    outputs = [stack("ticks", np.int64), stack("died", np.bool_), stack("non_finite", np.bool_),
               stack("battery_sum", np.float64), np.stack([r["counts"] for r in raws])]
    phase_battery = stack("phase_battery", np.float64) if world(cfg).per_phase_battery else None
    return population_result(cfg, *outputs, phase_battery)
