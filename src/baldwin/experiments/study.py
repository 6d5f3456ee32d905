"""`baldwin study generalisation`: training regimes x arena layouts on one scenario (docs/generalisation.md).

Every cell is a normal run directory under the study directory (`DIR/<layout>-<regime>/`), evolved by
`run_campaign` and tested by `run_tests`, so a rerun resumes each cell where it stopped and any cell
can be reported, replayed or re-tested on its own. `DIR/study.json` records what the study is; a
rerun with other settings is refused. The table and figure are written by
`baldwin.analysis.generalisation` from the cells' stores.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

from baldwin.config import ScenarioConfig, load_scenario, scenario_from_dict
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import CampaignConfig, run_campaign
from baldwin.experiments.scales import SCALES, Scale
from baldwin.simulate import MAX_SEED
from baldwin.store import records
from baldwin.store.files import make_directory, write_atomically
from baldwin.store.lock import FILES as LOCK_FILES
from baldwin.store.lock import RunLock
from baldwin.experiments.protocol import parse_seeds, run_tests

STUDY_FILE = "study.json"
WALL_TIMES = "wall_times.json"
STUDY_SCALES = {**SCALES, "tiny": Scale(2, 5, 10, "1000-1004")}
"""--scale of a study: the reproduction's scales and a tiny one for CI."""

RANDOM_POSITIONS = {
    "a": {"min_spacing_m": 0.4, "wall_clearance_m": 0.2, "max_attempts": 1000},
    "b": {"min_spacing_m": 0.5, "wall_clearance_m": 0.25, "max_attempts": 1000},
}
"""The `random_positions` of the randomised layout (docs/assumptions.md [layout-random])."""
TARGETS = {"a": "packs", "b": "bots"}
LAYOUTS = ("jitter", "random")


@dataclass(frozen=True)
class Regime:
    name: str
    training: str
    training_seeds: int = 1
    generation_share: int = 1
    """The cell runs generations / generation_share generations (rounded): a K-seed regime at the
    lifetimes of a one-seed regime."""

    def generations(self, scale: Scale) -> int:
        return max(1, round(scale.generations / self.generation_share))


REGIMES = (
    Regime("fixed", "fixed"),
    Regime("per-generation", "per-generation"),
    Regime("fresh-actions", "fresh-actions"),
    Regime("k3-budget", "fixed", 3, 3),
    Regime("k5-budget", "fixed", 5, 5),
    Regime("k3", "fixed", 3),
    Regime("k5", "fixed", 5),
)
"""The training regimes, cheapest first: one seed per evaluation (fixed, a new one per generation, the
fixed arena with fresh action sampling), K = 3 and 5 fixed seeds at the lifetimes of one seed, and
K = 3 and 5 at the generations of one seed."""
REGIME_NAMES = tuple(r.name for r in REGIMES)


@dataclass(frozen=True)
class Cell:
    layout: str
    regime: Regime

    @property
    def name(self) -> str:
        return f"{self.layout}-{self.regime.name}"


def base_cell(name: str) -> str:
    """The cell a cell is compared with: the thesis's `fixed` regime on the same layout."""
    return f"{name.split('-', 1)[0]}-fixed"


def cells(regimes: tuple[str, ...] = REGIME_NAMES) -> list[Cell]:
    """The grid in running order: the regimes (cheapest first), each on both layouts."""
    return [Cell(layout, r) for r in REGIMES if r.name in regimes for layout in LAYOUTS]


def chosen_regimes(text: str | None) -> tuple[str, ...]:
    """`--regimes fixed,k3` -> the names, checked; None: all of them."""
    if text is None:
        return REGIME_NAMES
    names = tuple(dict.fromkeys(part.strip() for part in text.split(",")))
    unknown = [n for n in names if n not in REGIME_NAMES]
    if unknown or not names:
        raise BaldwinError(f"--regimes: unknown regime {unknown[0] if unknown else text!r} (known: {', '.join(REGIME_NAMES)})")
    return names


def randomised(cfg: ScenarioConfig) -> ScenarioConfig:
    """`cfg` with its targets drawn afresh per seed (RANDOM_POSITIONS)."""
    data = cfg.model_dump(mode="json")
    data[TARGETS[cfg.scenario]]["random_positions"] = RANDOM_POSITIONS[cfg.scenario]
    return scenario_from_dict(data, f"scenario {cfg.scenario} with random positions")


