"""The tables, figures and page of `baldwin study baldwin-effect` (experiments/baldwin_effect.py).

The trial is the unit, pooled over the campaign seeds (analysis/trials.py):

    baldwin_effect       per arm and measure, its last elites on the protocol's seeds (the mean over
                         the trials of each elite's mean, a bootstrap interval) and the arm against
                         the hybrid: the difference of the trial means with its bootstrap interval, the
                         two-sided Mann-Whitney U p over trials, Holm over the study's arms per
                         measure, and each campaign seed's own difference
    assimilation         every generation's elite of every trial on development seeds, learning on
                         and off (the rows the study wrote), with the elite's learning rates
    assimilation_summary per arm, generation and quantity (innate: learning off; learned: on;
                         benefit: on - off, paired within the trial) the mean over the trials and a
                         bootstrap interval
    assimilation_tests   per arm, the last generation against the first in innate competence, in the
                         learning benefit and in the four evolved learning rates (paired over trials,
                         Wilcoxon p, Holm over the arms)
"""

from __future__ import annotations

import csv
import html
import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from baldwin.analysis.figures import _save  # noqa: E402
from baldwin.analysis.replication import holm_per_measure  # noqa: E402
from baldwin.analysis.tables import Table  # noqa: E402
from baldwin.analysis.trials import (bootstrap_key, interval, mann_whitney_p, paired,  # noqa: E402
                                     resampled_means, unpaired_difference)
from baldwin.errors import BaldwinError  # noqa: E402
from baldwin.evolve.campaign import load_run  # noqa: E402
from baldwin.experiments.baldwin_effect import (ARMS, ASSIMILATION_COLUMNS, BASE_ARM, LEARNING_MODES, RATES,  # noqa: E402
                                                BaldwinStudy, assimilation_path)
from baldwin.experiments.campaign_seeds import seed_directory  # noqa: E402
from baldwin.experiments.protocol import COHORTS  # noqa: E402
from baldwin.store import records  # noqa: E402
from baldwin.store.files import write_atomically  # noqa: E402

MEASURES = {"success": "survived", "fitness": "fitness", "mean_energy": "mean_energy"}
"""Measure -> the test lifetimes' field it averages."""
QUANTITIES = ("innate", "learned", "benefit")
KEY = "baldwin_effect"


def _mean_interval(values: np.ndarray, label: str) -> tuple[float, float, float]:
    mean = float(np.mean(values))
    return (mean, *interval(mean, resampled_means(np.asarray(values, dtype=float), bootstrap_key("mean", label))))


def last_elites(study: BaldwinStudy, out: Path) -> dict[str, dict[int, dict[str, np.ndarray]]]:
    """Arm -> campaign seed -> measure -> per trial, its last elite's mean over the protocol's seeds."""
    found: dict[str, dict[int, dict[str, np.ndarray]]] = {}
    for arm in study.arms:
        for seed in study.campaign_seeds:
            run = load_run(seed_directory(out, seed) / arm)
            with run.store:
                keys, _, result = run.store.tests(run.layout.size, run.counts_shape, run.extra_width)
                trials = run.campaign.trials
            last = np.array([k[1] == COHORTS[1] for k in keys])
            trial = np.array([k[0] for k in keys])
            found.setdefault(arm, {})[seed] = {
                m: np.array([getattr(result, field)[last & (trial == t)].astype(float).mean() for t in range(trials)])
                for m, field in MEASURES.items()}
    return found


def arms_table(study: BaldwinStudy, elites) -> Table:
    seeds = ", ".join(map(str, study.campaign_seeds))
    table = Table(KEY, "The Baldwin effect's arms: last elites on the protocol's seeds",
                  f"Per arm and measure, pooled over campaign seeds {seeds}: each trial's last-generation elite "
                  "summarised by its mean over the protocol's test seeds; the mean over the trials with a 95 % "
                  "bootstrap interval (trials resampled), and the arm against the hybrid: the difference of the "
                  "trial means with a 95 % bootstrap interval, the two-sided Mann–Whitney U p over trials, "
                  "Holm-adjusted per measure over the study's arms, and the smallest and largest difference of a "
                  "single campaign seed.",
                  ["arm", "isolates", "measure", "campaign seeds", "trials", "last", "last ci95_low", "last ci95_high",
                   "vs hybrid", "vs hybrid ci95_low", "vs hybrid ci95_high", "mwu_p", "holm_p",
                   "seed difference min", "seed difference max"])
    pool = lambda arm, m: np.concatenate([elites[arm][s][m] for s in study.campaign_seeds])  # noqa: E731
    tested = []
    for arm in study.arms:
        for measure in MEASURES:
            values = pool(arm, measure)
            row = [arm, ARMS[arm].isolates, measure, seeds, len(values),
                   *_mean_interval(values, f"{arm} {measure}")]
            if arm == BASE_ARM:
                row += [float("nan")] * 4 + [None, float("nan"), float("nan")]
            else:
                base = pool(BASE_ARM, measure)
                difference = unpaired_difference(base, values, f"{arm} vs {BASE_ARM} {measure}")
                p = mann_whitney_p(base, values)
                per_seed = [float(elites[arm][s][measure].mean() - elites[BASE_ARM][s][measure].mean())
                            for s in study.campaign_seeds]
                row += [*difference, p, None, min(per_seed), max(per_seed)]
                tested.append((len(table.rows), measure, p))
            table.rows.append(row)
    holm_per_measure(table.rows, tested, table.columns.index("holm_p"))
    return table


