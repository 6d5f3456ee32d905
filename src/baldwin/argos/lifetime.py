"""One lifetime in ARGoS3: write its experiment, run `argos3`, read the loop functions' result and
give it the shape of `baldwin simulate --json` (fitness by the same code as the project's kernels)."""

from __future__ import annotations

import json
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
        if done.returncode != 0 or not out.is_file():
            lines = [line for line in (done.stderr + done.stdout).splitlines() if line.strip()]
            fatal = [line.replace("[FATAL]", "").strip() for line in lines if "[FATAL]" in line]
            raise BaldwinError(f"argos3 failed on seed {seed}: {(fatal or lines or ['no output'])[-1].strip()[:300]}")
        return parsed(cfg, out.read_text(), "argos3's result")


def parsed(cfg: ScenarioConfig, text: str, what: str) -> dict[str, Any]:
    """A lifetime result as the loop functions write it, its arrays as numpy arrays, checked against
    the scenario (counts' shape, ticks within the lifetime, a finite battery sum)."""
    try:
        raw = json.loads(text)
        raw["counts"] = np.asarray(raw["counts"], dtype=np.int64)
        raw["decisions"] = np.asarray(raw["decisions"], dtype=np.int64).reshape(-1, 3)
        ticks, battery_sum = int(raw["ticks"]), float(raw["battery_sum"])
    except (ValueError, KeyError, TypeError):
        raise BaldwinError(f"{what} is not a lifetime result") from None
    shape = (len(cfg.time.phases), len(count_names(cfg)))
    if raw["counts"].shape != shape:
        raise BaldwinError(f"{what} has counts of shape {raw['counts'].shape}, expected {shape}")
    if not (0 <= ticks <= cfg.time.lifetime_ticks and np.isfinite(battery_sum)):
        raise BaldwinError(f"{what} holds impossible ticks {ticks} or battery sum {battery_sum}")
    return raw


def as_population(cfg: ScenarioConfig, raws: list[dict[str, Any]]) -> PopulationResult:
    """Raw ARGoS3 lifetimes as the kernels' PopulationResult (survival, mean energy, fitness)."""
    stack = lambda key, dtype: np.array([r[key] for r in raws], dtype=dtype)  # noqa: E731
    outputs = [stack("ticks", np.int64), stack("died", np.bool_), stack("non_finite", np.bool_),
               stack("battery_sum", np.float64), np.stack([r["counts"] for r in raws])]
    phase_battery = stack("phase_battery", np.float64) if world(cfg).per_phase_battery else None
    return population_result(cfg, *outputs, phase_battery)
