"""What an env reports when a life ends: the kernels' raw lifetime outputs of its world record,
finished by the world kind's own rules (simulate.population_result: survival, mean energy, the
fitness of eqs. 2.1-2.4), so an episode scores exactly as the same life run by a kernel would."""

from __future__ import annotations

from typing import Any

import numpy as np

from baldwin.simulate import PopulationResult, population_result
from baldwin.sim.registry import world


def raw_outputs(cfg, w) -> list[np.ndarray]:
    """One world record as the population kernels' outputs of one lifetime (simulate.lifetime_outputs):
    ticks, died, non_finite (False: an env has no weights), battery_sum, counts, [phase battery]."""
    n_phases = len(cfg.time.phases)
    outputs = [np.array([w["tick"]], dtype=np.int64), np.array([w["died"]], dtype=np.bool_), np.zeros(1, dtype=np.bool_),
               np.array([w["battery_sum"]]), np.array(w["counts"][:n_phases], dtype=np.int64)[None]]
    if world(cfg).per_phase_battery:
        outputs.append(np.array(w["phase_battery_sum"][:n_phases])[None])
    return outputs


def concatenate(outputs: list[list[np.ndarray]]) -> list[np.ndarray]:
    """Raw outputs of many lifetimes, row by row, from those of one each."""
    return [np.concatenate(column) for column in zip(*outputs)]


def result_of(cfg, w) -> PopulationResult:
    return population_result(cfg, *raw_outputs(cfg, w))


def final_info(cfg, w) -> dict[str, Any]:
    """`survived`, `fitness`, `mean_energy` of the life, `lifetime`: the record `baldwin simulate --json`
    prints (ticks, per-phase actions, captures, penalties, ...), and in B `phase_battery_sum` (units)."""
    outputs = raw_outputs(cfg, w)
    record = population_result(cfg, *outputs).lifetime(0)
    info = {"survived": record["survived"], "fitness": record["fitness"], "mean_energy": record["mean_energy"],
            "lifetime": record}
    if world(cfg).per_phase_battery:
        info["phase_battery_sum"] = [float(v) for v in outputs[5][0]]
    return info


def episode_end(cfg, w) -> tuple[bool, bool, dict[str, Any]]:
    """(terminated, truncated, the end-of-life info or {}) after a step: terminated when the battery
    is empty, truncated at `time.lifetime_ticks`."""
    terminated = bool(w["died"])
    truncated = not terminated and int(w["tick"]) >= cfg.time.lifetime_ticks
    return terminated, truncated, final_info(cfg, w) if terminated or truncated else {}
