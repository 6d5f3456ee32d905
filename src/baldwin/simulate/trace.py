"""Lifetime traces: every tick's pose, battery, phase and target states, and every decision's
action, target colour, probabilities, beta, V(s) and TD error delta.

A trace is recorded by the reference implementation, which the equivalence tests show to agree
with the compiled kernel bit for bit; `record` re-checks that agreement for the recorded lifetime.
The kernels themselves carry no tracing code, so recording cannot slow them. Traces are saved as
compressed npz (numpy.load, or pandas via `Trace.ticks_frame`) that states its format in
`meta["format"]`; loading checks every array before anything uses it.
"""

from __future__ import annotations

import json
import math
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from baldwin.config import ScenarioConfig, scenario_from_dict
from baldwin.errors import BaldwinError, os_problem
from baldwin.store.files import write_atomically
from baldwin.store.limits import require_memory
from baldwin.sim.registry import world
from baldwin.simulate import check_seed, kernel_ready, layout_for, run_population
from baldwin.simulate.lifetimes import reference_result

TICK_FIELDS = ("x", "y", "heading", "battery", "phase", "action", "target", "active")
DECISION_FIELDS = ("tick", "action", "target", "beta", "value", "delta", "reward")
TARGET_FIELDS = ("x", "y", "kind")
SCENE_ARRAYS = {"scene_walls": (2, 4), "scene_discs": (3, 3), "scene_targets": (3, 2)}
"""Optional arrays of the arena's geometry, with their dimensions and last axis: the walls (n, 4: x0, y0, x1, y1),
the disc obstacles (frames, n, 3: x, y, radius; one frame when none moves) and, when the targets
wander, their positions (ticks + 1, n, 2). A trace without them has none of that geometry."""
FORMAT = "baldwin-trace-1"
RECORD_BYTES_PER_TICK = 600
"""Memory of recording one tick in the reference (Python lists of tick and decision fields)."""
RECORD_BYTES_PER_POSITION = 100
"""... and of each moving target's or disc's position in it (a tuple in a Python list)."""


class Recorder:
    """Collects what the reference world reports (reference/common.py: LifetimeClock.recorder)."""

    def __init__(self, n_probs: int):
        self.ticks = {name: [] for name in TICK_FIELDS}
        self.decisions = {name: [] for name in DECISION_FIELDS}
        self.probs: list[list[float]] = []
        self.n_probs = n_probs
        self.discs: list[list[tuple]] = []  # per tick while some disc moves
        self.target_xy: list[list[tuple]] = []  # per tick while the targets wander

    def _targets(self, world) -> list:
        return getattr(world, "packs", None) or world.bots

    def snapshot(self, world, action: int = -1, target: int = -1) -> None:
        r = world.robot
        mask = sum(1 << k for k, t in enumerate(self._targets(world)) if t.active)
        for name, value in zip(TICK_FIELDS, (r.x, r.y, r.heading, world.battery,
                                             world.cfg.time.phase_at(min(world.tick, world.cfg.time.lifetime_ticks - 1)),
                                             action, target, mask)):
            self.ticks[name].append(value)
        obstacles = world.options.obstacles
        if obstacles.moving or not self.discs:
            self.discs.append([(d.x, d.y, d.radius) for d in obstacles.discs])
        if world.options.walk is not None:
            self.target_xy.append([(t.x, t.y) for t in self._targets(world)])

    def tick(self, world) -> None:
        self.snapshot(world, *world.current)

    def decision(self, world, action: int, target: int, probs: list[float], beta: float, value: float) -> None:
        for name, v in zip(DECISION_FIELDS, (world.tick, action, target, beta, value, math.nan, math.nan)):
            self.decisions[name].append(v)
        self.probs.append(list(probs) + [math.nan] * (self.n_probs - len(probs)))

    def learned(self, delta: float, reward: float) -> None:
        self.decisions["delta"][-1] = delta
        self.decisions["reward"][-1] = reward


