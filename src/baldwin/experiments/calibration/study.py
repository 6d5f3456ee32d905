"""The calibration study: an Optuna search over a scenario's open constants, each evaluation a campaign.

Every trial applies a setting to the scenario, runs the constraint checks, then a real reduced
campaign (the GA of 2.3 at the budget's size) whose per-generation statistics give the distance to
the thesis. The study lives in `STUDY_DIR/study.sqlite`; the same command resumes it.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import shutil
import sqlite3
import warnings
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from baldwin import rng
from baldwin.experiments.seeds import span
from baldwin.experiments.zones import MIN_SHARE, beta_zone_shares, has_zone_counts
from baldwin.experiments.calibration.space import SPACES, apply_setting, lookup, parse_fixes, resolve_space, with_defaults
from baldwin.experiments.calibration.targets import (BEHAVIOUR_SEEDS, TARGETS, behaviour_stats, distances,
                                                     generation_stats)
from baldwin.config import ScenarioConfig, config_digest, load_scenario
from baldwin.config.thesis import ACTIONS_A
from baldwin.errors import BaldwinError, ConfigError, is_a_directory
from baldwin.store.files import make_directory
from baldwin.store.sqlite import sqlite_problem
from baldwin.store.lock import FILES as LOCK_FILES
from baldwin.store.lock import RunLock
from baldwin.simulate import MAX_SEED, count_names, layout_for, run_population
from baldwin.store import config_differences

STUDY_FILE = "study.sqlite"
STUDY_NAME = "calibration"
FORMAT = "baldwin-calibration-1"
ZONE_GENOMES = 200
"""Random genomes of the β-zone check (Table 4.5 ranges, one simulation seed each)."""

Constraint = Callable[[ScenarioConfig], list]
"""A check of a setting: the list of its violations (empty when the setting is acceptable)."""


@dataclass(frozen=True)
class Budget:
    """What a calibration study spends: its trials and the campaign each trial evolves."""

    trials: int = 40
    """Optuna trials (settings evaluated) in all, counting those the study already holds."""
    campaign_trials: int = 3
    """GA trials of each evaluation's campaign."""
    generations: int = 50
    """Generations per GA trial; the last stands for the thesis's generation 50."""
    population: int = 100
    """Individuals per generation."""
    seed: int = 0
    """Seeds the sampler, the campaigns and the checks."""
    noise_repeats: int = 3
    """Extra campaign seeds on which the best and the shipped setting are re-evaluated."""

    def check(self) -> None:
        for name, value, least in (("--trials", self.trials, 1), ("--campaign-trials", self.campaign_trials, 1),
                                   ("--generations", self.generations, 1), ("--population", self.population, 5),
                                   ("--noise-repeats", self.noise_repeats, 0)):
            if value < least:
                raise BaldwinError(f"{name} must be at least {least}, got {value}")
        if not 0 <= self.seed <= MAX_SEED:
            raise BaldwinError(f"--seed must be an integer in [0, {MAX_SEED}], got {self.seed}")

    def identity(self) -> dict:
        """What every stored evaluation depends on (the trial and repeat counts may grow)."""
        return {k: v for k, v in asdict(self).items() if k not in ("trials", "noise_repeats")}


def _digest(value: Any) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True, default=str).encode()).hexdigest()[:16]


def beta_zone_seeds(seed: int, n: int = ZONE_GENOMES) -> np.ndarray:
    """The β-zone check's simulation seeds: 63-bit hashes of the study's seed, as training seeds are."""
    return np.array([rng.derive_key("calibrate", "beta-zones", seed, k) & MAX_SEED for k in range(n)], dtype=np.int64)


def beta_zone_violations(cfg: ScenarioConfig, seed: int, n: int = ZONE_GENOMES) -> list[str]:
    """A random generation (Table 4.5 genomes, own seeds) must use every β zone for >= MIN_SHARE."""
    genomes = layout_for(cfg).random(rng.derive_key("calibrate", "beta-zones", cfg.scenario, seed), n)
    shares = beta_zone_shares(run_population(cfg, genomes, beta_zone_seeds(seed, n)))
    return [f"beta zone {zone} holds {share:.1%} of a random generation's decisions (< {MIN_SHARE:.0%})"
            for zone, share in shares.items() if share < MIN_SHARE]