def assimilation_rows(study: BaldwinStudy, out: Path) -> list[dict]:
    rows = []
    for seed in study.campaign_seeds:
        for arm in study.arms:
            path, fix = assimilation_path(out, seed, arm), "delete it and rerun the study"
            found = records.read_table(path, ASSIMILATION_SCHEMA, f"not the study's assimilation tests (a file edited by hand?): {fix}")
            if list(found[0]) != ASSIMILATION_COLUMNS:
                raise BaldwinError(f"{path}: not the assimilation tests' columns (a file edited by hand?): {fix}")
            rows += found
    return rows


ASSIMILATION_SCHEMA = {
    "arm": None, "campaign_seed": records.integer_text(0), "trial": records.integer_text(1),
    "generation": records.integer_text(1), "learning": records.choice(LEARNING_MODES), "success": records.number_text(0, 1),
    "fitness": records.number_text(), "mean_energy": records.number_text(0, 1 + 1e-9),
    **{rate: records.number_text() for rate in RATES}}
"""Every column of an assimilation-tests CSV (experiments/baldwin_effect.py: ASSIMILATION_COLUMNS), with its range."""


def _per_trial(rows: list[dict], arm: str, generation: int, mode: str, measure: str) -> np.ndarray:
    """Per (campaign seed, trial), in order, the elite of `generation` with learning `mode`."""
    mine = sorted((int(r["campaign_seed"]), int(r["trial"]), float(r[measure])) for r in rows
                  if r["arm"] == arm and int(r["generation"]) == generation and r["learning"] == mode)
    return np.array([v for _, _, v in mine])


def _quantity(rows, arm, generation, quantity, measure) -> np.ndarray:
    """Per trial: the elite's innate or learned competence, its learning benefit, or (quantity
    'learning rate', measure a rate's name) its gene."""
    if quantity == "learning rate":
        return _per_trial(rows, arm, generation, "on", measure)
    if quantity == "benefit":
        return _per_trial(rows, arm, generation, "on", measure) - _per_trial(rows, arm, generation, "off", measure)
    return _per_trial(rows, arm, generation, "off" if quantity == "innate" else "on", measure)


def summary_table(study: BaldwinStudy, rows: list[dict]) -> Table:
    table = Table("assimilation_summary", "Innate and learned competence over generations",
                  "Per arm, generation and measure, every trial's elite of that generation on the development seeds: "
                  "innate (learning rates at 0), learned (learning on) and the learning benefit (learned − innate, "
                  "within the trial); the mean over the trials of every campaign seed with a 95 % bootstrap interval.",
                  ["arm", "generation", "quantity", "measure", "trials", "mean", "ci95_low", "ci95_high"])
    for arm in study.arms:
        for generation in range(1, study.size.generations + 1):
            for quantity in QUANTITIES:
                for measure in ("success", "fitness"):
                    values = _quantity(rows, arm, generation, quantity, measure)
                    table.rows.append([arm, generation, quantity, measure, len(values),
                                       *_mean_interval(values, f"{arm} {generation} {quantity} {measure}")])
    return table


def signature_table(study: BaldwinStudy, rows: list[dict]) -> Table:
    last = study.size.generations
    table = Table("assimilation_tests", "Does learned behaviour become innate?",
                  f"Per arm, quantity and measure, generation {last}'s elites against generation 1's on the "
                  "development seeds (and their evolved learning rates), paired within the trial (pooled over the "
                  "campaign seeds): the means, the "
                  "difference with its 95 % cluster-bootstrap interval, the paired Wilcoxon p and its Holm "
                  "adjustment per quantity and measure over the arms. The Baldwin effect's signature is innate "
                  "competence rising under the hybrid while the learning benefit shrinks or shifts.",
                  ["arm", "quantity", "measure", "trials", "generation 1", f"generation {last}", "difference",
                   "ci95_low", "ci95_high", "wilcoxon_p", "holm_p"])
    tested = []
    for arm in study.arms:
        for quantity, measures in (("innate", ("success", "fitness")), ("benefit", ("success", "fitness")),
                                   ("learning rate", tuple(RATES))):
            for measure in measures:
                r = paired(_quantity(rows, arm, 1, quantity, measure), _quantity(rows, arm, last, quantity, measure),
                           f"assimilation {arm} {quantity} {measure}")
                tested.append((len(table.rows), f"{quantity} {measure}", r.wilcoxon_p))
                table.rows.append([arm, quantity, measure, r.n, r.first, r.last, r.difference, r.ci_low, r.ci_high,
                                   r.wilcoxon_p, None])
    holm_per_measure(table.rows, tested, table.columns.index("holm_p"))
    return table


