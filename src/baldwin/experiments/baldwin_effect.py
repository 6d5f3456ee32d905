"""`baldwin study baldwin-effect`: what lifetime learning and evolution each contribute, and whether
learned behaviour becomes innate (docs/baldwin-effect.md).

Every arm is a campaign of the same scenario, scale and campaign seed, differing in its optimizer or
in what lifetime learning does (ARMS); each is a normal run directory, OUT/seed-N/ARM/, evolved by
`run_campaign` and tested on the protocol's seeds by `run_tests`. Then every generation's elite of
every trial is tested on development seeds twice, with learning on and with its learning rates at 0
(the assimilation tests), batched into population-kernel calls, into OUT/seed-N/assimilation/ARM.csv.
A rerun resumes every arm where it stopped; OUT/study.json records what the study is, and a rerun
with other settings is refused. The tables and figures over the seeds are written by
`baldwin.analysis.baldwin_effect`.
"""

from __future__ import annotations

import csv
import io
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from baldwin.backends import Backend
from baldwin.config import ScenarioConfig, load_scenario
from baldwin.config.evolution import EvolutionConfig
from baldwin.config.genome import ALPHA1, ALPHA2, P1, P2
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import CampaignConfig, check_request, evaluate_pairs, load_run, run_campaign, without_learning
from baldwin.evolve.ga import GAConfig, ranking
from baldwin.experiments.campaign_seeds import seed_directory
from baldwin.experiments.protocol import parse_seeds, run_tests
from baldwin.experiments.seeds import DEVELOPMENT
from baldwin.experiments.study import STUDY_FILE, STUDY_SCALES, claim
from baldwin.simulate import MAX_SEED, require_lifetimes
from baldwin.store import records
from baldwin.store.files import make_directory, write_atomically
from baldwin.store.lock import RunLock

WALL_TIMES = "wall_times.json"
ASSIMILATION = "assimilation"


@dataclass(frozen=True)
class Arm:
    name: str
    optimizer: str
    learning: str
    isolates: str
    """What comparing it with the hybrid isolates."""


ARMS = {arm.name: arm for arm in (
    Arm("hybrid", "ga", "on", "the thesis's set-up: evolution and Baldwinian learning"),
    Arm("innate", "ga", "off", "what lifetime learning adds"),
    Arm("lamarckian", "ga", "lamarckian", "Baldwinian against Lamarckian inheritance"),
    Arm("random-search", "random-search", "on", "what evolution adds, at the hybrid's lifetimes"),
)}
ARM_NAMES = tuple(ARMS)
BASE_ARM = "hybrid"
LEARNING_MODES = ("on", "off")
"""The assimilation tests: each elite with learning on, and with its learning rates at 0."""
ASSIMILATION_SEEDS = {"tiny": 2, "quick": 10, "full": 10}
"""Development seeds per elite and learning mode, at each scale (from DEVELOPMENT_FIRST on)."""
DEVELOPMENT_FIRST = 7500
"""The assimilation tests' first seed: in the development range, never the protocol's or the
confirmatory range (experiments/seeds.py)."""
assert DEVELOPMENT_FIRST in DEVELOPMENT and DEVELOPMENT_FIRST + max(ASSIMILATION_SEEDS.values()) - 1 in DEVELOPMENT
RATES = {"alpha1": ALPHA1, "alpha2": ALPHA2, "p1": P1, "p2": P2}
ASSIMILATION_COLUMNS = ["arm", "campaign_seed", "trial", "generation", "learning", "success", "fitness", "mean_energy",
                        *RATES]


