"""Write docs/explanation/results.md from a reproduction's report tables, so the page is regenerated
from a run, never pasted:

    baldwin reproduce --out reproduction
    python scripts/results_page.py reproduction > docs/explanation/results.md

Given a reproduction over several campaign seeds (`baldwin reproduce --campaign-seeds 0-2`), the page
shows the first seed's run and adds the replication over all of them.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

NAMES = {"a": "Scenario A (energy survival)", "b": "Scenario B (colour discrimination)"}


def rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text: str, digits: int = 3) -> str:
    return f"{float(text):.{digits}f}"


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
                     f"| {number(r['last generation'])} ± {number(r['last std'])} | {float(r['t-test p']):.3g} "
                     f"| {float(r['Mann–Whitney p']):.3g} |")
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
        lambda r: (f"| {r['metric']} | {number(r['first'])} | {number(r['last'])} | {float(r['difference']):+.3f} "
                   f"[{float(r['ci95_low']):+.3f}, {float(r['ci95_high']):+.3f}] | {float(r['paired_wilcoxon_p']):.3g} "
                   f"| {r['n_trials']} |"))


def _behaviour_line(r: dict) -> str:
    share = f"{100 * float(r['tick share']):.0f} %" if r["tick share"] else "–"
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


def _interval(r: dict, metric: str) -> str:
    row = next(x for x in r if x["metric"] == metric)
    return (f"{float(row['difference']):+.3f} [{float(row['ci95_low']):+.3f}, {float(row['ci95_high']):+.3f}] "
            f"| {float(row['paired_wilcoxon_p']):.3g}")


def replication(root: Path, seeds: list[int]) -> list[str]:
    """Every campaign seed's trial-level comparison and training agreement, then the spread over them."""
    out = ["## Replication over campaign seeds", "",
           f"The same reproduction at campaign seeds {', '.join(map(str, seeds))} (`baldwin reproduce --campaign-seeds "
           f"{seeds[0]}-{seeds[-1]}`): last against first elites with the trial as the unit, and how many of the "
           "last generation's training rows agree with the thesis's. Every trial's first and last elite, the "
           "per-trial values these intervals are computed from, is in "
           "[`optimizers/trials.csv`](../optimizers/trials.csv) (runs `a` and `b`: this reproduction is the GA of "
           "[Optimizers](../optimizers.md)):", "",
           "| scenario | campaign seed | success difference [95 % CI] | Wilcoxon p | fitness difference [95 % CI] "
           "| Wilcoxon p | generation-50 rows that agree |", "|---|---|---|---|---|---|---|"]
    for scenario in ("a", "b"):
        for seed in seeds:
            tables = root / f"seed-{seed}" / "report" / "tables"
            if not (tables / f"{scenario}_test_trial_level.csv").exists():
                continue
            r = rows(tables / f"{scenario}_test_trial_level.csv")
            late = [x for x in rows(tables / f"{scenario}_thesis_training.csv") if x["thesis generation"] != "1" and x["agrees"] in ("yes", "no")]
            agree = ", ".join(x["statistic"] for x in late if x["agrees"] == "yes") or "none"
            out.append(f"| {scenario.upper()} | {seed} | {_interval(r, 'success')} | {_interval(r, 'fitness')} "
                       f"| {sum(x['agrees'] == 'yes' for x in late)} of {len(late)} ({agree}) |")
    summary = rows(root / "campaign_seeds.csv")
    out += ["", "Over the campaign seeds (mean, sample standard deviation, range):", "",
            "| run | measure | seeds | mean | std | min | max |", "|---|---|---|---|---|---|---|"]
    out += [f"| {r['run']} | {r['measure']} | {r['campaign seeds']} | {number(r['mean'])} | {number(r['std'])} "
            f"| {number(r['min'])} | {number(r['max'])} |" for r in summary]
    return out + [""]


def page(root: Path) -> str:
    seeds = campaign_seeds(root)
    replicated, root = root, (root / f"seed-{seeds[0]}" if seeds else root)
    tables = root / "report" / "tables"
    out = ["# Results of a full reproduction", "",
           "A full `baldwin reproduce` (10 GA trials x 50 generations x 100 learners per scenario, campaign "
           "seed 0, test seeds 1000-1029) beside the training rows the thesis shares (Tables 4.1 / 4.3) and, for "
           "Scenario A, its behaviour (Table 4.11). "
           "This page is written by `scripts/results_page.py` from the run's report tables; the thesis's "
           "results chapter is otherwise withheld, and the agreement bands are the project's. The training "
           "rows are also what `baldwin calibrate` fits the open constants to, so their agreement is "
           "in-sample; the test protocol's seeds are not tuned on. Why some "
           "numbers miss their band is measured in [Assumptions](../assumptions.md) ([fit], [A-regime]).", ""]
    for scenario in ("a", "b"):
        if not (tables / f"{scenario}_thesis_training.csv").exists():
            continue
        out += [f"## {NAMES[scenario]}", "", "Training, generation 1 and the last generation:", "",
                *training(tables, scenario), "",
                "Test protocol (4.2.1): every trial's first- and last-generation elite on the 30 test seeds "
                "(mean ± standard deviation over elites and seeds; the p-values as the thesis computed them, lifetimes "
                "as independent samples — the report's `*_test_trial_level` table repeats the comparison with the "
                "trial as the unit):", "", *tests(tables, scenario), "", *trial_level(tables, scenario),
                *behaviour(tables, scenario)]
    if seeds:
        out += replication(replicated, seeds)
    return "\n".join(out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python scripts/results_page.py REPRODUCTION_DIR > docs/explanation/results.md")
    sys.stdout.write(page(Path(sys.argv[1])))