def _csv_text(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, ASSIMILATION_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def figures(study: BaldwinStudy, summary: Table, rows: list[dict], out: Path) -> list[Path]:
    col = summary.columns.index
    x = np.arange(1, study.size.generations + 1)
    made = []
    for key, quantities, title in (("assimilation_competence", ("innate", "learned"), "innate and learned competence"),
                                   ("assimilation_benefit", ("benefit",), "the learning benefit (learned − innate)")):
        fig, axes = plt.subplots(2, len(study.arms), figsize=(3.4 * len(study.arms), 5.6), squeeze=False, sharex=True)
        for j, arm in enumerate(study.arms):
            for i, measure in enumerate(("success", "fitness")):
                ax = axes[i, j]
                for quantity in quantities:
                    mine = [r for r in summary.rows if r[0] == arm and r[2] == quantity and r[3] == measure]
                    mean = np.array([r[col("mean")] for r in mine])
                    ax.plot(x, mean, label=quantity)
                    ax.fill_between(x, [r[col("ci95_low")] for r in mine], [r[col("ci95_high")] for r in mine], alpha=0.2)
                if quantities == ("benefit",):
                    ax.axhline(0.0, color="grey", lw=0.8)
                ax.set_title(f"{arm}: {measure}", fontsize=9)
                ax.grid(alpha=0.3)
                if i == 1:
                    ax.set_xlabel("generation")
            axes[0, j].legend(fontsize=7)
        fig.suptitle(f"Scenario {_kind(study)}: {title} of each generation's elites on development seeds")
        made.append(_save(fig, out, key))
    fig, axes = plt.subplots(1, len(study.arms), figsize=(3.4 * len(study.arms), 3.2), squeeze=False, sharey=True)
    for ax, arm in zip(axes[0], study.arms):
        for rate in RATES:
            values = np.array([[float(r[rate]) for r in rows if r["arm"] == arm and r["learning"] == "on"
                                and int(r["generation"]) == g] for g in x])
            ax.plot(x, values.mean(axis=1), label=rate)
        ax.set_title(arm, fontsize=9)
        ax.set_xlabel("generation")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("elites' learning rate (mean over trials)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"Scenario {_kind(study)}: the evolved learning rates of each generation's elites")
    made.append(_save(fig, out, "learning_rates"))
    return made


def _kind(study: BaldwinStudy) -> str:
    return study.scenario_config().scenario.upper()


def page(study: BaldwinStudy, tables: list[Table], pictures: list[Path]) -> str:
    parts = [f"<h1>The Baldwin effect, measured: Scenario {_kind(study)} ({html.escape(study.scenario)}), "
             f"scale {study.scale}, campaign seeds {', '.join(map(str, study.campaign_seeds))}</h1>",
             "<p>Arms: " + "; ".join(f"<b>{a}</b>: {html.escape(ARMS[a].isolates)}" for a in study.arms) + ".</p>"]
    for table in tables[:1] + tables[2:]:
        parts += [f"<h2>{html.escape(table.title)}</h2>", f"<p>{html.escape(table.sentence)}</p>", table.to_html()]
    for picture in pictures:
        parts.append(f'<p><img src="{picture.name}" alt="{picture.stem}" style="max-width:100%"></p>')
    style = "body{font-family:sans-serif;max-width:1200px;margin:auto}table{border-collapse:collapse;font-size:12px}" \
            "td,th{border:1px solid #ccc;padding:2px 5px}"
    return f"<!doctype html><html><head><meta charset='utf-8'><title>Baldwin effect</title><style>{style}</style>" \
           f"</head><body>{''.join(parts)}</body></html>\n"


def _last_elites_text(study: BaldwinStudy, elites) -> str:
    """Every trial's last elite, its means over the protocol's seeds: the values `arms_table` pools."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["arm", "campaign_seed", "trial", *MEASURES])
    for arm in study.arms:
        for seed in study.campaign_seeds:
            values = elites[arm][seed]
            for trial in range(len(values["success"])):
                writer.writerow([arm, seed, trial + 1, *(repr(float(values[m][trial])) for m in MEASURES)])
    return buffer.getvalue()


def write_outputs(out: Path, study: BaldwinStudy) -> list[Path]:
    """OUT/baldwin_effect.{csv,md} (and last_elites.csv, the per-trial values it pools),
    assimilation.csv, assimilation_summary.csv, assimilation_tests.csv and .md, the figures and index.html."""
    out = Path(out)
    elites = last_elites(study, out)
    arms = arms_table(study, elites)
    rows = assimilation_rows(study, out)
    summary, signature = summary_table(study, rows), signature_table(study, rows)
    written = [arms.write_csv(out), write_atomically(out / "last_elites.csv", _last_elites_text(study, elites)),
               write_atomically(out / "assimilation.csv", _csv_text(rows)), summary.write_csv(out),
               signature.write_csv(out)]
    for table in (arms, signature):
        text = f"# {table.title}\n\n{table.sentence}\n\n{table.to_markdown()}\n"
        written.append(write_atomically(out / f"{table.key}.md", text))
    pictures = figures(study, summary, rows, out)
    written += pictures
    written.append(write_atomically(out / "index.html", page(study, [arms, summary, signature], pictures)))
    return written