@dataclass
class Trace:
    scenario: ScenarioConfig
    seed: int
    genome: np.ndarray
    ticks: dict[str, np.ndarray]  # row 0: the start; row t: the state after tick t
    decisions: dict[str, np.ndarray]
    probs: np.ndarray  # (decisions, 3 in A / 5 in B: action head then target head)
    targets: dict[str, np.ndarray] = field(default_factory=dict)  # x, y, kind (env in A, colour in B)
    summary: dict = field(default_factory=dict)
    scene: dict[str, np.ndarray] = field(default_factory=dict)  # SCENE_ARRAYS, where the world has them

    @property
    def n_ticks(self) -> int:
        return len(self.ticks["x"]) - 1

    def save(self, path: Path) -> Path:
        """Write the trace (atomically) to `path`, with `.npz` appended if it lacks it, as numpy does."""
        path = Path(path)
        target = path if path.suffix == ".npz" or path.is_dir() else Path(f"{path}.npz")  # (a directory is refused)
        arrays = {f"tick_{k}": v for k, v in self.ticks.items()}
        arrays.update({f"decision_{k}": v for k, v in self.decisions.items()})
        arrays.update({f"target_{k}": v for k, v in self.targets.items()})
        arrays.update(self.scene)
        meta = {"format": FORMAT, "scenario": self.scenario.model_dump(mode="json"), "seed": self.seed,
                "summary": self.summary}
        return write_atomically(target, lambda stream: np.savez_compressed(
            stream, probs=self.probs, genome=self.genome, meta=np.array(json.dumps(meta)), **arrays))

    @classmethod
    def load(cls, path: Path) -> "Trace":
        """Read and check a saved trace; anything malformed is one line naming the file and the problem
        (in baldwin's words: NumPy's hint to load pickled data is no fix for a trace, which holds none)."""
        def damaged(problem: str) -> BaldwinError:
            return BaldwinError(f"{path} is damaged or not a baldwin trace ({problem}); record it again with "
                                "`baldwin simulate --trace`")

        try:
            with open(path, "rb") as handle:
                try:
                    data = np.load(handle, allow_pickle=False)
                except ValueError:  # neither an .npy nor an .npz file
                    raise damaged("not an npz archive") from None
                if not isinstance(data, np.lib.npyio.NpzFile):
                    raise damaged("a single array, not an npz archive")
                require_memory(f"trace {path}", sum(i.file_size for i in data.zip.infolist()), "is it a baldwin trace?")
                missing = sorted(set(_ARRAYS) - set(data.files))
                if missing:
                    raise damaged(f"it lacks the arrays {', '.join(missing[:4])}")
                arrays = {}
                for name in (*_ARRAYS, *SCENE_ARRAYS):
                    if name in data.files:
                        try:
                            arrays[name] = data[name]
                        except ValueError as err:
                            raise damaged(f"array {name} holds Python objects, which no trace holds" if "pickle" in str(err)
                                          else f"array {name} is cut short or malformed") from None
        except BaldwinError:
            raise
        except FileNotFoundError:
            raise BaldwinError(f"trace {path} does not exist") from None
        except OSError as err:
            raise os_problem("read", path, err) from None
        except (EOFError, KeyError, zipfile.BadZipFile, zlib.error) as err:
            raise damaged(f"not a whole npz archive: {err}") from None
        return _checked_trace(path, arrays)

    def ticks_frame(self):
        """The per-tick arrays as a pandas DataFrame (pandas is not a dependency of baldwin)."""
        import pandas as pd

        return pd.DataFrame(self.ticks)


_ARRAYS = (("meta", "genome", "probs") + tuple(f"tick_{k}" for k in TICK_FIELDS)
           + tuple(f"decision_{k}" for k in DECISION_FIELDS) + tuple(f"target_{k}" for k in TARGET_FIELDS))