def default_constraints(cfg: ScenarioConfig, seed: int) -> tuple[dict[str, Constraint], list[str]]:
    """The task-design check (baldwin.experiments.baselines), the learnability check (baldwin.experiments.learnability) and
    the β-zone check."""
    from baldwin.experiments.baselines import task_design_violations
    from baldwin.experiments.learnability import learnability_violations

    active: dict[str, Constraint] = {"task_design": task_design_violations, "learnability": learnability_violations}
    notes = []
    if has_zone_counts(count_names(cfg)):
        active["beta_zones"] = partial(beta_zone_violations, seed=seed)
    else:
        notes.append("beta-zone check skipped: the kernels do not count decisions per beta zone")
    return active, notes


def development_seeds() -> dict[str, str]:
    """The seeds the objective and the checks run on, in a study's identity: a study made on other
    seeds is not resumed."""
    from baldwin.experiments.baselines import DESIGN_SEEDS
    from baldwin.experiments.learnability import A_SEEDS, B_SEEDS

    return {"behaviour": span(BEHAVIOUR_SEEDS), "task_design": span(DESIGN_SEEDS),
            "learnability_a": span(A_SEEDS), "learnability_b": span(B_SEEDS)}


def _optuna():
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


@contextlib.contextmanager
def _exclusive(directory: Path) -> Iterator[None]:
    """The study directory's owner lock (the same as a run directory's, baldwin.store.lock); a
    fault of the study's SQLite file under Optuna (a full disk, a directory in its place) is one line."""
    from sqlalchemy.exc import SQLAlchemyError

    lock = RunLock(directory, "calibrate").acquire()
    try:
        yield
    except (SQLAlchemyError, _optuna().exceptions.StorageInternalError) as err:
        cause = err  # Optuna's StorageInternalError wraps SQLAlchemy's error, which wraps SQLite's
        while cause is not None and not isinstance(cause, sqlite3.DatabaseError):
            cause = getattr(cause, "orig", None) or cause.__cause__
        raise sqlite_problem(directory / STUDY_FILE, cause or sqlite3.DatabaseError(str(err))) from None
    finally:
        lock.release()