def chosen_arms(text: str | None) -> tuple[str, ...]:
    """`--arms hybrid,innate` -> the arms, checked: known, each once, the hybrid among them."""
    if text is None:
        return ARM_NAMES
    names = [part.strip() for part in text.split(",")]
    if not any(names):
        raise BaldwinError(f"--arms is empty: give some of {', '.join(ARM_NAMES)}, comma-separated")
    unknown = [n for n in names if n not in ARMS]
    if unknown:
        raise BaldwinError(f"--arms: unknown arm {unknown[0]!r} (known: {', '.join(ARM_NAMES)})")
    twice = [n for n in names if names.count(n) > 1]
    if twice:
        raise BaldwinError(f"--arms names {twice[0]} twice: give each arm once")
    if BASE_ARM not in names:
        raise BaldwinError(f"--arms must include {BASE_ARM}, the arm the others are compared with")
    return tuple(n for n in ARM_NAMES if n in names)


@dataclass(frozen=True)
class BaldwinStudy:
    """What a study is: its scenario (a shipped name or a TOML path), scale, arms and campaign seeds."""

    scenario: str
    scale: str
    arms: tuple[str, ...]
    campaign_seeds: tuple[int, ...]

    @property
    def size(self):
        return STUDY_SCALES[self.scale]

    @property
    def development_seeds(self) -> np.ndarray:
        return np.arange(DEVELOPMENT_FIRST, DEVELOPMENT_FIRST + ASSIMILATION_SEEDS[self.scale], dtype=np.int64)

    def scenario_config(self) -> ScenarioConfig:
        return load_scenario(self.scenario)

    def campaign(self, seed: int) -> CampaignConfig:
        return CampaignConfig(trials=self.size.trials, generations=self.size.generations, seed=seed)

    def ga(self, cfg: ScenarioConfig, arm: str) -> GAConfig:
        return GAConfig.from_evolution(cfg.evolution, self.size.population, ARMS[arm].optimizer, ARMS[arm].learning)

    def check(self) -> ScenarioConfig:
        """Refuse a study that cannot run, before anything is written; returns its scenario."""
        if self.scale not in STUDY_SCALES:
            raise BaldwinError(f"--scale must be one of {', '.join(STUDY_SCALES)}, got {self.scale!r}")
        cfg = self.scenario_config()
        given = {k: getattr(cfg.evolution, k) for k in ("optimizer", "learning")
                 if getattr(cfg.evolution, k) != getattr(EvolutionConfig(), k)}
        if given:
            key, value = next(iter(given.items()))
            raise BaldwinError(f"{self.scenario}: [evolution] {key} = {value!r}, but the study's arms set the optimizer "
                               "and the learning: remove the key from the scenario")
        for seed in self.campaign_seeds:
            for arm in self.arms:
                check_request(cfg, self.campaign(seed), self.ga(cfg, arm))
        size = self.size
        require_lifetimes(cfg, size.trials * size.generations * len(self.development_seeds) * len(LEARNING_MODES),
                          "the assimilation tests of an arm", "choose a smaller --scale")
        return cfg


STUDY_SCHEMA: records.Schema = {
    "scenario": records.text(), "scale": records.choice(tuple(STUDY_SCALES)),
    "arms": records.items(records.choice(ARM_NAMES), least=1), "campaign_seeds": records.items(records.integer(0, MAX_SEED), least=1)}
"""OUT/study.json of a Baldwin-effect study: every field of `BaldwinStudy`."""
TIMES = records.mapping(records.mapping(records.number(0)))
"""OUT/wall_times.json: per arm, the seconds (and robot-ticks) of each of its phases."""


def read_study(directory: Path) -> BaldwinStudy | None:
    path = Path(directory) / STUDY_FILE
    if not path.is_file():
        return None
    return BaldwinStudy(**records.read(path, STUDY_SCHEMA, "not a study directory written by `baldwin study baldwin-effect`"))


def assimilation_path(out: Path, seed: int, arm: str) -> Path:
    return seed_directory(out, seed) / ASSIMILATION / f"{arm}.csv"


