"""The generalisation study's table and figure (`baldwin study generalisation`, docs/generalisation.md).

Per cell (layout x training regime), from its store: the training rows of the first and the last
generation, the test protocol's first- vs last-elite comparison as the thesis computed it
(tables.test_comparison: Student's t and Mann-Whitney U p-values over lifetimes) and with the trial
as the unit (tables.trial_level: paired difference, bootstrap interval, paired Wilcoxon p), how many
last elites succeed on fewer than 20 % of the test seeds, and the mean gap between an elite's
training fitness and its test fitness. Across the cells: every p-value column Holm-adjusted (one
family per test and measure), and each regime's last elites against the baseline regime's on the
same layout. Cells compare at equal generations and, separately, at equal simulated lifetimes; each
row states its budget.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from baldwin.analysis import tables as table_module  # noqa: E402
from baldwin.analysis.figures import Figure, _save  # noqa: E402
from baldwin.analysis.tables import TRIAL_MEASURES, Table, _shown, markdown_table  # noqa: E402
from baldwin.analysis.trials import holm, unpaired_difference  # noqa: E402
from baldwin.errors import BaldwinError  # noqa: E402
from baldwin.evolve.campaign import Run, load_run  # noqa: E402
from baldwin.store.files import write_atomically  # noqa: E402
from baldwin.experiments.protocol import is_tested  # noqa: E402
from baldwin.experiments.study import Cell, Study, cells, read_study, wall_times  # noqa: E402

OVERFIT_SUCCESS = 0.2
"""A last elite whose test success rate is below this counts as overfitted (under 20 %)."""
KEY = "generalisation"
BASELINE = "fixed"
"""The regime every other is compared with on its layout: the thesis's."""
TRIAL_PARTS = ("trial difference", "trial CI low", "trial CI high", "Wilcoxon p")
TRIAL_COLUMNS = [f"{m} {part}" for m in TRIAL_MEASURES for part in TRIAL_PARTS]
P_COLUMNS = [f"{m} {test} p" for m in TRIAL_MEASURES for test in ("t-test", "Mann-Whitney", "Wilcoxon")]
HOLM_COLUMNS = [c.removesuffix(" p") + " Holm p" for c in P_COLUMNS]
BASELINE_PARTS = ("", " CI low", " CI high")
BASELINE_COLUMNS = [f"last {m} vs {BASELINE}{part}" for m in TRIAL_MEASURES for part in BASELINE_PARTS]
COLUMNS = ["layout", "regime", "training", "K seeds", "generations", "lifetimes per trial", "compared at",
           "gen 1 max fitness", "gen 1 mean fitness", "gen 1 success", "last gen max fitness", "last gen mean fitness",
           "last gen success", "test success first", "test success last", "success t-test p", "success Mann-Whitney p",
           "test fitness first", "test fitness last", "fitness t-test p", "fitness Mann-Whitney p", *TRIAL_COLUMNS,
           "last elites under 20 % success", "train-test fitness gap", *HOLM_COLUMNS, *BASELINE_COLUMNS, "wall time s"]
SHORT = {"gen 1 mean fitness": "g1 mean", "last gen max fitness": "gN max", "gen 1 success": "g1 succ", "last gen mean fitness": "gN mean",
         "last gen success": "gN succ", "test success first": "test succ first", "test success last": "test succ last",
         "success t-test p": "succ t p", "success Mann-Whitney p": "succ MWU p", "test fitness first": "test fit first",
         "test fitness last": "test fit last", "fitness t-test p": "fit t p", "fitness Mann-Whitney p": "fit MWU p",
         "last elites under 20 % success": "elites < 20 %", "train-test fitness gap": "train-test gap",
         "lifetimes per trial": "lifetimes/trial", "generations": "gens"}
MARKDOWN_COLUMNS = ["layout", "regime", "generations", "lifetimes per trial", "gen 1 mean fitness", "gen 1 success",
                    "last gen max fitness", "last gen mean fitness", "last gen success", "test success first", "test success last", "success t-test p",
                    "success Mann-Whitney p", "test fitness first", "test fitness last", "fitness t-test p",
                    "fitness Mann-Whitney p", "last elites under 20 % success", "train-test fitness gap"]


def lifetimes_per_trial(run: Run) -> int:
    """Simulated training lifetimes of one trial: K per evaluation; with a fixed training seed the
    elites' lifetimes are carried, not rerun, after generation 1."""
    c, ga = run.campaign, run.ga
    carried = ga.n_elite if c.training == "fixed" else 0
    return c.training_seeds * (ga.population + (c.generations - 1) * (ga.population - carried))


def compared_at(cell: Cell) -> str:
    if cell.regime.training_seeds == 1:
        return "both"
    return "equal generations" if cell.regime.generation_share == 1 else "equal lifetimes"


