"""Where the project's world and ARGoS3 part, after `baldwin argos compare RUN`:

    python scripts/argos_divergence.py RUN [--cohort last] [--window 2000] [--identical 30]

For every lifetime whose decisions differ (RUN/argos/lifetimes_<cohort>.csv), what the learner met
in the project's world in the `window` ticks before the first differing decision: a wall (centre
within 1 mm of the clamp), a ColorBot (B: centres within 1 mm of contact), a reading on a
threshold (a target within 1 mm of the sensor range or 0.001 rad of the cone's edge), or a target
within 1 mm of the capture radius. And how far apart the two bodies are: the distance between the
learner's positions in the two simulators (the loop functions sample ARGoS3's every 100 ticks) at
the last sample before the first differing decision, and at the end of `identical` lifetimes whose
decisions never differ. A run without `argos compare`'s lifetimes, or with a kept lifetime that is
not whole, is refused in one line, exit code 2.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from baldwin.argos.lifetime import parsed
from baldwin.cli.scripts import Parser, directory, run
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import load_run
from baldwin.experiments.protocol import elite
from baldwin.simulate.trace import record
from baldwin.store.records import integer_text, read_table

TOLERANCE_M, TOLERANCE_RAD = 1e-3, 1e-3


def causes(cfg, trace, start: int, end: int) -> set[str]:
    """What was on an edge of the rules between ticks `start` and `end` of the trace."""
    t = trace.ticks
    x, y, heading = t["x"][start:end + 1], t["y"][start:end + 1], t["heading"][start:end + 1]
    found = set()
    half_w = cfg.arena.width_m / 2 - cfg.physics.body_radius_m
    half_l = cfg.arena.length_m / 2 - cfg.physics.body_radius_m
    if np.any((np.abs(x) > half_w - TOLERANCE_M) | (np.abs(y) > half_l - TOLERANCE_M)):
        found.add("wall")
    tx, ty = trace.targets["x"], trace.targets["y"]
    dx, dy = tx[None, :] - x[:, None], ty[None, :] - y[:, None]
    distance = np.hypot(dx, dy)
    if cfg.scenario == "b" and np.any(np.abs(distance - 2 * cfg.physics.body_radius_m) < TOLERANCE_M):
        found.add("colorbot contact")
    bearing = np.angle(np.exp(1j * (np.arctan2(dy, dx) - heading[:, None])))
    cone = math.radians(cfg.sensor.cone_half_angle_deg)
    if np.any(np.abs(distance - cfg.sensor.range_m) < TOLERANCE_M) or np.any(np.abs(np.abs(bearing) - cone) < TOLERANCE_RAD):
        found.add("sensor threshold")
    capture = cfg.packs.capture_radius_m if cfg.scenario == "a" else cfg.bots.capture_radius_m
    if np.any(np.abs(distance - capture) < TOLERANCE_M):
        found.add("capture radius")
    return found


def argos_poses(run: Path, cfg, cohort: str, trial: int, seed: int) -> np.ndarray:
    """(tick, x, y, yaw) rows of the kept ARGoS3 lifetime (the newest, if several are kept), read whole."""
    kept = sorted((run / "argos" / "lifetimes").glob(f"{cohort}-t{trial}-s{seed}-*.json"), key=lambda p: p.stat().st_mtime)
    if not kept:
        raise BaldwinError(f"no kept ARGoS3 lifetime of trial {trial}, seed {seed}: rerun `baldwin argos compare {run}`")
    try:
        text = kept[-1].read_text(encoding="utf-8")
    except UnicodeDecodeError:
        text = ""
    poses = parsed(cfg, text, str(kept[-1]))["poses"]
    if not len(poses):
        raise BaldwinError(f"{kept[-1]} holds no poses: rerun `baldwin argos compare {run}` with this version")
    return poses


def lifetimes(run: Path, cohort: str) -> list[dict]:
    """The rows of RUN/argos/lifetimes_<cohort>.csv, checked whole (trial, seed and the first differing
    tick as integers; None where the decisions never differ)."""
    fix = f"run `baldwin argos compare {run} --cohort {cohort}` first"
    tick = integer_text(0)
    return read_table(run / "argos" / f"lifetimes_{cohort}.csv", {
        "trial": integer_text(1), "seed": integer_text(0), "first_divergence_tick": lambda text: None if text == "" else tick(text)}, fix)


def drift(trace, poses: np.ndarray, before: int) -> float:
    """Distance between the two learners at the last pose sample at or before tick `before`."""
    rows = poses[poses[:, 0] <= before]
    if not len(rows):
        return 0.0
    tick, x, y, _ = rows[-1]
    return float(np.hypot(trace.ticks["x"][int(tick)] - x, trace.ticks["y"][int(tick)] - y))


def main() -> None:
    parser = Parser(prog="scripts/argos_divergence.py", description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--cohort", default="last", choices=("first", "last"))
    parser.add_argument("--window", type=int, default=2000, help="ticks before the first differing decision")
    parser.add_argument("--identical", type=int, default=30, help="identical lifetimes whose final drift is measured")
    args = parser.parse_args()
    directory(args.run, "a run directory", "the RUN of `baldwin argos compare RUN`")
    rows = lifetimes(args.run, args.cohort)
    diverged = [r for r in rows if r["first_divergence_tick"] is not None]
    run = load_run(args.run)
    with run.store:
        elites = {t: elite(run, t, args.cohort)[1] for t in range(run.campaign.trials)}
    stray = next((r["trial"] for r in rows if r["trial"] > len(elites)), None)
    if stray is not None:
        raise BaldwinError(f"{args.run}/argos/lifetimes_{args.cohort}.csv names trial {stray}, which the run has not: "
                           f"rerun `baldwin argos compare {args.run}`")
    cfg = run.scenario
    tally: dict[str, int] = {}
    apart = []
    for r in diverged:
        tick = r["first_divergence_tick"]
        trace = record(cfg, elites[r["trial"] - 1], r["seed"])
        found = causes(cfg, trace, max(0, tick - args.window), min(tick, trace.n_ticks)) or {"none of these"}
        for cause in found:
            tally[cause] = tally.get(cause, 0) + 1
        apart.append(drift(trace, argos_poses(args.run, cfg, args.cohort, r["trial"], r["seed"]), tick))
    print(f"{len(diverged)} of {len(rows)} lifetimes diverge; in the {args.window} ticks before the first differing decision:")
    for cause, n in sorted(tally.items(), key=lambda kv: -kv[1]):
        print(f"  {cause}: {n}")
    if apart:
        print(f"  the learners' distance at the last pose before it: median {np.median(apart):.3g} m, max {max(apart):.3g} m")
    final = []
    for r in [r for r in rows if r["first_divergence_tick"] is None][: args.identical]:
        trace = record(cfg, elites[r["trial"] - 1], r["seed"])
        final.append(drift(trace, argos_poses(args.run, cfg, args.cohort, r["trial"], r["seed"]), trace.n_ticks))
    if final:
        print(f"{len(final)} identical lifetimes: the learners' distance at their end: median {np.median(final):.3g} m, "
              f"max {max(final):.3g} m")


if __name__ == "__main__":
    run(main)