@dataclass(frozen=True)
class Study:
    scenario: str
    scale: str
    seed: int = 0

    def check(self) -> None:
        if self.scenario not in TARGETS:
            raise BaldwinError(f"--scenario must be one of {', '.join(TARGETS)}, got {self.scenario!r}")
        if self.scale not in STUDY_SCALES:
            raise BaldwinError(f"--scale must be one of {', '.join(STUDY_SCALES)}, got {self.scale!r}")
        CampaignConfig(seed=self.seed).check()

    @property
    def size(self) -> Scale:
        return STUDY_SCALES[self.scale]

    def scenario_config(self, layout: str) -> ScenarioConfig:
        cfg = load_scenario(self.scenario)
        return randomised(cfg) if layout == "random" else cfg

    def campaign(self, cell: Cell) -> CampaignConfig:
        r = cell.regime
        return CampaignConfig(trials=self.size.trials, generations=r.generations(self.size), seed=self.seed,
                              training=r.training, training_seeds=r.training_seeds)


def is_study(directory: Path) -> bool:
    return (Path(directory) / STUDY_FILE).is_file()


STUDY_SCHEMA: records.Schema = {"scenario": records.choice(tuple(TARGETS)), "scale": records.choice(tuple(STUDY_SCALES)),
                                "seed": records.integer(0, MAX_SEED)}
"""DIR/study.json of a generalisation study: every field of `Study`."""


def read_study(directory: Path) -> Study:
    fix = "not a study directory written by `baldwin study generalisation`"
    return Study(**records.read(Path(directory) / STUDY_FILE, STUDY_SCHEMA, fix))


def claim(directory: Path, study, held) -> None:
    """Record `study` (a dataclass) in DIR/study.json, or refuse a directory that holds another one:
    `held` is the study the directory records already, or None."""
    if held is not None:
        if held != study:
            raise BaldwinError(f"{directory} holds a study of {held}, not {study}: choose another --out or the same settings")
        return
    if any(entry.name not in LOCK_FILES for entry in directory.iterdir()):
        raise BaldwinError(f"{directory} is not empty and holds no study: choose a new or empty --out")
    write_atomically(directory / STUDY_FILE, json.dumps(asdict(study)))


def wall_times(directory: Path) -> dict[str, float]:
    """Seconds each cell has taken on this machine, summed over the runs that worked on it."""
    path = Path(directory) / WALL_TIMES
    return records.read(path, records.mapping(records.number(0)), "a corrupt study directory?") if path.is_file() else {}


def _add_wall_time(directory: Path, cell: Cell, seconds: float) -> None:
    times = wall_times(directory)
    times[cell.name] = times.get(cell.name, 0.0) + seconds
    write_atomically(Path(directory) / WALL_TIMES, json.dumps(times, indent=1))


def run_study(out: Path, study: Study, backend, regimes: tuple[str, ...] = REGIME_NAMES,
              on_cell: Callable[[Cell, float], None] | None = None, display=None,
              write: Callable[[Path], list[Path]] | None = None) -> list[Path]:
    """Evolve and test every chosen cell not yet done (resumable), then, still holding the study's
    lock, `write(out)` its outputs (analysis.generalisation.write_outputs); returns what it wrote.
    `display(cell, campaign)` -> a context manager with an `update` callback, or None for none."""
    study.check()
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise BaldwinError(f"{out} is a file, not a directory: choose another --out")
    if is_study(out):  # its record read whole, and another study's directory refused, before the lock is taken
        claim(out, study, read_study(out))
    lock = RunLock(make_directory(out), "study generalisation")
    lock.acquire()
    try:
        claim(out, study, read_study(out) if is_study(out) else None)
        chosen = cells(regimes)
        for cell in chosen:
            started = time.perf_counter()
            campaign = study.campaign(cell)
            cfg = study.scenario_config(cell.layout)
            if display is None:
                run_campaign(cfg, campaign, study.size.ga(cfg), out / cell.name, backend).close()
            else:
                with display(cell, campaign) as shown:
                    run_campaign(cfg, campaign, study.size.ga(cfg), out / cell.name, backend, shown.update).close()
            run_tests(out / cell.name, parse_seeds(study.size.test_seeds), backend).store.close()
            elapsed = time.perf_counter() - started
            _add_wall_time(out, cell, elapsed)
            if on_cell is not None:
                on_cell(cell, elapsed)
        return [] if write is None else write(out)
    finally:
        lock.release()
