"""The headline numbers of a reproduction or a study over its campaign seeds (`--campaign-seeds`):
per run (a scenario, or a study's cell) and number, the mean and the spread over the seeds.

The headline numbers are those of the trial-level table (tables.trial_level): the last elites' test
success and fitness (means over the trials of each elite's mean over the test seeds) and the
differences last − first.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from baldwin.analysis.page_data import write_trials
from baldwin.analysis.replication import SeedTrials, collect, pooled_table
from baldwin.analysis.tables import Table
from baldwin.errors import BaldwinError
from baldwin.experiments.campaign_seeds import SUMMARY, TRIALS
from baldwin.store.files import write_atomically

COLUMNS = ["run", "measure", "campaign seeds", "mean", "std", "min", "max"]
MEASURES = {"last-elite test success": ("success", False), "last-elite test fitness": ("fitness", False),
            "trial-level success difference": ("success", True), "trial-level fitness difference": ("fitness", True)}
"""Headline number -> (the trial-level measure, whether it is the difference last − first)."""


def _headline(trials: SeedTrials, measure: str, difference: bool) -> float:
    """As the trial-level table has it: the mean over the trials of the last elites' values, or that
    minus the first elites' mean."""
    last = float(trials.last[measure].mean())
    return last - float(trials.first[measure].mean()) if difference else last


def summary_table(seed_directories: dict[int, Path], runs: dict[str, dict[int, SeedTrials]]) -> Table:
    """`runs`: replication.collect(seed_directories), each run's trials per seed."""
    seeds = ", ".join(map(str, seed_directories))
    table = Table(SUMMARY, "Headline numbers over campaign seeds",
                  f"Per run and headline number, over campaign seeds {seeds} (each evolved and tested in its own "
                  "seed-N directory): the number of seeds, the mean, the sample standard deviation, the minimum and "
                  "the maximum; the numbers are the trial-level table's (the last elites' test success and fitness "
                  "over the trials, and the paired differences last − first).", COLUMNS)
    for name, by_seed in runs.items():
        for headline, (measure, difference) in MEASURES.items():
            v = np.array([_headline(trials, measure, difference) for trials in by_seed.values()])
            table.rows.append([name, headline, len(v), v.mean(), v.std(ddof=1) if len(v) > 1 else 0.0, v.min(), v.max()])
    if not table.rows:
        raise BaldwinError(f"no run is evolved and tested in any of campaign seeds {seeds}")
    return table


def write_summary(out: Path, seed_directories: dict[int, Path], base_of: Callable[[str], str | None] | None = None) -> list[Path]:
    """OUT/campaign_seeds.csv and .md, the trials pooled over the seeds (analysis/replication.py)
    in OUT/campaign_seeds_pooled.csv and .md, and the per-trial values they pool in
    OUT/campaign_seeds_trials.csv; `base_of(run name)` names the run each is compared with."""
    written = []
    runs = collect(seed_directories)
    bases = None if base_of is None else {name: (base_of(name), runs[base_of(name)]) for name in runs
                                           if base_of(name) in runs and base_of(name) != name}
    for table in (summary_table(seed_directories, runs), pooled_table(runs, bases)):  # refuses before writing
        text = f"# {table.title}\n\n{table.sentence}\n\n{table.to_markdown()}\n"
        written += [table.write_csv(out), write_atomically(Path(out) / f"{table.key}.md", text)]
    return written + [write_trials(Path(out) / TRIALS, runs)]
