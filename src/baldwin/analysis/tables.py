"""The thesis's results tables, computed from a run's store (scipy.stats for the tests).

Each table carries a title and one plain sentence saying what it shows; the report renders them
as HTML and writes each as CSV.
"""

from __future__ import annotations

import csv
import html
import io
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import stats

from baldwin.analysis.trials import RESAMPLES, Paired, paired
from baldwin.evolve.campaign import Run
from baldwin.evolve.ga import ranking
from baldwin.config import thesis
from baldwin.config.genome import N_META
from baldwin.store.files import write_atomically
from baldwin.experiments.protocol import COHORTS
from baldwin.sim.registry import WorldKind, world
from baldwin.simulate import count_names
from baldwin.store import Evaluated

META_LABELS = {
    "alpha1": "actor learning rate, hidden (α1)", "alpha2": "actor learning rate, output (α2)",
    "p1": "critic learning rate, hidden (p1)", "p2": "critic learning rate, output (p2)",
    "gamma": "discount (γ)", "en1": "low threshold (en1)", "en2": "high threshold (en2)",
    "beta1": "β1", "beta2": "β2", "beta3": "β3",
    "actor_hidden": "actor hidden units", "critic_hidden": "critic hidden units",
}


@dataclass
class Table:
    key: str
    """File stem of its CSV."""
    title: str
    sentence: str
    """One plain sentence of what the table shows."""
    columns: list[str]
    rows: list[list] = field(default_factory=list)

    def write_csv(self, directory: Path) -> Path:
        buffer = io.StringIO(newline="")
        writer = csv.writer(buffer)
        writer.writerow(self.columns)
        writer.writerows([[_csv(v) for v in row] for row in self.rows])
        return write_atomically(Path(directory) / f"{self.key}.csv", buffer.getvalue())

    def to_html(self) -> str:
        head = "".join(f"<th>{html.escape(c)}</th>" for c in self.columns)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(_shown(v))}</td>" for v in row) + "</tr>" for row in self.rows)
        return f'<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'

    def to_markdown(self) -> str:
        return markdown_table(self.columns, self.rows)


def markdown_table(head: list[str], rows: list[list]) -> str:
    """A Markdown table, numbers shown as in the HTML report."""
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    return "\n".join(lines + ["| " + " | ".join(_shown(v) for v in row) + " |" for row in rows])


def _csv(value) -> str:
    return repr(float(value)) if isinstance(value, (float, np.floating)) else str(value)


def _shown(value) -> str:
    if isinstance(value, (float, np.floating)):
        return "nan" if not np.isfinite(value) else f"{value:.4g}" if abs(value) < 1e-3 and value != 0 else f"{value:.4f}"
    return str(value)


@dataclass
class RunData:
    """What the tables and figures need from one run, loaded once."""

    run: Run
    generations: np.ndarray  # (trials, generations, 4): max, mean, min fitness, success rate
    first: list[tuple[np.ndarray, Evaluated]]  # per trial: generation 1 genomes and results
    last: list[tuple[np.ndarray, Evaluated]]
    tests: dict[str, Evaluated]  # per cohort: every test lifetime, trial-major
    test_trials: dict[str, np.ndarray]  # per cohort: the trial of each test lifetime
    elites: dict[str, np.ndarray]  # per cohort: (trials, genes)

    @property
    def scenario(self) -> str:
        return self.run.scenario.scenario

    @property
    def phases(self) -> list[str]:
        return list(self.run.scenario.time.phases)

    @property
    def count_names(self) -> list[str]:
        """Columns of the stored per-phase counters."""
        return count_names(self.run.scenario)

    @property
    def actions(self) -> list[str]:
        return list(self.world.action_names)

    @property
    def world(self) -> WorldKind:
        return world(self.run.scenario)

    def column(self, counts: np.ndarray, name: str) -> np.ndarray:
        """One named counter of (lifetimes, phases, columns) counts: (lifetimes, phases)."""
        return counts[:, :, self.count_names.index(name)]


def load(run: Run) -> RunData:
    trials, generations = run.campaign.trials, run.campaign.generations
    table = np.zeros((trials, generations, 4))
    for trial, generation, *values in run.store.generation_rows():
        table[trial, generation] = values
    first = [run.generation(t, 0) for t in range(trials)]
    last = [run.generation(t, generations - 1) for t in range(trials)]
    keys, genomes, result = run.store.tests(run.layout.size, run.counts_shape, run.extra_width)
    tests, test_trials, elites = {}, {}, {}
    for cohort in COHORTS:
        index = np.array([i for i, key in enumerate(keys) if key[1] == cohort], dtype=int)
        tests[cohort] = result.rows(index)
        test_trials[cohort] = np.array([keys[i][0] for i in index], dtype=int)
        elites[cohort] = np.array([genomes[index[test_trials[cohort] == t][0]] for t in range(trials)]) if len(index) else np.zeros((0, 0))
    return RunData(run, table, first, last, tests, test_trials, elites)


