"""A self-contained HTML report that reads like the thesis's results chapter.

`write_report(root)` takes a run directory (with store.sqlite) or a directory of run directories
(`baldwin reproduce` writes `a/` and `b/`), and writes `root/report/index.html` with every figure
embedded (PNG, base64) and beside it in `figures/`, and every table as HTML and as CSV in `tables/`.
"""

from __future__ import annotations

import base64
import html
from datetime import datetime, timezone
from pathlib import Path

import baldwin
from baldwin.analysis import calibration
from baldwin.analysis import figures as fig_module
from baldwin.analysis import tables as table_module
from baldwin.analysis.replays import Page, Replays, run_pages
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import load_run
from baldwin.store.files import make_directory, read_bounded, write_atomically
from baldwin.store import STORE_NAME, records
from baldwin.experiments.protocol import require_tested
from baldwin.experiments.study import is_study

STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
h1 { margin-bottom: 0.2em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; } h3 { margin-top: 1.6em; }
p.what { color: #444; margin: 0.3em 0 0.6em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.4em 0 1em; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.5em; text-align: right; }
th { background: #f4f4f4; } td:first-child, th:first-child { text-align: left; }
img { max-width: 100%; border: 1px solid #eee; }
.meta { color: #666; font-size: 0.85em; }
"""


def run_directories(root: Path) -> list[Path]:
    root = Path(root)
    if not root.is_dir():
        reason = "does not exist" if not root.exists() else "is a file"
        raise BaldwinError(f"{root} {reason}: give a run directory, or a directory of them (as reproduce writes)")
    if (root / STORE_NAME).is_file():
        return [root]
    try:
        found = sorted(p.parent for p in root.glob(f"*/{STORE_NAME}"))
    except OSError as err:
        raise BaldwinError(f"cannot read {root}: {err.strerror}") from None
    if not found:
        raise BaldwinError(f"{root} holds no baldwin run ({STORE_NAME} in it or in a subdirectory)")
    return found


def _figure_html(figure) -> str:
    data = base64.b64encode(figure.path.read_bytes()).decode("ascii")
    return (f"<h3>{html.escape(figure.title)}</h3><p class='what'>{html.escape(figure.sentence)}</p>"
            f"<img alt='{html.escape(figure.title)}' src='data:image/png;base64,{data}'>")


def _table_html(table) -> str:
    return (f"<h3>{html.escape(table.title)}</h3><p class='what'>{html.escape(table.sentence)} "
            f"<a href='tables/{table.key}.csv'>CSV</a></p>{table.to_html()}")


def _present(tables: dict, figures: dict, key: str, missing: str) -> list[str]:
    """The table and figure of `key` where the run has them, else the sentence saying why not."""
    if key not in tables:
        return [f"<p class='what'>{html.escape(missing)}</p>"]
    return [_table_html(tables[key])] + ([_figure_html(figures[key])] if key in figures else [])


COMPARISON_BYTES = 1 << 20
"""Largest ARGoS3 comparison file the report reads."""


def argos_tables(directory: Path, scenario: str, tables: Path) -> list[table_module.Table]:
    """The run's comparisons with ARGoS3 (`baldwin argos compare` writes RUN/argos/compare_<cohort>.*),
    each written to `tables` too; none where the run has not been compared."""
    from baldwin.argos.compare import OUTCOME_SCHEMA, SIMULATORS
    from baldwin.experiments.protocol import COHORTS

    found = []
    for cohort in COHORTS:
        summary, table = directory / "argos" / f"compare_{cohort}.json", directory / "argos" / f"compare_{cohort}.csv"
        if not (summary.is_file() and table.is_file()):
            continue
        rerun = f"rerun `baldwin argos compare {directory}`"
        outcome = records.parse(read_bounded(summary, COMPARISON_BYTES, "an ARGoS3 comparison"), OUTCOME_SCHEMA,
                                str(summary), rerun)
        columns = ["metric", *SIMULATORS, "difference"]
        rows = [[r[c] for c in columns] for r in records.read_table(
            table, {c: None if c == "metric" else records.number_text() for c in columns}, rerun)]
        p_mwu, p_w, n = outcome["fitness_mannwhitney_p"], outcome["fitness_wilcoxon_p"], len(outcome["seeds"])
        found.append(table_module.Table(
            f"{scenario}_argos_{cohort}", f"Scenario {scenario.upper()} in ARGoS3: the {cohort} elites",
            f"Every {cohort} elite on {n} seeds in this project's kernels and in ARGoS3, the thesis's simulator "
            f"(range-and-bearing occlusions {'on' if outcome['occlusions'] else 'off'}; docs/argos.md); fitness "
            f"Mann-Whitney p = {p_mwu:.3g}, paired Wilcoxon p = {p_w:.3g}; {outcome['identical_lifetimes']} "
            "lifetimes take identical decisions in both.",
            ["metric", "baldwin", "ARGoS3", "ARGoS3 - baldwin"], rows))
        found[-1].write_csv(tables)
    return found


def _ready_run(directory: Path):
    """The run, reopened read-only, if it is evolved and tested to the protocol's end."""
    run = load_run(directory)
    try:
        if not run.complete():
            raise BaldwinError(f"{directory}: evolution is not complete; finish `baldwin evolve` first")
        require_tested(run)
    except BaseException:
        run.store.close()
        raise
    return run


def _scenario_section(run, out: Path, pages: list[Page] | str, replays: Replays) -> str:
    directory = run.directory
    data = table_module.load(run)
    tables = {t.key.split("_", 1)[1]: t for t in table_module.all_tables(data) + calibration.calibration_tables(data)}
    for table in tables.values():
        table.write_csv(out / "tables")
    figures = {f.key.split("_", 1)[1]: f for f in fig_module.all_figures(data, out / "figures")}
    s = data.scenario.upper()
    c = run.campaign
    parts = [
        f"<h2>Scenario {s}</h2>",
        f"<p class='meta'>Run {html.escape(str(directory))}: {c.trials} trials × {c.generations} generations × "
        f"{run.ga.population} individuals, campaign seed {c.seed}, training arena: {c.training}.</p>",
        "<p>Evolution: how the population's fitness and survival changed over the generations.</p>",
        _table_html(tables["evolution"]), _figure_html(figures["fitness_evolution"]),
        _figure_html(figures["success_evolution"]), _table_html(tables["evolution_trials"]),
        "<p>Parameters: what the genetic algorithm selected.</p>",
        _table_html(tables["parameters"]), _table_html(tables["elites"]),
        "<p>Test protocol (4.2.1): the first- and last-generation elites of every trial on seeds never used in "
        "training.</p>",
        _table_html(tables["test_comparison"]), _table_html(tables["test_trial_level"]),
        _figure_html(figures["first_vs_last"]),
        _table_html(tables["test_trials"]), _figure_html(figures["test_fitness_per_elite"]),
        _figure_html(figures["test_success_per_elite"]),
        "<p>Behaviour: what the evolved learners do in each environment phase.</p>",
        _table_html(tables["behaviour"]), _figure_html(figures["behaviour"]),
        *_present(tables, figures, "behaviour_ticks", table_module.NO_TICKS),
        *([_table_html(tables["behaviour_thesis"])] if "behaviour_thesis" in tables else []),
        *(_table_html(t) for t in argos_tables(directory, data.scenario, out / "tables")),
    ]
    if "colour_captures" in tables:
        parts += [_table_html(tables["colour_captures"]), _figure_html(figures["colour_captures"])]
    parts += [
        f"<p id='calibration-{data.scenario}'>Calibration: this run beside the training numbers the thesis shares, "
        "where its decisions fall among the β zones, and what the baselines (scripted strategies, the no-evolution "
        "actor-critic, PPO where stored) score on its test seeds.</p>",
        _table_html(tables["thesis_training"]),
        *_present(tables, figures, "beta_zones", calibration.NO_ZONES),
        *_present(tables, figures, "baselines", "No baselines table."),
        *(_table_html(tables[key]) for key in ("baselines_environments",) if key in tables),
        _replays_html(pages, replays),
    ]
    return "\n".join(parts)


def _replays_html(pages: list[Page] | str, replays: Replays) -> str:
    """The links to a run's replay pages (analysis/replays.py), once they are written."""
    if isinstance(pages, str):
        return f"<h3>Replays</h3><p class='what'>{html.escape(pages, quote=False)}</p>"
    replays.wait(pages)
    links = [f"<a href='replays/{p.path.name}'>trial {trial + 1}</a>" for trial, p in enumerate(pages)]
    return (f"<h3>Replays</h3><p class='what'>Each trial's last-generation elite living its lifetime on test seed "
            f"{pages[0].seed}: the arena, the robot with its cone, and a timeline of battery, β and δ "
            f"(self-contained pages).</p><p>{' · '.join(links)}</p>")


def _study_section(root: Path, out: Path) -> str:
    """A generalisation study (`baldwin study generalisation`): its table and figure."""
    from baldwin.analysis.generalisation import study_figure, study_table

    study, table, missing = study_table(root)
    make_directory(out / "tables")
    make_directory(out / "figures")
    table.write_csv(out / "tables")
    note = f"<p class='what'>Not finished yet: {html.escape(', '.join(missing))}.</p>" if missing else ""
    return (f"<h2>Generalisation study, scenario {study.scenario.upper()}</h2>" + _table_html(table) + note
            + _figure_html(study_figure(study, table, out / "figures")))


def write_report(root: Path) -> Path:
    """Write the HTML report (`baldwin report`): tables, figures and replay pages.

    Args:
        root: a run directory, a directory of runs (`reproduce --out`), or a generalisation study.

    Returns:
        The page written, `root/report/index.html` (its tables as CSV in `root/report/tables`).

    Raises:
        BaldwinError: no run under `root`, or a run whose evolution or test protocol is not
            finished, named with the command that finishes it; nothing is written then.
    """
    root = Path(root)
    out = root / "report"
    runs = []
    try:
        if is_study(root):
            sections = [_study_section(root, out)]
        else:
            for directory in run_directories(root):  # every run is checked before anything is written
                runs.append(_ready_run(directory))
            make_directory(out / "tables")
            pages = [run_pages(run, out) for run in runs]  # recorded while the tables and figures are made
            with Replays([page for listed in pages if not isinstance(listed, str) for page in listed]) as replays:
                sections = [_scenario_section(run, out, listed, replays) for run, listed in zip(runs, pages)]
    finally:
        for run in runs:
            run.store.close()
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>baldwin results</title><style>{STYLE}</style>"
            f"</head><body><h1>Results</h1><p class='meta'>baldwin {baldwin.__version__}, written {stamp}. Every "
            "number below comes from the run's store; tables are also in tables/*.csv, figures in figures/*.png.</p>"
            + "\n".join(sections) + "</body></html>")
    return write_atomically(out / "index.html", page)