def finished_run(directory: Path) -> Run | None:
    """The run in `directory` if it is evolved and tested, else None (not run yet, or stopped)."""
    if not directory.is_dir():
        return None
    run = load_run(directory)
    if run.complete() and is_tested(run):
        return run
    run.store.close()
    return None


def cell_values(cell: Cell, run: Run, seconds: float | None) -> tuple[dict, dict[str, np.ndarray]]:
    """The cell's columns that need only its own store, and per measure its last elites' per-trial values."""
    d = table_module.load(run)
    comparison = {row[0]: row for row in table_module.test_comparison(d).rows}
    success, fitness = comparison["success rate"], comparison["fitness"]
    trials = run.campaign.trials
    last = {m: table_module.per_elite_means(d, "last", m) for m in TRIAL_MEASURES}
    train_fitness = d.generations[:, -1, 0]  # the elite's training fitness is its generation's maximum
    first_gen, last_gen = d.generations[:, 0].mean(axis=0), d.generations[:, -1].mean(axis=0)
    c = run.campaign
    values = dict(zip(COLUMNS, [  # the columns up to the lifetime-level tests, in order
        cell.layout, cell.regime.name, c.training, c.training_seeds, c.generations, lifetimes_per_trial(run),
        compared_at(cell), first_gen[0], first_gen[1], first_gen[3], last_gen[0], last_gen[1], last_gen[3],
        success[1], success[3], success[7], success[9], fitness[1], fitness[3], fitness[7], fitness[9]]))
    for measure, r in table_module.trial_level(d).items():
        values.update({f"{measure} {part}": v for part, v in zip(TRIAL_PARTS, (r.difference, r.ci_low, r.ci_high, r.wilcoxon_p))})
    values["last elites under 20 % success"] = f"{int((last['success'] < OVERFIT_SUCCESS).sum())} of {trials}"
    values["train-test fitness gap"] = float((train_fitness - last["fitness"]).mean())
    values["wall time s"] = float("nan") if seconds is None else round(seconds, 1)
    return values, last


def add_family_columns(cells_done: list[tuple[dict, dict[str, np.ndarray]]]) -> None:
    """The columns across cells: Holm per p-value column, and each cell's last elites against the
    baseline regime's on its layout (NaN for the baseline itself, or where it is not finished)."""
    for column, adjusted in zip(P_COLUMNS, HOLM_COLUMNS):
        for (values, _), p in zip(cells_done, holm([values[column] for values, _ in cells_done])):
            values[adjusted] = float(p)
    baselines = {values["layout"]: last for values, last in cells_done if values["regime"] == BASELINE}
    for values, last in cells_done:
        base = baselines.get(values["layout"]) if values["regime"] != BASELINE else None
        for measure in TRIAL_MEASURES:
            compared = (float("nan"),) * 3 if base is None else unpaired_difference(base[measure], last[measure], measure)
            values.update({f"last {measure} vs {BASELINE}{part}": v for part, v in zip(BASELINE_PARTS, compared)})


def study_table(directory: Path) -> tuple[Study, Table, list[str]]:
    """The study's table over its finished cells, and the names of the cells not finished."""
    directory = Path(directory)
    study = read_study(directory)
    times = wall_times(directory)
    size = study.size
    table = Table(f"{study.scenario}_{KEY}", f"Scenario {study.scenario.upper()}: generalisation by training regime and layout",
                  f"Per cell ({size.trials} trials x {size.population} individuals, test seeds {size.test_seeds}): training "
                  "rows of the first and last generation (means over trials); the first vs last elites on the test seeds "
                  "with Student's t and Mann-Whitney U p-values as the thesis computed them (lifetimes as independent "
                  "samples), and with the trial as the unit (the paired difference of the elites' means over their test "
                  "seeds, its 95 % cluster-bootstrap interval and the paired Wilcoxon p); the last elites with test "
                  "success under 20 %; the mean training-minus-test fitness of the last elites; every p-value Holm-adjusted "
                  "across the table's cells (one family per test and measure); and each regime's last elites against "
                  f"the {BASELINE} regime's on the same layout (difference of trial means, 95 % bootstrap interval "
                  "resampling each regime's trials).", COLUMNS)
    missing, done = [], []
    for cell in cells():
        run = finished_run(directory / cell.name)
        if run is None:
            missing.append(cell.name)
            continue
        try:
            done.append(cell_values(cell, run, times.get(cell.name)))
        finally:
            run.store.close()
    if not done:
        raise BaldwinError(f"{directory}: no cell of the study is evolved and tested yet; run `baldwin study generalisation` first")
    add_family_columns(done)
    table.rows = [[values[c] for c in COLUMNS] for values, _ in done]
    return study, table, missing