# --- evolution (Tables 4.1-4.4) ---------------------------------------------------------------


def evolution_overall(d: RunData) -> Table:
    n = d.run.campaign.generations
    t = Table(f"{d.scenario}_evolution", f"Scenario {d.scenario.upper()}: training progress, generation 1 vs {n}",
              f"Population statistics of generation 1 and {n}, averaged over the {d.run.campaign.trials} trials, "
              "and their absolute growth (Tables 4.1 / 4.3).",
              ["generation", "max fitness", "mean fitness", "min fitness", "success rate"])
    first, last = d.generations[:, 0].mean(axis=0), d.generations[:, -1].mean(axis=0)
    t.rows = [["Gen 1 (initial)", *first], [f"Gen {n} (final)", *last], ["absolute growth", *(last - first)]]
    return t


def evolution_per_trial(d: RunData) -> Table:
    n = d.run.campaign.generations
    t = Table(f"{d.scenario}_evolution_trials", f"Scenario {d.scenario.upper()}: training progress per trial",
              f"For every trial, max / mean / min fitness and success rate of generation 1 and of generation {n} "
              "(Tables 4.2 / 4.4).",
              ["trial", "gen 1 max", "gen 1 mean", "gen 1 min", "gen 1 success",
               f"gen {n} max", f"gen {n} mean", f"gen {n} min", f"gen {n} success"])
    t.rows = [[trial + 1, *d.generations[trial, 0], *d.generations[trial, -1]] for trial in range(len(d.generations))]
    return t


# --- parameters (Tables 4.6-4.9, 4.12, 4.13) --------------------------------------------------


def parameter_evolution(d: RunData) -> Table:
    layout = d.run.layout
    names = [b.name for b in layout.blocks[:N_META]]
    first = np.array([genomes[:, :N_META].mean(axis=0) for genomes, _ in d.first])  # (trials, meta)
    last = np.array([genomes[:, :N_META].mean(axis=0) for genomes, _ in d.last])
    t = Table(f"{d.scenario}_parameters", f"Scenario {d.scenario.upper()}: evolution of the meta-parameters",
              "Population mean of every meta-gene in the first and the last generation (averaged over trials), the "
              "spread of the last generation's trial means, and the change (Tables 4.6 / 4.7).",
              ["parameter", "first generation mean", "last generation mean", "last generation std across trials", "change %"])
    for j, name in enumerate(names):
        a, b = first[:, j].mean(), last[:, j].mean()
        change = 100.0 * (b - a) / abs(a) if a != 0 else float("nan")
        t.rows.append([META_LABELS[name], a, b, sample_std(last[:, j]), change])
    return t


def elites_table(d: RunData) -> Table:
    names = [b.name for b in d.run.layout.blocks[:N_META]]
    order = ["actor_hidden", "critic_hidden", "alpha1", "alpha2", "p1", "p2", "gamma", "en1", "en2", "beta1", "beta2", "beta3"]
    t = Table(f"{d.scenario}_elites", f"Scenario {d.scenario.upper()}: the best individual of every trial",
              "Architecture and meta-parameters of the last generation's elite of each trial, with its training "
              "fitness (Tables 4.8 / 4.9 / 4.12 / 4.13).",
              ["trial", "training fitness"] + [META_LABELS[k] for k in order])
    for trial, (genomes, result) in enumerate(d.last):
        best = ranking(result.fitness)[0]
        genes = dict(zip(names, genomes[best, :N_META]))
        t.rows.append([trial + 1, float(result.fitness[best])] +
                      [int(genes[k]) if k.endswith("hidden") else float(genes[k]) for k in order])
    return t


# --- the test protocol (4.2.1, Tables 4.10 / 4.14) -------------------------------------------


def test_per_trial(d: RunData) -> Table:
    t = Table(f"{d.scenario}_test_trials", f"Scenario {d.scenario.upper()}: test results per elite",
              "Mean fitness and success rate (each ± standard deviation) of every trial's first- and last-generation "
              "elite over the unseen test seeds (Tables 4.10 / 4.14).",
              ["trial", "cohort", "mean fitness", "fitness std", "success rate", "success std", "lifetimes"])
    for trial in range(d.run.campaign.trials):
        for cohort in COHORTS:
            mask = d.test_trials[cohort] == trial
            f, s = d.tests[cohort].fitness[mask], d.tests[cohort].survived[mask]
            t.rows.append([trial + 1, cohort, f.mean(), sample_std(f), s.mean(), sample_std(s), int(mask.sum())])
    return t