def assimilation_tests(run_directory: Path, arm: str, seed: int, seeds: np.ndarray, backend: Backend) -> tuple[str, int]:
    """Every generation's elite of every trial on `seeds`, with learning on and with its learning rates
    at 0, in one batch: (the CSV rows of ASSIMILATION_COLUMNS, robot-ticks run)."""
    run = load_run(run_directory)
    with run.store:
        elites = np.array([genomes[ranking(result.fitness)[0]]
                           for t in range(run.campaign.trials) for genomes, result in
                           (run.generation(t, g) for g in range(run.campaign.generations))])
        scenario = run.scenario
    k = len(seeds)
    genomes = np.concatenate([np.repeat(elites, k, axis=0), np.repeat(without_learning(elites), k, axis=0)])
    result = evaluate_pairs(scenario, genomes, np.tile(seeds, 2 * len(elites)), backend)
    per = lambda values: np.asarray(values, dtype=float).reshape(2, len(elites), k).mean(axis=2)  # noqa: E731
    success, fitness, energy = per(result.survived), per(result.fitness), per(result.mean_energy)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(ASSIMILATION_COLUMNS)
    generations = run.campaign.generations
    for i, elite in enumerate(elites):
        for m, mode in enumerate(LEARNING_MODES):
            writer.writerow([arm, seed, i // generations + 1, i % generations + 1, mode, repr(float(success[m, i])),
                             repr(float(fitness[m, i])), repr(float(energy[m, i])),
                             *(repr(float(elite[j])) for j in RATES.values())])
    return buffer.getvalue(), result.robot_ticks


def wall_times(directory: Path) -> dict:
    path = Path(directory) / WALL_TIMES
    return records.read(path, TIMES, "a corrupt study directory?") if path.is_file() else {}


def _add_times(directory: Path, arm: str, **measured: float) -> None:
    """Seconds (and robot-ticks) each arm's phases took on this machine, summed over the runs that worked on them."""
    times = wall_times(directory)
    mine = times.setdefault(arm, {})
    for key, value in measured.items():
        mine[key] = mine.get(key, 0) + value
    write_atomically(Path(directory) / WALL_TIMES, json.dumps(times, indent=1, sort_keys=True))


def run_baldwin_study(out: Path, study: BaldwinStudy, backend: Backend, display=None,
                      on_arm: Callable[[int, str, float], None] | None = None,
                      write: Callable[[Path, BaldwinStudy], list[Path]] | None = None) -> list[Path]:
    """Evolve, test and assimilation-test every arm of every campaign seed not yet done (resumable),
    then, still holding the study's lock, `write(out, study)` its outputs; returns what it wrote.
    `display(seed, arm, campaign)` -> a context manager with an `update` callback, or None for none."""
    cfg = study.check()
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise BaldwinError(f"{out} is a file, not a directory: choose another --out")
    held = read_study(out)  # read whole, and another study's directory refused, before the lock is taken
    if held is not None:
        claim(out, study, held)
    lock = RunLock(make_directory(out), "study baldwin-effect")
    lock.acquire()
    try:
        claim(out, study, read_study(out))
        protocol = parse_seeds(study.size.test_seeds)
        for seed in study.campaign_seeds:
            for arm in study.arms:
                directory, started = seed_directory(out, seed) / arm, time.perf_counter()
                campaign, ga = study.campaign(seed), study.ga(cfg, arm)
                if display is None:
                    run_campaign(cfg, campaign, ga, directory, backend).close()
                else:
                    with display(seed, arm, campaign) as shown:
                        run_campaign(cfg, campaign, ga, directory, backend, shown.update).close()
                evolved = time.perf_counter()
                run_tests(directory, protocol, backend).store.close()
                tested = time.perf_counter()
                path = assimilation_path(out, seed, arm)
                if not path.is_file():
                    rows, robot_ticks = assimilation_tests(directory, arm, seed, study.development_seeds, backend)
                    make_directory(path.parent)
                    write_atomically(path, rows)
                    _add_times(seed_directory(out, seed), arm, assimilation_s=time.perf_counter() - tested,
                               assimilation_robot_ticks=robot_ticks)
                _add_times(seed_directory(out, seed), arm, evolve_s=evolved - started, test_s=tested - evolved)
                if on_arm is not None:
                    on_arm(seed, arm, time.perf_counter() - started)
        return [] if write is None else write(out, study)
    finally:
        lock.release()
