"""Both simulators on a run's elites: every elite of a cohort on every seed in the project's kernels
and in ARGoS3, side by side (survival, fitness, mean energy, actions per phase), the fitness tests,
and per lifetime the tick of the first decision where the two differ.

ARGoS3 lifetimes are kept under RUN/argos/lifetimes/ as they finish (named by the integration's
sources and the experiment file), so an interrupted comparison resumes where it stopped."""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable

import numpy as np
from scipy import stats

from baldwin.argos.experiment import check_supported, default_occlusions, experiment
from baldwin.argos.install import Argos, source_digest
from baldwin.argos.lifetime import as_population, parsed, raw_lifetime
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import load_run
from baldwin.experiments.protocol import elite
from baldwin.simulate import MAX_SEED, decision_log, run_population
from baldwin.simulate.lifetimes import PopulationResult
from baldwin.sim.registry import world
from baldwin.store import records
from baldwin.store.files import write_atomically

SIMULATORS = ("baldwin", "argos")
OUTCOME_SCHEMA: records.Schema = {
    "seeds": records.items(records.integer(0, MAX_SEED), least=1), "occlusions": records.boolean,
    "fitness_mannwhitney_p": records.number(0, 1), "fitness_wilcoxon_p": records.number(0, 1),
    "identical_lifetimes": records.integer(0)}
"""The fields of RUN/argos/compare_<cohort>.json that `baldwin report` reads back (analysis/report.py)."""


def first_divergence(ours: np.ndarray, theirs: np.ndarray) -> int | None:
    """The start tick of the first decision where two decision logs differ (tick, action or target),
    None when they are identical; where one log is a prefix of the other, the first extra decision's tick."""
    width = ours.shape[1]
    n = min(len(ours), len(theirs))
    differ = np.nonzero((ours[:n] != theirs[:n, :width]).any(axis=1))[0]
    if differ.size:
        i = int(differ[0])
        return int(min(ours[i, 0], theirs[i, 0]))
    if len(ours) == len(theirs):
        return None
    return int((ours if len(ours) > n else theirs)[n, 0])


def _raw_path(directory: Path, argos: Argos, cfg, genome, cohort: str, trial: int, seed: int, occlusions: bool) -> Path:
    """Where one ARGoS3 lifetime is kept, named by what decides it: the integration's sources and the
    experiment file (genome, seed, world, occlusions)."""
    spec = experiment(cfg, genome, seed, argos.library, Path("result.json"), occlusions)
    key = hashlib.sha256(f"{source_digest()}\0{spec}".encode()).hexdigest()[:16]
    return directory / "argos" / "lifetimes" / f"{cohort}-t{trial + 1}-s{seed}-{key}.json"


def _kept(cfg, path: Path) -> dict[str, Any] | None:
    """A kept ARGoS3 lifetime, or None where it is absent or not one (it is then run again)."""
    try:
        return parsed(cfg, path.read_text(), str(path))
    except (OSError, BaldwinError):
        return None


def _argos_lifetime(argos: Argos, cfg, genome, seed: int, path: Path, occlusions: bool) -> dict[str, Any]:
    raw = _kept(cfg, path) if path.is_file() else None
    if raw is None:
        raw = raw_lifetime(argos, cfg, genome, seed, occlusions)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(path, json.dumps({**raw, "counts": raw["counts"].tolist(), "decisions": raw["decisions"].tolist()}))
    return raw


def _summary(result: PopulationResult) -> dict[str, float]:
    return {"survival": float(result.survived.mean()), "fitness": float(result.fitness.mean()),
            "mean_energy": float(result.mean_energy.mean())}


def _paired_p(ours: np.ndarray, theirs: np.ndarray) -> float:
    """Wilcoxon signed-rank p over the lifetimes' paired fitness differences (1.0 when all are 0)."""
    if np.all(ours == theirs):
        return 1.0
    return float(stats.wilcoxon(ours, theirs).pvalue)