def test_comparison(d: RunData) -> Table:
    first, last = d.tests["first"], d.tests["last"]
    t = Table(f"{d.scenario}_test_comparison", f"Scenario {d.scenario.upper()}: first- vs last-generation elites on unseen "
              "seeds, as the thesis computed them (lifetimes as independent samples)",
              "Over all test lifetimes: success rate and mean fitness (± std) of the first- and the last-generation "
              "elites, the relative change, Student's independent t-test and the Mann–Whitney U (Wilcoxon rank-sum) "
              "test with statistics and p-values.",
              ["measure", "first generation", "first std", "last generation", "last std", "relative change %",
               "t statistic", "t-test p", "Mann–Whitney U", "Mann–Whitney p"])
    for label, a, b in (("success rate", first.survived, last.survived), ("fitness", first.fitness, last.fitness)):
        change = 100.0 * (b.mean() - a.mean()) / abs(a.mean()) if a.mean() != 0 else float("nan")
        t.rows.append([label, a.mean(), sample_std(a), b.mean(), sample_std(b), change, *two_tests(a, b)])
    return t


TRIAL_MEASURES = ("success", "fitness")
TRIAL_COLUMNS = ["metric", "first", "last", "difference", "ci95_low", "ci95_high", "paired_wilcoxon_p", "n_trials"]


def per_elite_means(d: RunData, cohort: str, measure: str) -> np.ndarray:
    """Per trial, the cohort's elite over its test seeds: its success rate ('success') or its mean fitness."""
    values = d.tests[cohort].survived if measure == "success" else d.tests[cohort].fitness
    of_trial = d.test_trials[cohort]
    return np.array([values[of_trial == t].mean() for t in range(d.run.campaign.trials)], dtype=float)


def trial_level(d: RunData) -> dict[str, Paired]:
    """Per measure, the last elites against the first with the trial as the unit."""
    return {m: paired(per_elite_means(d, "first", m), per_elite_means(d, "last", m), m) for m in TRIAL_MEASURES}


def test_trial_level(d: RunData) -> Table:
    t = Table(f"{d.scenario}_test_trial_level", f"Scenario {d.scenario.upper()}: first- vs last-generation elites, "
              "the trial as the unit",
              "The trial is the unit (lifetimes cluster by elite and a trial's first and last elites are paired): per "
              "trial, each elite's success rate and mean fitness over the test seeds; their means over the trials, "
              f"the paired difference last − first with a 95 % cluster-bootstrap interval ({RESAMPLES:,} "
              "resamples of trials) and the two-sided paired Wilcoxon signed-rank p.", TRIAL_COLUMNS)
    for measure, r in trial_level(d).items():
        t.rows.append([measure, r.first, r.last, r.difference, r.ci_low, r.ci_high, r.wilcoxon_p, r.n])
    return t


def two_tests(a: np.ndarray, b: np.ndarray) -> list[float]:
    """b against a: Student's independent t-test (statistic, p) and the two-sided Mann–Whitney U (U, p).

    The t-test is undefined, both numbers NaN, where no variance scales the difference: both samples
    without spread (constant, as when every lifetime survives, or spread so little that the variance
    underflows to 0) or fewer than three lifetimes in all. A sample without spread beside a varying
    one is tested as usual (scipy's notice that it lost precision computing it is not shown)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    flat = lambda v: np.ptp(v) == 0 or np.var(v) == 0  # noqa: E731
    if len(a) + len(b) < 3 or (flat(a) and flat(b)):
        statistic = p = float("nan")
    else:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", "Precision loss occurred in moment calculation", RuntimeWarning)
            ttest = stats.ttest_ind(b, a)
        statistic, p = float(ttest.statistic), float(ttest.pvalue)
    mwu = stats.mannwhitneyu(b, a, alternative="two-sided")
    return [statistic, p, float(mwu.statistic), float(mwu.pvalue)]


def sample_std(values: np.ndarray) -> float:
    """The sample standard deviation (ddof 1); 0.0 for a single value, which has no spread."""
    values = np.asarray(values, dtype=float)
    return float(values.std(ddof=1)) if len(values) > 1 else 0.0


# --- behaviour (Table 4.11, Figures 4.17-4.19) -----------------------------------------------


def _summary(values: np.ndarray) -> list[float]:
    return [values.mean(), sample_std(values), float(np.median(values)), values.max()]


def behaviour(d: RunData) -> Table:
    last = d.tests["last"]
    t = Table(f"{d.scenario}_behaviour", f"Scenario {d.scenario.upper()}: actions per environment phase",
              "How often the last-generation elites chose each action in each phase of their test lifetimes: "
              "mean, standard deviation, median and maximum over the lifetimes (Table 4.11).",
              ["phase", "environment", "action", "mean", "std", "median", "max"])
    for p, env in enumerate(d.phases):
        for action in d.actions:
            t.rows.append([p + 1, env, action, *_summary(d.column(last.counts, action)[:, p].astype(float))])
    return t


NO_TICKS = ("This run's store predates the per-action tick counters (TICKS_* columns), so the time spent in each "
            "action is not shown; evolve and test a new run to see it.")


def has_tick_counts(d: RunData) -> bool:
    return all(f"TICKS_{action}" in d.count_names for action in d.actions)


def mean_ticks(d: RunData) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Per action, the last elites' mean ticks in it per phase (an action's ticks count in the phase
    it started in), and the mean ticks spent acting per phase."""
    last = d.tests["last"]
    ticks = {a: d.column(last.counts, f"TICKS_{a}").mean(axis=0) for a in d.actions}
    return ticks, sum(ticks.values())


