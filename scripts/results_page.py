"""Write docs/explanation/results.md from a reproduction's report tables, so the page is regenerated
from a run, never pasted:

    baldwin reproduce --out reproduction
    python scripts/results_page.py reproduction > docs/explanation/results.md

Given a reproduction over several campaign seeds (`baldwin reproduce --campaign-seeds 0-2`), the page
shows the first seed's run and adds the replication over all of them. A directory that is missing,
empty, not yet reported on or only partly (a table missing, empty or holding a value that is no
finite number) is refused in one line, exit code 2, and nothing is printed; a p-value the data leave
undefined (the t-test of samples without variance) reads "undefined".
"""

from __future__ import annotations

from pathlib import Path

from baldwin.cli.scripts import Parser, directory, run, write_out
from baldwin.errors import BaldwinError
from baldwin.store.records import integer_text, number_text, read_table

NAMES = {"a": "Scenario A (energy survival)", "b": "Scenario B (colour discrimination)"}
FIX = "run `baldwin reproduce --out DIR`, or `baldwin report RUN`, to completion first"
VALUE, P, SHARE = number_text(), number_text(0, 1, undefined=True), number_text(0, 1, blank=True)
SCHEMAS = {
    "thesis_training": {"thesis generation": integer_text(1), "statistic": None, "thesis": None, "this run": VALUE,
                        "band low": None, "band high": None, "agrees": None},
    "test_comparison": {"measure": None, "first generation": VALUE, "first std": number_text(0),
                        "last generation": VALUE, "last std": number_text(0), "t-test p": P, "Mann–Whitney p": P},
    "test_trial_level": {"metric": None, "first": VALUE, "last": VALUE, "difference": VALUE, "ci95_low": VALUE,
                         "ci95_high": VALUE, "paired_wilcoxon_p": P, "n_trials": integer_text(1)},
    "behaviour_thesis": {"phase": None, "environment": None, "action": None, "thesis median": None, "median": VALUE,
                         "within factor": None, "tick share": SHARE},
    "campaign_seeds": {"run": None, "measure": None, "campaign seeds": None, "mean": VALUE, "std": number_text(0),
                       "min": VALUE, "max": VALUE},
}
"""The tables the page reads (TABLES/<scenario>_<name>.csv, OUT/campaign_seeds.csv): the columns it
uses of each, and the check of each number among them."""


def rows(path: Path) -> list[dict]:
    """The rows of a report table, checked whole (store/records.py: read_table)."""
    name = path.stem if path.stem == "campaign_seeds" else path.stem.split("_", 1)[1]
    return read_table(path, SCHEMAS[name], FIX)


def number(value: float, digits: int = 3) -> str:
    return f"{value:.{digits}f}"


def p_value(value: float) -> str:
    return "undefined" if value != value else f"{value:.3g}"


def training(tables: Path, scenario: str) -> list[str]:
    lines = ["| generation | statistic | thesis | this run | agreement band | agrees |", "|---|---|---|---|---|---|"]
    for r in rows(tables / f"{scenario}_thesis_training.csv"):
        band = f"[{r['band low']}, {r['band high']}]" if r["band low"] else "–"
        lines.append(f"| {r['thesis generation']} | {r['statistic']} | {r['thesis']} | {number(r['this run'], 1 if r['statistic'] == 'success' else 3)} | {band} "
                     f"| {r['agrees'] or '–'} |")
    return lines


def tests(tables: Path, scenario: str) -> list[str]:
    lines = ["| measure | first-generation elites | last-generation elites | t-test p | Mann–Whitney p |",
             "|---|---|---|---|---|"]
    for r in rows(tables / f"{scenario}_test_comparison.csv"):
        lines.append(f"| {r['measure']} | {number(r['first generation'])} ± {number(r['first std'])} "
                     f"| {number(r['last generation'])} ± {number(r['last std'])} | {p_value(r['t-test p'])} "
                     f"| {p_value(r['Mann–Whitney p'])} |")
    return lines


def optional_table(path: Path, intro: str, head: str, line) -> list[str]:
    """`intro`, then a table with the columns `head` ('a | b') and one `line(row)` per row of the CSV at
    `path`; nothing where the report has no such table."""
    if not path.exists():
        return []
    return [intro, "", f"| {head} |", "|" + "---|" * len(head.split(" | ")), *map(line, rows(path)), ""]


def trial_level(tables: Path, scenario: str) -> list[str]:
    """The same comparison with the trial as the unit (reports written before that table have none)."""
    return optional_table(
        tables / f"{scenario}_test_trial_level.csv",
        "With the trial as the unit (each elite's mean over the test seeds; the paired difference over the trials "
        "with its 95 % cluster-bootstrap interval and the paired Wilcoxon p):",
        "measure | first-generation elites | last-generation elites | difference [95 % CI] | Wilcoxon p | trials",
        lambda r: (f"| {r['metric']} | {number(r['first'])} | {number(r['last'])} | {_interval_of(r)} "
                   f"| {r['n_trials']} |"))


def _behaviour_line(r: dict) -> str:
    share = "–" if r["tick share"] is None else f"{100 * r['tick share']:.0f} %"
    return (f"| {r['phase']} | {r['environment']} | {r['action']} | {r['thesis median']} "
            f"| {number(r['median'], 1)} | {r['within factor']} | {share} |")


def behaviour(tables: Path, scenario: str) -> list[str]:
    """Table 4.11 beside the run's (Scenario A on its schedule only)."""
    return optional_table(
        tables / f"{scenario}_behaviour_thesis.csv",
        "Behaviour (Table 4.11): decisions per test phase of the last-generation elites, medians, and the share of "
        "the phase's acting ticks:",
        "phase | environment | action | thesis median | this run's median | within factor | tick share", _behaviour_line)