def _markdown_rows(table: Table, rows: list[list]) -> str:
    index = [table.columns.index(c) for c in MARKDOWN_COLUMNS]
    return markdown_table([SHORT.get(c, c) for c in MARKDOWN_COLUMNS], [[row[i] for i in index] for row in rows])


def _with_interval(row: list, col, estimate: str, low: str, high: str) -> str:
    """An estimate and its interval from three columns, or – where there is none."""
    value = row[col(estimate)]
    return "–" if not np.isfinite(value) else f"{_shown(value)} [{_shown(row[col(low)])}, {_shown(row[col(high)])}]"


def _trial_markdown(table: Table) -> str:
    """Per cell, the trial-level first-vs-last statistics and the comparison with the baseline regime."""
    col = table.columns.index
    short = {"success": "succ", "fitness": "fit"}
    head = ["layout", "regime"]
    head += [f"{short[m]} {part}" for m in TRIAL_MEASURES for part in ("last − first [95 % CI]", "Wilcoxon p", "Wilcoxon Holm p")]
    head += [f"last {short[m]} − {BASELINE} [95 % CI]" for m in TRIAL_MEASURES]
    rows = []
    for row in table.rows:
        cells = [row[0], row[1]]
        for m in TRIAL_MEASURES:
            cells += [_with_interval(row, col, *(f"{m} {part}" for part in TRIAL_PARTS[:3])),
                      row[col(f"{m} Wilcoxon p")], row[col(f"{m} Wilcoxon Holm p")]]
        for m in TRIAL_MEASURES:
            cells.append(_with_interval(row, col, *(f"last {m} vs {BASELINE}{part}" for part in BASELINE_PARTS)))
        rows.append(cells)
    return markdown_table(head, rows)


def markdown(study: Study, table: Table, missing: list[str]) -> str:
    at = table.columns.index("compared at")
    seconds = [row[-1] for row in table.rows if np.isfinite(row[-1])]
    parts = [f"### Scenario {study.scenario.upper()} ({study.scale} scale: {study.size.trials} trials x "
             f"{study.size.generations} generations x {study.size.population}, test seeds {study.size.test_seeds})", "",
             table.sentence, "",
             "At equal numbers of generations:", "",
             _markdown_rows(table, [r for r in table.rows if r[at] in ("both", "equal generations")]), "",
             "At equal numbers of simulated lifetimes (K-seed cells with generations / K):", "",
             _markdown_rows(table, [r for r in table.rows if r[at] in ("both", "equal lifetimes")]), "",
             "With the trial as the unit (every cell; Holm across the table's cells; each regime's last elites "
             f"against the {BASELINE} regime's on the same layout):", "",
             _trial_markdown(table), "",
             f"Wall time of the cells on this machine: {sum(seconds) / 60:.1f} min in all "
             f"({', '.join(f'{r[0]}-{r[1]} {r[-1] / 60:.1f} min' for r in table.rows)})."]
    if missing:
        parts += ["", f"Not finished yet: {', '.join(missing)}."]
    return "\n".join(parts) + "\n"


def study_figure(study: Study, table: Table, directory: Path) -> Figure:
    key = f"{study.scenario}_{KEY}"
    col = table.columns.index
    labels = [f"{r[0]}\n{r[1]}" for r in table.rows]
    x = np.arange(len(table.rows))
    fig, axes = plt.subplots(1, 2, figsize=(max(9, 0.9 * len(x) + 3), 4.2))
    for offset, cohort, colour in ((-0.2, "first", "#8c8c8c"), (0.2, "last", "#1f77b4")):
        axes[0].bar(x + offset, [r[col(f"test success {cohort}")] for r in table.rows], 0.4, color=colour,
                    label=f"{cohort}-generation elites")
    axes[0].set_ylabel("test success rate")
    axes[0].set_title("Test success on unseen seeds")
    axes[0].legend(loc="upper left", fontsize=8)
    gaps = [r[col("train-test fitness gap")] for r in table.rows]
    axes[1].bar(x, gaps, 0.6, color=["#d62728" if g > 0 else "#2ca02c" for g in gaps])
    axes[1].set_ylabel("training − test fitness of last elites")
    axes[1].set_title("Train-test fitness gap")
    for ax in axes:
        ax.set_xticks(x, labels, fontsize=7, rotation=90)
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(f"Scenario {study.scenario.upper()}: generalisation by layout and training regime")
    return Figure(key, f"Scenario {study.scenario.upper()}: generalisation", table.sentence, _save(fig, directory, key))


def write_outputs(directory: Path, into: Path | None = None) -> list[Path]:
    """DIR/<scenario>_generalisation.csv, .md and .png (or in `into`)."""
    directory = Path(directory)
    into = directory if into is None else Path(into)
    study, table, missing = study_table(directory)
    return [table.write_csv(into), write_atomically(into / f"{table.key}.md", markdown(study, table, missing)),
            study_figure(study, table, into).path]