def compare(directory: Path, cohort: str, seeds: list[int], argos: Argos, occlusions: bool | None = None,
            workers: int | None = None, progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Every trial's `cohort` elite on every seed in both simulators; writes RUN/argos/compare_<cohort>.csv
    (the side-by-side table), lifetimes_<cohort>.csv, compare_<cohort>.md (a Markdown section) and
    compare_<cohort>.json (the returned summary; `baldwin report` shows it beside the run's tables);
    with the occlusion setting that is not the scenario's default, compare_<cohort>_[no_]occlusions.*."""
    run = load_run(directory)
    with run.store:
        if not run.complete():
            raise BaldwinError(f"{directory}: evolution is not complete; finish it with the same `baldwin evolve` command first")
        cfg = run.scenario
        elites = [elite(run, trial, cohort)[1] for trial in range(run.campaign.trials)]
    check_supported(cfg)
    occlusions = default_occlusions(cfg) if occlusions is None else occlusions
    pairs = [(trial, seed) for trial in range(len(elites)) for seed in seeds]
    genomes = np.array([elites[trial] for trial, _ in pairs])
    ours = run_population(cfg, genomes, np.array([seed for _, seed in pairs]))

    def one(pair):
        trial, seed = pair
        path = _raw_path(directory, argos, cfg, elites[trial], cohort, trial, seed, occlusions)
        return _argos_lifetime(argos, cfg, elites[trial], seed, path, occlusions)

    with ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:  # each thread waits on an argos3
        raws = []
        for raw in pool.map(one, pairs):
            raws.append(raw)
            if progress is not None:
                progress(len(raws), len(pairs))
    theirs = as_population(cfg, raws)
    divergence = [first_divergence(decision_log(cfg, elites[trial], seed)["decisions"], raw["decisions"])
                  for (trial, seed), raw in zip(pairs, raws)]
    diverged = [t for t in divergence if t is not None]
    outcome: dict[str, Any] = {
        "scenario": cfg.scenario, "cohort": cohort, "seeds": list(seeds), "trials": len(elites),
        "occlusions": occlusions, "baldwin": _summary(ours), "argos": _summary(theirs),
        "fitness_mannwhitney_p": float(stats.mannwhitneyu(ours.fitness, theirs.fitness).pvalue)
        if not np.all(ours.fitness == theirs.fitness) else 1.0,
        "fitness_wilcoxon_p": _paired_p(ours.fitness, theirs.fitness),
        "first_divergence_tick_median": float(np.median(diverged)) if diverged else None,
        "identical_lifetimes": len(divergence) - len(diverged),
        "targets_moved_max_m": float(max(raw["targets_moved_max_m"] for raw in raws)),
    }
    out = directory / "argos"
    out.mkdir(exist_ok=True)
    table = side_by_side(cfg, ours, theirs)
    stem = output_stem(cfg, cohort, occlusions)
    outcome["table"] = str(out / f"{stem}.csv")
    write_atomically(out / f"{stem}.csv", _csv(["metric", *SIMULATORS, "difference"], table))
    write_atomically(out / f"lifetimes_{stem.removeprefix('compare_')}.csv", _lifetimes_csv(pairs, ours, theirs, divergence))
    write_atomically(out / f"{stem}.md", report_section(outcome, table))
    write_atomically(out / f"{stem}.json", json.dumps(outcome, indent=1))
    return outcome


def output_stem(cfg, cohort: str, occlusions: bool) -> str:
    """compare_<cohort>, with a suffix where the occlusion setting is not the scenario's default."""
    if occlusions == default_occlusions(cfg):
        return f"compare_{cohort}"
    return f"compare_{cohort}_{'occlusions' if occlusions else 'no_occlusions'}"


def side_by_side(cfg, ours: PopulationResult, theirs: PopulationResult) -> list[list]:
    """Rows (metric, baldwin, argos, argos - baldwin): the summary, then per lifetime and phase the
    mean selections of each action and the mean captures (of each colour in B)."""
    rows = []
    for key, a in _summary(ours).items():
        b = _summary(theirs)[key]
        rows.append([key, a, b, b - a])
    names = list(world(cfg).count_names)
    counted = [*world(cfg).action_names, *(n for n in names if n.startswith("CAPTURED"))]
    for name in counted:
        column = names.index(name)
        for phase, phase_name in enumerate(cfg.time.phases):
            a = float(ours.counts[:, phase, column].mean())
            b = float(theirs.counts[:, phase, column].mean())
            rows.append([f"{name} phase {phase + 1} {phase_name}", a, b, b - a])
    return rows


def _csv(header: list[str], rows: list[list]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([[f"{v:.6g}" if isinstance(v, float) else v for v in row] for row in rows])
    return buffer.getvalue()


def _lifetimes_csv(pairs, ours: PopulationResult, theirs: PopulationResult, divergence) -> str:
    rows = []
    for i, (trial, seed) in enumerate(pairs):
        rows.append([trial + 1, seed, *(v for r in (ours, theirs) for v in (int(r.ticks[i]), bool(r.survived[i]),
                                                                               float(r.fitness[i]), float(r.mean_energy[i]))),
                     "" if divergence[i] is None else divergence[i]])
    header = ["trial", "seed", *(f"{s}_{k}" for s in SIMULATORS for k in ("ticks", "survived", "fitness", "mean_energy")),
              "first_divergence_tick"]
    return _csv(header, rows)


def report_section(outcome: dict[str, Any], table: list[list]) -> str:
    """The comparison as a Markdown section of the report."""
    n = len(outcome["seeds"]) * outcome["trials"]
    lines = [f"## Scenario {outcome['scenario'].upper()} in ARGoS3: the {outcome['cohort']} elites",
             "",
             f"{outcome['trials']} elites x {len(outcome['seeds'])} seeds = {n} lifetimes in each simulator "
             f"(range-and-bearing occlusions {'on' if outcome['occlusions'] else 'off'}).",
             "",
             "| metric | baldwin | ARGoS3 | ARGoS3 - baldwin |", "|---|---:|---:|---:|"]
    lines += [f"| {m} | {a:.4g} | {b:.4g} | {d:+.4g} |" for m, a, b, d in table]
    median = outcome["first_divergence_tick_median"]
    lines += ["",
              f"Fitness: Mann-Whitney p = {outcome['fitness_mannwhitney_p']:.3g}, paired Wilcoxon p = "
              f"{outcome['fitness_wilcoxon_p']:.3g}. {outcome['identical_lifetimes']} of {n} lifetimes take identical "
              f"decisions throughout; the others first differ at tick {median:.0f} (median)." if median is not None else
              f"Fitness: Mann-Whitney p = {outcome['fitness_mannwhitney_p']:.3g}; all {n} lifetimes take identical decisions.",
              f"The targets were pushed at most {outcome['targets_moved_max_m']:.3f} m from where they stood.", ""]
    return "\n".join(lines)