def _checked_trace(path: Path, arrays: dict[str, np.ndarray]) -> Trace:
    def bad(problem: str) -> BaldwinError:
        return BaldwinError(f"{path} is not a valid baldwin trace: {problem}; record it again with "
                            "`baldwin simulate --trace`")

    try:
        meta = json.loads(str(arrays["meta"])) if arrays["meta"].shape == () else None
    except ValueError:
        meta = None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise bad(f"its meta does not state the format {FORMAT}")
    summary, seed = meta.get("summary"), meta.get("seed")
    scenario = scenario_from_dict(meta.get("scenario"), f"{path} (meta.scenario)")
    check_seed(seed, f"{path}: meta.seed")
    scene = {name: arrays.pop(name) for name in SCENE_ARRAYS if name in arrays}
    for name, array in arrays.items():
        if name != "meta" and (array.ndim != (2 if name == "probs" else 1) or array.dtype.kind not in "iuf"):
            raise bad(f"array {name} must be {'2-D' if name == 'probs' else '1-D'} numbers, got {array.dtype} {array.shape}")
    pick = lambda prefix: {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}  # noqa: E731
    ticks, decisions, targets = pick("tick_"), pick("decision_"), pick("target_")
    kind = world(scenario)
    kinds = kind.target_kinds(scenario)
    for group, what in ((ticks, "tick"), (decisions, "decision"), (targets, "target")):
        if len({len(v) for v in group.values()}) != 1:
            raise bad(f"the {what}_* arrays differ in length")
    n_probs = kind.n_probabilities
    if not 1 <= len(ticks["x"]) <= scenario.time.lifetime_ticks + 1:
        raise bad(f"it holds {len(ticks['x'])} ticks, the scenario's lifetime {scenario.time.lifetime_ticks}")
    if arrays["probs"].shape != (len(decisions["tick"]), n_probs):
        raise bad(f"probs has shape {arrays['probs'].shape}, expected ({len(decisions['tick'])}, {n_probs})")
    if not all(np.isfinite(v).all() for v in (ticks["x"], ticks["y"], ticks["heading"], ticks["battery"],
                                              targets["x"], targets["y"])):
        raise bad("a position, heading or battery is not finite")
    if not (np.all((0 <= ticks["phase"]) & (ticks["phase"] < len(scenario.time.phases)))
            and np.all((0 <= targets["kind"]) & (targets["kind"] < len(kinds)))):
        raise bad("a phase or target kind is out of range")
    if not (isinstance(summary, dict) and summary.get("target_kinds") == kinds and isinstance(summary.get("ticks"), int)
            and isinstance(summary.get("died"), bool) and isinstance(summary.get("non_finite"), bool)):
        raise bad("its meta.summary is malformed")
    frames, n_targets = len(ticks["x"]), len(targets["x"])
    for name, array in scene.items():
        ndim, last = SCENE_ARRAYS[name]
        if array.ndim != ndim or array.shape[-1] != last or array.dtype.kind != "f" or not np.isfinite(array).all():
            raise bad(f"array {name} must be finite floats of {ndim} dimensions, the last of {last}")
    if "scene_discs" in scene and len(scene["scene_discs"]) not in (1, frames):
        raise bad("scene_discs holds neither one frame nor one per tick")
    if "scene_discs" in scene and not np.all(scene["scene_discs"][..., 2] > 0):
        raise bad("a disc of scene_discs has a radius that is not positive")
    if "scene_targets" in scene and scene["scene_targets"].shape[:2] != (frames, n_targets):
        raise bad(f"scene_targets must hold ({frames}, {n_targets}) positions")
    _check_values(scenario, kind, ticks, decisions, arrays["probs"], summary, bad)
    genome = layout_for(scenario).check(arrays["genome"], f"{path}: genome")
    return Trace(scenario, seed, genome, ticks, decisions, arrays["probs"], targets, summary, scene)