class CalibrationStudy:
    """One study directory: the resolved scenario, search space, constraints and the Optuna study."""

    def campaign_of(self, repeat: int):
        """(CampaignConfig, GAConfig) of an evaluation's campaign (`repeat`: its campaign seed's index): the
        scenario's [evolution] settings at the budget's population."""
        from baldwin.config import EvolutionConfig
        from baldwin.evolve.campaign import CampaignConfig
        from baldwin.evolve.ga import GAConfig

        b = self.budget
        evolution = EvolutionConfig.model_validate(self.base.get("evolution", {}))
        return (CampaignConfig(trials=b.campaign_trials, generations=b.generations, seed=self.campaign_seed(repeat)),
                GAConfig.from_evolution(evolution, population=b.population))

    def check_campaigns(self, scenario) -> None:
        """Refuse, before the study is opened, campaigns that `evolve` would refuse (counts past their
        bounds, a generation too large for memory), naming the calibrate flag."""
        from baldwin.evolve.campaign import check_request

        campaign, ga = self.campaign_of(0)
        try:
            check_request(scenario, campaign, ga)
        except BaldwinError as refused:
            raise BaldwinError(str(refused).replace("--trials", "--campaign-trials")) from None

    def __init__(self, scenario: str, directory: Path, budget: Budget, space_file: Path | None = None,
                 fixes: list[str] = (), constraints: dict[str, Constraint] | None = None,
                 on_event: Callable[[str], None] | None = None):
        budget.check()
        self.source, self.directory, self.budget = scenario, Path(directory), budget
        shipped = load_scenario(scenario)
        self.base = with_defaults(shipped.model_dump(mode="json"), shipped, SPACES[shipped.scenario])
        self.kind = self.base["scenario"]
        self.check_campaigns(shipped)
        self.targets = TARGETS[self.kind]
        self.fixed = parse_fixes(list(fixes), self.base)
        self.params, self.notes = resolve_space(self.kind, self.base, self.fixed, space_file)
        if constraints is None:
            constraints, skipped = default_constraints(apply_setting(self.base, self.fixed), budget.seed)
            self.notes += skipped
        self.constraints = constraints
        self.on_event = on_event or (lambda line: None)
        self.identity = json.loads(json.dumps({
            "format": FORMAT, "scenario": self.kind, "base_config": config_digest(shipped),
            "fixed": self.fixed, "space": {p.key: p.to_dict() for p in self.params}, "budget": budget.identity(),
            "constraints": sorted(self.constraints), "targets": {t.name: t.to_dict() for t in self.targets},
            "seeds": development_seeds()}))

    # --- the study ---------------------------------------------------------------------------

    def prepare_directory(self) -> Path:
        directory = self.directory
        if directory.exists() and not directory.is_dir():
            raise BaldwinError(f"{directory} is a file, not a study directory: choose another --out")
        if (directory / STUDY_FILE).is_dir():  # (before the lock file is made)
            raise is_a_directory(directory / STUDY_FILE)
        if directory.is_dir() and not (directory / STUDY_FILE).exists() and any(
                p.name not in LOCK_FILES for p in directory.iterdir()):
            raise BaldwinError(f"{directory} is not empty and holds no calibration study ({STUDY_FILE}): "
                               "choose a new or empty --out")
        return make_directory(directory)

    def _open(self):
        """Create or reopen the study; refuse one made with other options; fail trials a kill left running."""
        directory = self.prepare_directory()
        optuna = _optuna()
        storage = optuna.storages.RDBStorage(f"sqlite:///{directory.resolve() / STUDY_FILE}")
        study = optuna.create_study(storage=storage, study_name=STUDY_NAME, direction="minimize", load_if_exists=True)
        stored = study.user_attrs.get("identity")
        if stored is None and study.trials:
            raise BaldwinError(f"{directory / STUDY_FILE} is not a baldwin calibration study: choose a new --out")
        if stored is None:
            study.set_user_attr("identity", self.identity)
        elif differences := config_differences(stored, self.identity):
            raise BaldwinError(f"{directory} holds a calibration study for another scenario, search space, budget or seeds: "
                               f"{'; '.join(differences)}; rerun with the same options or choose a new --out")
        for trial in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
            storage.set_trial_state_values(trial._trial_id, optuna.trial.TrialState.FAIL)  # killed mid-trial
        self.study = study
        return study

    def shipped_setting(self) -> dict[str, Any]:
        return {p.key: lookup(self.base, p.key) for p in self.params}

    def finished(self) -> list:
        states = self.study.get_trials(deepcopy=False)
        return [t for t in states if t.state.name in ("COMPLETE", "PRUNED")]

    def label(self, trial) -> int:
        """A trial's number in the log and the summary, from 1: its place among the finished trials.
        Optuna keeps a trial a kill interrupted (as FAIL) and numbers the rerun after it; here it takes
        no number, so a resumed study numbers its settings as an uninterrupted one does."""
        return 1 + sum(t.number < trial.number for t in self.finished())

    def run(self) -> dict:
        """Search to the trial budget, measure the noise, write calibration.json; the summary."""
        from baldwin.backends import get_backend
        from baldwin.experiments.calibration.summary import best_trial, summarize, write_outputs

        optuna = _optuna()
        with _exclusive(self.prepare_directory()):
            study = self._open()
            if not any(t.user_attrs.get("role") == "shipped" and t.state.name in ("COMPLETE", "PRUNED", "WAITING")
                       for t in study.get_trials(deepcopy=False)):
                with warnings.catch_warnings():  # a shipped value outside the searched range is still evaluated
                    warnings.simplefilter("ignore")
                    study.enqueue_trial(self.shipped_setting(), user_attrs={"role": "shipped"})
            self.backend = get_backend("threads", None, None)
            try:
                while len(self.finished()) < self.budget.trials:
                    study.sampler = self._sampler(optuna, len(self.finished()))
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                        study.optimize(self._objective, n_trials=1, catch=(),
                                       callbacks=[lambda _, trial: self.on_event(self._line(trial))])
                trials = [t for t in study.get_trials() if t.state.name == "COMPLETE"]
                if not trials:
                    raise BaldwinError(f"{self.directory}: no setting could be evaluated (see the trials' errors)")
                best, shipped = best_trial(trials), next((t for t in trials if t.user_attrs.get("role") == "shipped"), None)
                chosen = {best.number: best}
                if shipped is not None:
                    chosen.setdefault(shipped.number, shipped)
                noise = {number: self.noise(t) for number, t in chosen.items()}
            finally:
                self.backend.close()
            shutil.rmtree(self.directory / "campaigns", ignore_errors=True)
            summary = summarize(self, trials, noise)
            write_outputs(self.directory, summary, self)
            return summary

    def _sampler(self, optuna, finished: int):
        """A sampler per trial, seeded by (seed, trials finished so far); TPE ignores failed trials,
        so after a kill the rerun trial is proposed as it would have been without the kill."""
        seed = rng.derive_key("calibrate", "sampler", self.budget.seed, finished) & 0xFFFFFFFF
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            if hasattr(optuna.trial.Trial, "set_constraint"):  # Optuna >= 5: constraints set by the trial
                return optuna.samplers.TPESampler(seed=seed, multivariate=True)
            return optuna.samplers.TPESampler(seed=seed, multivariate=True, constraints_func=lambda t: t.user_attrs.get(
                "constraints", [0.0] * len(self.constraints)))

    def _objective(self, trial) -> float:
        optuna = _optuna()
        setting = {p.key: p.suggest(trial) for p in self.params}
        try:
            cfg = apply_setting(self.base, {**self.fixed, **setting})
        except ConfigError as err:
            trial.set_user_attr("error", str(err))
            raise optuna.TrialPruned(str(err)) from None
        violations = {name: [str(v) for v in check(cfg)] for name, check in self.constraints.items()}
        trial.set_user_attr("violations", [f"{name}: {v}" for name, found in violations.items() for v in found])
        if hasattr(trial, "set_constraint"):
            for name, found in violations.items():
                trial.set_constraint(name, float(len(found)))
        else:
            trial.set_user_attr("constraints", [float(len(found)) for found in violations.values()])
        stats = self.evaluate(cfg, repeat=0)
        distance = distances(stats, self.targets)
        trial.set_user_attr("stats", stats)
        trial.set_user_attr("distance", distance)
        return distance["total"]

    def _line(self, trial) -> str:
        head = f"calibrate {self.kind}: trial {self.label(trial)} ({len(self.finished())}/{self.budget.trials})"
        if trial.state.name != "COMPLETE":
            return f"{head} {trial.state.name.lower()}: {trial.user_attrs.get('error', 'not evaluated')}"
        d = trial.user_attrs["distance"]
        feasible = "feasible" if not trial.user_attrs["violations"] else f"{len(trial.user_attrs['violations'])} violation(s)"
        took = (trial.datetime_complete - trial.datetime_start).total_seconds()
        behaviour = f", behaviour {d['behaviour']:.2f}" if d.get("behaviour") else ""
        return (f"{head} distance {d['total']:.2f} (gen 1 {d['gen1']:.2f}, last {d['last']:.2f}{behaviour}), "
                f"{feasible}, {took:.0f} s")

    # --- evaluations ---------------------------------------------------------------------------

    def campaign_seed(self, repeat: int) -> int:
        return rng.derive_key("calibrate", self.kind, self.budget.seed, repeat) & MAX_SEED

    def evaluate(self, cfg: ScenarioConfig, repeat: int) -> dict[str, float]:
        """The statistics of one reduced campaign (repeat 0: the search's campaign seed): the eight
        training statistics, and where the scenario has behaviour targets those of its last elites.

        The campaign runs in STUDY_DIR/campaigns/<digest> (resumable if killed) and is deleted
        once its statistics are taken."""
        from baldwin.evolve.campaign import load_run, run_campaign, run_config

        campaign, ga = self.campaign_of(repeat)
        directory = self.directory / "campaigns" / _digest(run_config(cfg, campaign, ga))
        run_campaign(cfg, campaign, ga, directory, self.backend).close()
        run = load_run(directory)
        try:
            stats = generation_stats(run.store.generation_rows(), campaign.generations - 1)
            if any(t.group == "behaviour" for t in self.targets):
                stats.update(self.behaviour(run))
        finally:
            run.store.close()
        shutil.rmtree(directory)
        return stats

    def behaviour(self, run) -> dict[str, float]:
        """Table 4.11's statistics of every trial's last elite, on the behaviour seeds (kept apart
        from the test protocol's)."""
        from baldwin.experiments.protocol import elite

        genomes = np.concatenate([np.repeat(elite(run, trial, "last")[1][None, :], len(BEHAVIOUR_SEEDS), axis=0)
                                  for trial in range(run.campaign.trials)])
        seeds = np.tile(np.array(BEHAVIOUR_SEEDS), run.campaign.trials)
        result = run_population(run.scenario, genomes, seeds)
        return behaviour_stats({a: result.counts[:, :, result.count_names.index(a)] for a in ACTIONS_A})

    def noise(self, trial) -> list[dict[str, float]]:
        """The trial's statistics on its search seed and on `noise_repeats` further campaign seeds
        (each stored in the study as it finishes, so a resumed run does not repeat it)."""
        runs = [trial.user_attrs["stats"]]
        cfg = apply_setting(self.base, {**self.fixed, **trial.params})
        for repeat in range(1, self.budget.noise_repeats + 1):
            key = f"noise:{_digest(trial.params)}:{repeat}"
            stats = self.study.user_attrs.get(key)
            if stats is None:
                stats = self.evaluate(cfg, repeat)
                self.study.set_user_attr(key, stats)
                d = distances(stats, self.targets)
                self.on_event(f"calibrate {self.kind}: noise, trial {self.label(trial)} on campaign seed "
                              f"{repeat + 1}/{self.budget.noise_repeats + 1}: distance {d['total']:.2f}")
            runs.append(stats)
        return runs
