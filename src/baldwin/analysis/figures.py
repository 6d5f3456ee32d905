"""The thesis's figures from a run (matplotlib, PNG): evolution, test results, behaviour."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from baldwin.analysis.calibration import baseline_cohorts, has_zones, zone_shares  # noqa: E402
from baldwin.analysis.tables import RunData, sample_std  # noqa: E402
from baldwin.config import COLOURS  # noqa: E402
from baldwin.store.files import make_directory, write_atomically  # noqa: E402
from baldwin.experiments.protocol import COHORTS  # noqa: E402

COHORT_COLOURS = {"first": "#8c8c8c", "last": "#1f77b4"}
COLOUR_OF = {"YELLOW": "#e6b800", "RED": "#d62728", "GREEN": "#2ca02c"}
ZONE_STYLE = {"below_en1": ("#6baed6", "below en1 (β1)"), "en1_en2": ("#fdae6b", "en1 to en2 (β2)"),
              "above_en2": ("#74c476", "above en2 (β3)")}


@dataclass
class Figure:
    key: str
    title: str
    sentence: str
    path: Path


def _save(fig, directory: Path, key: str) -> Path:
    fig.tight_layout()
    try:
        return write_atomically(Path(directory) / f"{key}.png", lambda stream: fig.savefig(stream, format="png", dpi=110))
    finally:
        plt.close(fig)


def fitness_evolution(d: RunData, directory: Path) -> Figure:
    key = f"{d.scenario}_fitness_evolution"
    gens = np.arange(1, d.generations.shape[1] + 1)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), sharex=True)
    for ax, column, label in zip(axes, (0, 1, 2), ("max", "mean", "min")):
        for trial in range(d.generations.shape[0]):
            ax.plot(gens, d.generations[trial, :, column], color="#9ecae1", lw=0.8)
        ax.plot(gens, d.generations[:, :, column].mean(axis=0), color="#08519c", lw=2.2, label="mean of trials")
        ax.set_title(f"{label} fitness of the population")
        ax.set_xlabel("generation")
        ax.set_ylabel(f"fitness ({d.world.fitness_equations})")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="lower right")
    fig.suptitle(f"Scenario {d.scenario.upper()}: fitness over the generations (thin: each trial)")
    return Figure(key, f"Scenario {d.scenario.upper()}: fitness evolution",
                  "Max, mean and min fitness of the population in every generation: one thin line per trial, the bold "
                  "line their mean.", _save(fig, directory, key))


def success_evolution(d: RunData, directory: Path) -> Figure:
    key = f"{d.scenario}_success_evolution"
    gens = np.arange(1, d.generations.shape[1] + 1)
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for trial in range(d.generations.shape[0]):
        ax.plot(gens, 100 * d.generations[trial, :, 3], color="#a1d99b", lw=0.8)
    ax.plot(gens, 100 * d.generations[:, :, 3].mean(axis=0), color="#006d2c", lw=2.2, label="mean of trials")
    ax.set(xlabel="generation", ylabel="population surviving 43,200 ticks (%)",
           title=f"Scenario {d.scenario.upper()}: success rate over the generations")
    ax.grid(alpha=0.3)
    ax.legend()
    return Figure(key, f"Scenario {d.scenario.upper()}: success evolution",
                  "Share of the population that survived its whole training lifetime, per generation: one thin line per "
                  "trial, the bold line their mean.", _save(fig, directory, key))


def _per_trial(d: RunData, field: str) -> dict[str, list[np.ndarray]]:
    return {c: [getattr(d.tests[c], field)[d.test_trials[c] == t] for t in range(d.run.campaign.trials)] for c in COHORTS}


def test_fitness_per_elite(d: RunData, directory: Path) -> Figure:
    key = f"{d.scenario}_test_fitness_per_elite"
    data = _per_trial(d, "fitness")
    trials = d.run.campaign.trials
    fig, ax = plt.subplots(figsize=(max(6, 1.1 * trials + 2), 4))
    for offset, cohort in ((-0.2, "first"), (0.2, "last")):
        box = ax.boxplot(data[cohort], positions=np.arange(1, trials + 1) + offset, widths=0.35, patch_artist=True,
                         manage_ticks=False)
        for patch in box["boxes"]:
            patch.set_facecolor(COHORT_COLOURS[cohort])
        ax.plot([], [], "s", color=COHORT_COLOURS[cohort], label=f"{cohort}-generation elite")
    ax.set_xticks(np.arange(1, trials + 1))
    ax.set(xlabel="trial", ylabel="test fitness", title=f"Scenario {d.scenario.upper()}: each elite's fitness on the test seeds")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    return Figure(key, f"Scenario {d.scenario.upper()}: test fitness per elite",
                  "Distribution of the test fitness of every trial's first- and last-generation elite over the unseen "
                  "seeds.", _save(fig, directory, key))


def test_success_per_elite(d: RunData, directory: Path) -> Figure:
    key = f"{d.scenario}_test_success_per_elite"
    data = _per_trial(d, "survived")
    trials = np.arange(1, d.run.campaign.trials + 1)
    fig, ax = plt.subplots(figsize=(max(6, 1.1 * len(trials) + 2), 4))
    for offset, cohort in ((-0.2, "first"), (0.2, "last")):
        means = [100 * v.mean() for v in data[cohort]]
        errors = [100 * sample_std(v) for v in data[cohort]]
        ax.bar(trials + offset, means, width=0.4, yerr=errors, capsize=3, color=COHORT_COLOURS[cohort],
               label=f"{cohort}-generation elite")
    ax.set_xticks(trials)
    ax.set(xlabel="trial", ylabel="test lifetimes survived (%)", ylim=(0, 105),
           title=f"Scenario {d.scenario.upper()}: each elite's success rate on the test seeds (± std)")
    ax.legend()
    return Figure(key, f"Scenario {d.scenario.upper()}: test success per elite",
                  "Share of the test lifetimes each elite survived, with its standard deviation.",
                  _save(fig, directory, key))


def cohort_comparison(d: RunData, directory: Path) -> Figure:
    key = f"{d.scenario}_first_vs_last"
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    box = left.boxplot([d.tests[c].fitness for c in COHORTS], patch_artist=True)
    for patch, cohort in zip(box["boxes"], COHORTS):
        patch.set_facecolor(COHORT_COLOURS[cohort])
    left.set_xticks([1, 2], ["first generation", "last generation"])
    left.set(ylabel="test fitness", title="fitness over all test lifetimes")
    left.grid(axis="y", alpha=0.3)
    rates = [100 * d.tests[c].survived.mean() for c in COHORTS]
    errors = [100 * sample_std(d.tests[c].survived) for c in COHORTS]
    right.bar([1, 2], rates, yerr=errors, capsize=4, color=[COHORT_COLOURS[c] for c in COHORTS])
    right.set_xticks([1, 2], ["first generation", "last generation"])
    right.set(ylabel="test lifetimes survived (%)", ylim=(0, 105), title="success rate (± std)")
    fig.suptitle(f"Scenario {d.scenario.upper()}: first- vs last-generation elites on unseen seeds")
    return Figure(key, f"Scenario {d.scenario.upper()}: first vs last generation",
                  "Fitness (box plots) and success rate (bars) of all first- and last-generation elites over all test "
                  "lifetimes.", _save(fig, directory, key))


def behaviour_per_phase(d: RunData, directory: Path) -> Figure:
    key = f"{d.scenario}_behaviour"
    counts = d.tests["last"].counts
    fig, axes = plt.subplots(1, len(d.actions), figsize=(4.2 * len(d.actions), 4))
    for ax, action in zip(np.atleast_1d(axes), d.actions):
        ax.boxplot(list(d.column(counts, action).T))
        ax.set_xticks(range(1, len(d.phases) + 1), [f"{p + 1} {env}" for p, env in enumerate(d.phases)])
        ax.set(xlabel="environment phase", ylabel="actions chosen per phase", title=action)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(f"Scenario {d.scenario.upper()}: the last-generation elites' actions in each phase (test lifetimes)")
    return Figure(key, f"Scenario {d.scenario.upper()}: behaviour per phase",
                  "How many times the last-generation elites chose each action in each environment phase of their test "
                  "lifetimes.", _save(fig, directory, key))


def colour_captures(d: RunData, directory: Path) -> Figure:
    key = f"{d.scenario}_colour_captures"
    counts = d.tests["last"].counts
    fig, axes = plt.subplots(1, len(d.phases), figsize=(4.2 * len(d.phases), 4), sharey=True)
    for p, (ax, env) in enumerate(zip(np.atleast_1d(axes), d.phases)):
        box = ax.boxplot([d.column(counts, f"CAPTURED_{c}")[:, p] for c in COLOURS], patch_artist=True)
        for patch, colour in zip(box["boxes"], COLOURS):
            patch.set_facecolor(COLOUR_OF[colour])
        ax.set_xticks([1, 2, 3], [c.lower() for c in COLOURS])
        rewarded = d.run.scenario.envs[env].rewarded_colour.lower()
        ax.set(title=f"phase {p + 1} {env}: {rewarded} rewarded", xlabel="ColorBot colour", ylabel="captures in the phase")
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle("Scenario B: captures of each colour by the last-generation elites (test lifetimes)")
    return Figure(key, "Scenario B: captures by colour and phase",
                  "Captures of each colour in each phase by the last-generation elites: the rewarded colour should lead "
                  "in its own phase.", _save(fig, directory, key))


def beta_zones(d: RunData, directory: Path) -> Figure:
    key = f"{d.scenario}_beta_zones"
    shares = zone_shares(d)
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    bottom = np.zeros(len(shares))
    for zone, (colour, label) in ZONE_STYLE.items():
        heights = np.array([100 * s[zone] for s in shares.values()])
        ax.bar(list(shares), heights, bottom=bottom, width=0.6, color=colour, label=label)
        bottom += heights
    ax.set_xlim(-0.5, 2.9)  # room on the right for the legend
    ax.set(ylabel="decisions (%)", ylim=(0, 100), title=f"Scenario {d.scenario.upper()}: decisions per β zone")
    ax.legend(loc="center right", frameon=False)
    return Figure(key, f"Scenario {d.scenario.upper()}: β-zone shares of the two cohorts",
                  "Share of the decisions of the random first generation and of the last-generation elites taken in "
                  "each β zone of the exploration schedule.", _save(fig, directory, key))


def baselines(d: RunData, directory: Path) -> Figure:
    key = f"{d.scenario}_baselines"
    _, results = baseline_cohorts(d)
    names = list(results)
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 0.45 * len(names) + 1.8), sharey=True)
    y = np.arange(len(names))
    colours = ["#1f77b4" if "last" in n else "#8c8c8c" if "first" in n else "#ff7f0e" if n.startswith(("ppo", "no-evolution")) else "#bbbbbb"
               for n in names]
    left.barh(y, [results[n].fitness.mean() for n in names], xerr=[results[n].fitness.std() for n in names], color=colours, capsize=3)
    left.set_yticks(y, names)
    left.invert_yaxis()
    left.set(xlabel="test fitness (mean ± std)")
    right.barh(y, [100 * results[n].survived.mean() for n in names], color=colours)
    right.set(xlabel="test lifetimes survived (%)", xlim=(0, 105))
    for axis in (left, right):
        axis.grid(axis="x", alpha=0.3)
    fig.suptitle(f"Scenario {d.scenario.upper()}: baselines and evolved elites on the test seeds")
    return Figure(key, f"Scenario {d.scenario.upper()}: baselines beside the elites",
                  "Mean test fitness (± std) and success rate of each baseline and of the first- and last-generation "
                  "elites on the same test seeds.", _save(fig, directory, key))


def all_figures(d: RunData, directory: Path) -> list[Figure]:
    make_directory(directory)
    makers = [fitness_evolution, success_evolution, test_fitness_per_elite, test_success_per_elite,
              cohort_comparison, behaviour_per_phase, baselines]
    if d.world.target_names:
        makers.append(colour_captures)
    if has_zones(d):
        makers.append(beta_zones)
    return [make(d, directory) for make in makers]