def behaviour_ticks(d: RunData) -> Table:
    """Decisions and ticks per phase and action; an action's ticks count in the phase it started in."""
    last = d.tests["last"]
    ticks, acted = mean_ticks(d)
    t = Table(f"{d.scenario}_behaviour_ticks", f"Scenario {d.scenario.upper()}: decisions and time per action and phase",
              "For each phase of the last-generation elites' test lifetimes, the mean number of decisions for each "
              "action, the mean ticks spent in it, and its share of the ticks spent acting in that phase.",
              ["phase", "environment", "action", "mean decisions", "mean ticks", "tick share"])
    for p, env in enumerate(d.phases):
        for action in d.actions:
            share = ticks[action][p] / acted[p] if acted[p] else float("nan")
            t.rows.append([p + 1, env, action, d.column(last.counts, action)[:, p].mean(), ticks[action][p], share])
    return t


def has_thesis_behaviour(d: RunData) -> bool:
    """Whether the run is Scenario A on Table 4.11's schedule (its four phases, in its order)."""
    return d.phases == thesis.BEHAVIOUR_SCHEDULE.get(d.scenario)


def behaviour_thesis(d: RunData) -> Table:
    """Table 4.11 beside this run's last elites: decisions per phase and action, and their ticks."""
    last = d.tests["last"]
    t = Table(f"{d.scenario}_behaviour_thesis", "Scenario A: behaviour beside the thesis's (Table 4.11)",
              "Decisions per test phase of the last-generation elites: the thesis's mean, median and maximum "
              "(Table 4.11) beside this run's, the ratio of the medians and whether it lies within the "
              "agreement factor (2 for WAIT, 3 for SEARCH and CAPTURE), then this run's mean ticks in the "
              "action and their share of the phase's acting ticks (the thesis gives no ticks).",
              ["phase", "environment", "action", "thesis mean", "thesis median", "thesis max", "mean", "median",
               "max", "median ratio", "within factor", "mean ticks", "tick share"])
    ticks, acted = mean_ticks(d) if has_tick_counts(d) else (None, None)
    for p, env in enumerate(d.phases):
        for action in thesis.ACTIONS_A:
            mean, _, median, top = thesis.BEHAVIOUR_A[p + 1][action]
            got = d.column(last.counts, action)[:, p].astype(float)
            ours = float(np.median(got))
            row = [p + 1, env, action, mean, median, top, got.mean(), ours, got.max(), ours / median,
                   "yes" if thesis.behaviour_agrees(p + 1, action, ours) else "no"]
            row += [ticks[action][p], ticks[action][p] / acted[p] if acted[p] else float("nan")] if ticks else ["", ""]
            t.rows.append(row)
    return t


def colour_captures(d: RunData) -> Table:
    last = d.tests["last"]
    rewarded = d.world.rewarded(d.run.scenario)
    t = Table(f"{d.scenario}_colour_captures", "Scenario B: captures of each colour per phase",
              "ColorBots of each colour captured by the last-generation elites in each phase of their test lifetimes, "
              "with the phase's rewarded colour: mean, standard deviation, median and maximum (Figures 4.17-4.19).",
              ["phase", "rewarded colour", "colour", "mean", "std", "median", "max"])
    for p, env in enumerate(d.phases):
        for colour in d.world.target_names:
            t.rows.append([p + 1, rewarded[p], colour, *_summary(d.column(last.counts, f"CAPTURED_{colour}")[:, p].astype(float))])
    return t


def all_tables(d: RunData) -> list[Table]:
    tables = [evolution_overall(d), evolution_per_trial(d), parameter_evolution(d), elites_table(d),
              test_per_trial(d), test_comparison(d), test_trial_level(d), behaviour(d)]
    if has_tick_counts(d):
        tables.append(behaviour_ticks(d))
    if has_thesis_behaviour(d):
        tables.append(behaviour_thesis(d))
    if d.world.target_names:
        tables.append(colour_captures(d))
    return tables
