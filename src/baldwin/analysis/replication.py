"""Claims over campaign seeds, the trial as the unit: every run's trials pooled over its campaign seeds
(`--campaign-seeds`: OUT/seed-N/<run>/), first against last elites, and runs against a base run.

A campaign seed's trials are independent evolutions like those of another seed, so pooling 3 seeds of
10 trials gives 30 paired trials: the paired difference last − first with its cluster-bootstrap
interval and the paired Wilcoxon p over them (analysis/trials.py), beside each seed's own difference
(how far one seed's answer moves). A run against its base (an option against the plain task, a
regime against `fixed`) compares the two runs' pooled last elites: the difference of the trial means
with a bootstrap interval and the two-sided Mann–Whitney U p over trials. Every p is Holm-adjusted
across its table's family: one family per measure and kind of test.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baldwin.analysis import tables as table_module
from baldwin.analysis.generalisation import finished_run
from baldwin.analysis.tables import TRIAL_MEASURES, Table
from baldwin.analysis.trials import holm, mann_whitney_p, paired, unpaired_difference
from baldwin.errors import BaldwinError
from baldwin.experiments.campaign_seeds import POOLED
from baldwin.store import STORE_NAME


@dataclass
class SeedTrials:
    """One run at one campaign seed: per measure, the first and the last elites' per-trial values."""

    first: dict[str, np.ndarray]
    last: dict[str, np.ndarray]
    scenario: str = ""
    """The run's world kind ("a", "b")."""


def trials_of(directory: Path) -> SeedTrials | None:
    """The per-trial values of the run in `directory`, or None if it is not evolved and tested."""
    run = finished_run(Path(directory))
    if run is None:
        return None
    try:
        d = table_module.load(run)
        return SeedTrials({m: table_module.per_elite_means(d, "first", m) for m in TRIAL_MEASURES},
                          {m: table_module.per_elite_means(d, "last", m) for m in TRIAL_MEASURES}, d.scenario)
    finally:
        run.store.close()


def collect(seed_directories: dict[int, Path], strict: str | None = None) -> dict[str, dict[int, SeedTrials]]:
    """Run name (its directory's name inside seed-N) -> campaign seed -> its trials, for the runs that
    are evolved and tested. With `strict` (what a refusal tells the user to do), a run there that is
    not evolved and tested, or a seed directory that holds no run, is refused instead of skipped."""
    runs: dict[str, dict[int, SeedTrials]] = {}
    for seed, directory in seed_directories.items():
        stores = sorted(Path(directory).glob(f"*/{STORE_NAME}"))
        if strict and not stores:
            raise BaldwinError(f"{directory} holds no run: {strict}")
        for store in stores:
            found = trials_of(store.parent)
            if found is None and strict:
                raise BaldwinError(f"{store.parent} is not evolved and tested yet: {strict}")
            if found is not None:
                runs.setdefault(store.parent.name, {})[seed] = found
    return runs


def seeds_in(out: Path) -> dict[int, Path]:
    """Campaign seed -> its directory, of the --out of a `--campaign-seeds` command (OUT/seed-N)."""
    out = Path(out)
    what = "the --out of a `baldwin reproduce --campaign-seeds` command"
    if not out.is_dir():
        raise BaldwinError(f"{out} {'is not a directory' if out.exists() else 'does not exist'}: give {what}")
    found = {int(m.group(1)): d for d in sorted(out.iterdir()) if (m := re.fullmatch(r"seed-([0-9]+)", d.name)) and d.is_dir()}
    if not found:
        raise BaldwinError(f"{out} holds no seed-N directory: give {what}")
    return found


def against_base(outs: list[Path], base_out: Path):
    """The runs of several `--campaign-seeds` outs and of a base out (its runs named by their world
    kind, `a`, `b`), each run with the base run of its kind: (runs, bases) for `pooled_table`. Every
    run there must be evolved and tested, and every run's kind must have its base run."""
    finish = "finish its `baldwin reproduce --campaign-seeds` (a rerun resumes it) before comparing"
    base = collect(seeds_in(base_out), finish)
    runs = {}
    for out in outs:
        runs.update(collect(seeds_in(out), finish))
    kind = {name: next(iter(by_seed.values())).scenario for name, by_seed in {**runs, **base}.items()}
    lacking = [name for name in runs if name not in base and kind[name] not in base]
    if lacking:
        raise BaldwinError(f"{base_out} holds no base run {kind[lacking[0]]!r} for {lacking[0]}: give --base the --out "
                           "of `baldwin reproduce --campaign-seeds ...` over the plain tasks a and b")
    runs.update(base)
    return runs, {name: (kind[name], base[kind[name]]) for name in runs if name not in base}


