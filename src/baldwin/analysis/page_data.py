"""The data behind the documentation's numbers: the per-trial files shipped beside the pages under
docs/, read back into what the table functions take, and the summary tables recomputed from them.

A page quotes intervals and Holm p-values from summary tables (`comparison.csv`, `baldwin_effect.csv`,
`assimilation_tests.csv`), and each summary is shipped with the per-trial file it was computed from.
`recompute(summary)` rebuilds a summary from the per-trial file beside it with the functions, labels
and bootstrap keys the script or study used, so a test can hold the per-trial values, the summary and
the page's sentences to one another (tests/test_page_numbers.py; docs/guarantees.md).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from baldwin.analysis.replication import SeedTrials, pooled_table
from baldwin.analysis.tables import TRIAL_MEASURES, Table
from baldwin.analysis.trials import Paired, paired
from baldwin.errors import BaldwinError
from baldwin.store.files import write_atomically

TRIALS_COLUMNS = ["run", "campaign_seed", "trial", "cohort", *TRIAL_MEASURES]
"""A per-trial file of first and last elites (scripts/optimizer_comparison.py writes one)."""


def _rows(path: Path) -> list[dict]:
    with Path(path).open(newline="") as stream:
        return list(csv.DictReader(stream))


def is_trials_file(path: Path) -> bool:
    with Path(path).open(newline="") as stream:
        return next(csv.reader(stream), []) == TRIALS_COLUMNS


def read_trials(path: Path) -> dict[str, dict[int, SeedTrials]]:
    """Run -> campaign seed -> its first and last elites' per-trial values, in the file's order."""
    if not is_trials_file(path):
        raise BaldwinError(f"{path}: not a per-trial file (its columns must be {', '.join(TRIALS_COLUMNS)})")
    values: dict[str, dict[int, dict[str, dict[int, dict[str, float]]]]] = {}
    for r in _rows(path):
        by_trial = values.setdefault(r["run"], {}).setdefault(int(r["campaign_seed"]), {}).setdefault(r["cohort"], {})
        by_trial[int(r["trial"])] = {m: float(r[m]) for m in TRIAL_MEASURES}
    out = {}
    for run, seeds in values.items():
        for seed, cohorts in seeds.items():
            first, last = ({m: np.array([t[m] for _, t in sorted(cohorts[c].items())]) for m in TRIAL_MEASURES}
                           for c in ("first", "last"))
            out.setdefault(run, {})[seed] = SeedTrials(first, last)
    return out


def write_trials(path: Path, runs: dict[str, dict[int, SeedTrials]]) -> Path:
    """`trials_text(runs)` written to `path`."""
    return write_atomically(Path(path), trials_text(runs))


def trials_text(runs: dict[str, dict[int, SeedTrials]]) -> str:
    """Every run's first and last elites' per-trial values, one row per run, campaign seed, trial and
    cohort (trials counted from 1): the file `read_trials` reads."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(TRIALS_COLUMNS)
    for name, by_seed in runs.items():
        for seed, found in sorted(by_seed.items()):
            for cohort in ("first", "last"):
                values = getattr(found, cohort)
                for trial in range(len(values[TRIAL_MEASURES[0]])):
                    writer.writerow([name, seed, trial + 1, cohort, *(repr(float(values[m][trial])) for m in TRIAL_MEASURES)])
    return buffer.getvalue()


def seed_level(trials: dict[str, dict[int, SeedTrials]]) -> dict[tuple[str, int], dict[str, Paired]]:
    """(run, campaign seed) -> measure -> last against first over that seed's trials, as a run's own
    `*_test_trial_level` table computes it (the bootstrap labelled by the measure)."""
    return {(run, seed): {m: paired(t.first[m], t.last[m], m) for m in TRIAL_MEASURES}
            for run, seeds in trials.items() for seed, t in seeds.items()}


def _comparison(summary: Path) -> Table:
    """optimizers/comparison.csv from optimizers/trials.csv: the script's pooled table, each run
    against the base its row names."""
    runs = read_trials(summary.parent / "trials.csv")
    base_of = {r["run"]: r["base"] for r in _rows(summary) if r["base"]}
    bases = {name: (base, runs[base]) for name, base in base_of.items()}
    return pooled_table(runs, bases, key=summary.stem, title="")


def _study(directory: Path, arms: list[str], seeds: list[int]):
    from baldwin.experiments.baldwin_effect import BaldwinStudy
    return BaldwinStudy(directory.name, "full", tuple(arms), tuple(seeds))


def _arms(summary: Path) -> Table:
    """baldwin-effect/X/baldwin_effect.csv from last_elites.csv beside it."""
    from baldwin.analysis.baldwin_effect import MEASURES, arms_table

    rows = _rows(summary.parent / "last_elites.csv")
    arms, seeds = list(dict.fromkeys(r["arm"] for r in rows)), sorted({int(r["campaign_seed"]) for r in rows})
    elites = {arm: {s: {m: np.array([float(r[m]) for r in rows if r["arm"] == arm and int(r["campaign_seed"]) == s])
                        for m in MEASURES} for s in seeds} for arm in arms}
    return arms_table(_study(summary.parent, arms, seeds), elites)


def _signature(summary: Path) -> Table:
    """baldwin-effect/X/assimilation_tests.csv from assimilation.csv beside it."""
    from baldwin.analysis.baldwin_effect import signature_table

    rows = _rows(summary.parent / "assimilation.csv")
    arms, seeds = list(dict.fromkeys(r["arm"] for r in rows)), sorted({int(r["campaign_seed"]) for r in rows})
    return signature_table(_study(summary.parent, arms, seeds), rows)


RECOMPUTED = {"comparison.csv": ("trials.csv", _comparison), "baldwin_effect.csv": ("last_elites.csv", _arms),
              "assimilation_tests.csv": ("assimilation.csv", _signature)}
"""Summary file name -> (the per-trial file beside it, how the summary is computed from it)."""


def recompute(summary: Path) -> Table:
    """The summary table `summary` names, computed afresh from the per-trial file beside it."""
    summary = Path(summary)
    if summary.name not in RECOMPUTED:
        raise BaldwinError(f"{summary}: no per-trial file is known for it (known: {', '.join(RECOMPUTED)})")
    return RECOMPUTED[summary.name][1](summary)