def campaign_seeds(root: Path) -> list[int]:
    """The campaign seeds of a reproduction over several (OUT/seed-N), or [] for a single run."""
    if not (root / "campaign_seeds.csv").exists():
        return []
    return sorted(int(p.name.removeprefix("seed-")) for p in root.glob("seed-*") if p.name.removeprefix("seed-").isdigit())


def _interval_of(row: dict) -> str:
    return f"{row['difference']:+.3f} [{row['ci95_low']:+.3f}, {row['ci95_high']:+.3f}] | {p_value(row['paired_wilcoxon_p'])}"


def _interval(r: list[dict], metric: str, path: Path) -> str:
    row = next((x for x in r if x["metric"] == metric), None)
    if row is None:
        raise BaldwinError(f"{path} holds no row of {metric}: {FIX}")
    return _interval_of(row)


def replication(root: Path, seeds: list[int], scenarios: list[str]) -> list[str]:
    """Every campaign seed's trial-level comparison and training agreement, then the spread over them
    (each seed's report must hold every scenario's tables the first seed's has)."""
    out = ["## Replication over campaign seeds", "",
           f"The same reproduction at campaign seeds {', '.join(map(str, seeds))} (`baldwin reproduce --campaign-seeds "
           f"{seeds[0]}-{seeds[-1]}`): last against first elites with the trial as the unit, and how many of the "
           "last generation's training rows agree with the thesis's. Every trial's first and last elite, the "
           "per-trial values these intervals are computed from, is in "
           "[`optimizers/trials.csv`](../optimizers/trials.csv) (runs `a` and `b`: this reproduction is the GA of "
           "[Optimizers](../optimizers.md)):", "",
           "| scenario | campaign seed | success difference [95 % CI] | Wilcoxon p | fitness difference [95 % CI] "
           "| Wilcoxon p | generation-50 rows that agree |", "|---|---|---|---|---|---|---|"]
    for scenario in scenarios:
        for seed in seeds:
            tables = root / f"seed-{seed}" / "report" / "tables"
            path = tables / f"{scenario}_test_trial_level.csv"
            r = rows(path)
            late = [x for x in rows(tables / f"{scenario}_thesis_training.csv") if x["thesis generation"] != 1 and x["agrees"] in ("yes", "no")]
            agree = ", ".join(x["statistic"] for x in late if x["agrees"] == "yes") or "none"
            out.append(f"| {scenario.upper()} | {seed} | {_interval(r, 'success', path)} | {_interval(r, 'fitness', path)} "
                       f"| {sum(x['agrees'] == 'yes' for x in late)} of {len(late)} ({agree}) |")
    summary = rows(root / "campaign_seeds.csv")
    out += ["", "Over the campaign seeds (mean, sample standard deviation, range):", "",
            "| run | measure | seeds | mean | std | min | max |", "|---|---|---|---|---|---|---|"]
    out += [f"| {r['run']} | {r['measure']} | {r['campaign seeds']} | {number(r['mean'])} | "
            f"{number(r['std'])} | {number(r['min'])} | {number(r['max'])} |"
            for r in summary]
    return out + [""]


def page(root: Path) -> str:
    root = directory(root, "a reproduction's --out", FIX)
    seeds = campaign_seeds(root)
    if (root / "campaign_seeds.csv").exists() and not seeds:
        raise BaldwinError(f"{root} holds campaign_seeds.csv but no seed-N directory: {FIX}")
    replicated, root = root, (root / f"seed-{seeds[0]}" if seeds else root)
    tables = root / "report" / "tables"
    scenarios = [s for s in ("a", "b") if (tables / f"{s}_thesis_training.csv").exists()]
    if not scenarios:
        raise BaldwinError(f"{root} holds no report tables ({tables}/a_thesis_training.csv or b_...): {FIX}")
    out = ["# Results of a full reproduction", "",
           "A full `baldwin reproduce` (10 GA trials x 50 generations x 100 learners per scenario, campaign "
           "seed 0, test seeds 1000-1029) beside the training rows the thesis shares (Tables 4.1 / 4.3) and, for "
           "Scenario A, its behaviour (Table 4.11). "
           "This page is written by `scripts/results_page.py` from the run's report tables; the thesis's "
           "results chapter is otherwise withheld, and the agreement bands are the project's. The training "
           "rows are also what `baldwin calibrate` fits the open constants to, so their agreement is "
           "in-sample; the test protocol's seeds are not tuned on. Why some "
           "numbers miss their band is measured in [Assumptions](../assumptions.md) ([fit], [A-regime]).", ""]
    for scenario in scenarios:
        out += [f"## {NAMES[scenario]}", "", "Training, generation 1 and the last generation:", "",
                *training(tables, scenario), "",
                "Test protocol (4.2.1): every trial's first- and last-generation elite on the 30 test seeds "
                "(mean ± standard deviation over elites and seeds; the p-values as the thesis computed them, lifetimes "
                "as independent samples — the report's `*_test_trial_level` table repeats the comparison with the "
                "trial as the unit):", "", *tests(tables, scenario), "", *trial_level(tables, scenario),
                *behaviour(tables, scenario)]
    if seeds:
        out += replication(replicated, seeds, scenarios)
    return "\n".join(out)


def main() -> None:
    parser = Parser(prog="scripts/results_page.py", description=__doc__.splitlines()[0],
                    epilog="usage: python scripts/results_page.py REPRODUCTION_DIR > docs/explanation/results.md")
    parser.add_argument("reproduction", type=Path)
    write_out(page(parser.parse_args().reproduction))


if __name__ == "__main__":
    run(main)