def _pooled(by_seed: dict[int, SeedTrials], cohort: str, measure: str) -> np.ndarray:
    return np.concatenate([getattr(t, cohort)[measure] for _, t in sorted(by_seed.items())])


COLUMNS = ["run", "measure", "campaign seeds", "trials", "first", "last", "difference", "ci95_low", "ci95_high",
           "paired_wilcoxon_p", "holm_p", "seed difference min", "seed difference max", "seeds with last > first"]
BASE_COLUMNS = ["base", "last − base", "vs base ci95_low", "vs base ci95_high", "vs base mwu_p", "vs base holm_p"]


def pooled_table(runs: dict[str, dict[int, SeedTrials]], bases: dict[str, tuple[str, dict[int, SeedTrials]]] | None = None,
                 key: str = POOLED, title: str = "Pooled over campaign seeds") -> Table:
    """One row per run and measure (TRIAL_MEASURES): its trials pooled over its seeds, last against
    first; with `bases` (run name -> (base name, the base's trials)) also its last elites against the
    base's. Holm families: per measure, the first-vs-last p-values of every row; and the vs-base ones."""
    with_base = bases is not None
    table = Table(key, title,
                  "Per run and measure, the trials of every campaign seed pooled (each trial's first and last elite "
                  "summarised by its success rate or mean fitness over the test seeds): the means over the trials, "
                  "the paired difference last − first with its 95 % cluster-bootstrap interval and the paired Wilcoxon "
                  "p, Holm-adjusted per measure over the table's rows; the smallest and largest difference of a "
                  "single campaign seed, and in how many seeds the last elites beat the first"
                  + ("; and the last elites against the base run's, the difference of the trial means with a 95 % "
                     "bootstrap interval and the Mann–Whitney U p over trials, Holm-adjusted per measure." if with_base else "."),
                  COLUMNS + (BASE_COLUMNS if with_base else []))
    rows, p_first_last, p_base = [], [], []
    for name, by_seed in runs.items():
        for measure in TRIAL_MEASURES:
            r = paired(_pooled(by_seed, "first", measure), _pooled(by_seed, "last", measure), f"{name} {measure}")
            per_seed = [float(t.last[measure].mean() - t.first[measure].mean()) for t in by_seed.values()]
            row = [name, measure, ", ".join(map(str, sorted(by_seed))), r.n, r.first, r.last, r.difference, r.ci_low,
                   r.ci_high, r.wilcoxon_p, None, min(per_seed), max(per_seed), f"{sum(d > 0 for d in per_seed)} of {len(per_seed)}"]
            p_first_last.append((len(rows), measure, r.wilcoxon_p))
            if with_base:
                base = bases.get(name)
                if base is None:
                    row += ["", float("nan"), float("nan"), float("nan"), float("nan"), None]
                else:
                    base_name, base_seeds = base
                    ours, theirs = _pooled(by_seed, "last", measure), _pooled(base_seeds, "last", measure)
                    difference, low, high = unpaired_difference(theirs, ours, f"{name} vs {base_name} {measure}")
                    p = mann_whitney_p(theirs, ours)
                    row += [base_name, difference, low, high, p, None]
                    p_base.append((len(rows), measure, p))
            rows.append(row)
    holm_per_measure(rows, p_first_last, COLUMNS.index("holm_p"))
    if with_base:
        holm_per_measure(rows, p_base, len(COLUMNS) + BASE_COLUMNS.index("vs base holm_p"))
    table.rows = rows
    return table


def holm_per_measure(rows: list[list], tested: list[tuple[int, str, float]], column: int) -> None:
    """Holm over each measure's p-values in `tested` (row index, measure, p), written to `column`;
    NaN in the rows no test wrote."""
    for measure in dict.fromkeys(m for _, m, _ in tested):
        family = [(i, p) for i, m, p in tested if m == measure]
        for (i, _), adjusted in zip(family, holm([p for _, p in family])):
            rows[i][column] = float(adjusted)
    for row in rows:
        if row[column] is None:
            row[column] = float("nan")