def _check_values(scenario: ScenarioConfig, kind, ticks, decisions, probs, summary, bad) -> None:
    """Refuse a trace whose values no lifetime of its scenario can have: indices out of range, decision
    ticks that do not rise within the recorded lifetime, a battery outside [0, capacity], probabilities
    outside [0, 1], or an end that contradicts its summary."""
    scenario.require_lone_learner("a trace")
    integers = (decisions["tick"], decisions["action"], decisions["target"], ticks["phase"], ticks["action"], ticks["target"])
    if not all(v.dtype.kind in "iu" for v in integers):
        raise bad("its ticks, phases, actions and targets must be integers")
    n_ticks, n_actions, n_heads = len(ticks["x"]) - 1, len(kind.action_names), len(kind.target_names)
    tick, action, target = decisions["tick"], decisions["action"], decisions["target"]
    if len(tick) and not (tick[0] >= 0 and np.all(np.diff(tick) > 0) and tick[-1] < max(n_ticks, 1)):
        raise bad("its decision ticks do not rise within the lifetime it records")
    targets_ok = (0 <= target) & (target < n_heads) if n_heads else target == -1
    if not (np.all((0 <= action) & (action < n_actions)) and np.all(targets_ok)):
        raise bad("a decision's action or target index is out of range")
    if not (np.all((-1 <= ticks["action"]) & (ticks["action"] < n_actions))
            and np.all((-1 <= ticks["target"]) & (ticks["target"] < max(n_heads, 0)))):
        raise bad("a tick's action or target index is out of range")
    capacity = scenario.battery.capacity_units
    if not np.all((0 <= ticks["battery"]) & (ticks["battery"] <= capacity * (1 + 1e-6))):
        raise bad(f"a battery level lies outside [0, {capacity}]")
    if not (np.isfinite(probs).all() and np.all((0 <= probs) & (probs <= 1))):
        raise bad("a probability is not a number in [0, 1]")
    if summary["ticks"] != n_ticks:
        raise bad(f"its summary says {summary['ticks']} ticks, but it records {n_ticks}")
    if summary["died"] and ticks["battery"][-1] != 0:
        raise bad("its summary says the learner died, but its last battery level is not 0")
    if not (summary["died"] or summary["non_finite"]) and n_ticks != scenario.time.lifetime_ticks:
        raise bad(f"it ends at tick {n_ticks} without a death, before the lifetime's {scenario.time.lifetime_ticks}")


def record(scenario: ScenarioConfig, genome: np.ndarray, seed: int) -> Trace:
    """Trace one lifetime; raises if the reference and the kernel ever disagreed on it."""
    check_seed(seed)
    scenario.require_lone_learner("a replay")
    genome = layout_for(scenario).check(genome)
    kind = world(scenario)
    reference = kind.reference_module()
    recorder = Recorder(kind.n_probabilities)
    start = reference.World(scenario, seed)
    obstacles = start.options.obstacles
    moving = (len(recorder._targets(start)) if start.options.walk else 0) + (len(obstacles.discs) if obstacles.moving else 0)
    require_memory(f"recording a lifetime of {scenario.time.lifetime_ticks:,} ticks",
                   scenario.time.lifetime_ticks * (RECORD_BYTES_PER_TICK + RECORD_BYTES_PER_POSITION * moving),
                   "record a shorter lifetime")
    recorder.snapshot(start)
    result = reference.run_lifetime(scenario, genome, seed, recorder=recorder)
    if kernel_ready(kind.kernels(scenario).population):  # cross-checked where that costs no compile
        kernel = run_population(scenario, genome[None, :], seed, parallel=False).lifetime(0)
        if repr(kernel) != repr(reference_result(scenario, result).lifetime(0)):  # pragma: no cover - equivalence tests
            raise RuntimeError("the reference and the kernel disagree on this lifetime: please report it")
    targets = start.target_marks()
    ticks = {name: np.array(values) for name, values in recorder.ticks.items()}
    for name in ("x", "y", "heading", "battery"):
        ticks[name] = ticks[name].astype(np.float32)
    for name in ("phase", "action", "target"):
        ticks[name] = ticks[name].astype(np.int8)
    ticks["active"] = ticks["active"].astype(np.uint32)
    decisions = {name: np.array(values, dtype=np.int32 if name in ("tick", "action", "target") else np.float64)
                 for name, values in recorder.decisions.items()}
    return Trace(scenario, seed, genome, ticks, decisions, np.array(recorder.probs, dtype=np.float64).reshape(-1, recorder.n_probs),
                 {name: np.array(values) for name, values in zip(("x", "y", "kind"), zip(*targets))},
                 {"ticks": result.ticks, "died": result.died, "non_finite": result.non_finite,
                  "target_kinds": kind.target_kinds(scenario)}, _scene(start, recorder))


def _scene(start, recorder: Recorder) -> dict[str, np.ndarray]:
    """The geometry of the recorded lifetime (SCENE_ARRAYS): what of it the world has."""
    scene = {}
    walls = start.options.obstacles.walls
    if walls:
        scene["scene_walls"] = np.array([(w.x0_m, w.y0_m, w.x1_m, w.y1_m) for w in walls], dtype=np.float32)
    if recorder.discs[0]:
        scene["scene_discs"] = np.array(recorder.discs, dtype=np.float32)
    if recorder.target_xy:
        scene["scene_targets"] = np.array(recorder.target_xy, dtype=np.float32)
    return scene
