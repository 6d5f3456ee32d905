"""The report's calibration tables: a run beside the numbers the thesis shares (Tables 4.1 / 4.3,
baldwin.config.thesis), where its decisions fall among the β zones (baldwin.experiments.zones), and what the
scripted strategies of baldwin.experiments.baselines score on the run's test seeds.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from baldwin.config import thesis
from pathlib import Path

from baldwin.analysis.tables import RunData, Table, two_tests
from baldwin.experiments.zones import beta_zone_shares, has_zone_counts
from baldwin.experiments.baselines import baseline_results, summary
from baldwin.store import records

ZONE_COHORTS = ("gen1-random", "last-elites")
NO_ZONES = ("This run's store predates the β-zone counters (BETA_* columns), so where its decisions fall among the "
            "β zones is not shown; evolve and test a new run to see it.")


def has_zones(d: RunData) -> bool:
    return has_zone_counts(d.count_names)


def zone_shares(d: RunData) -> dict[str, dict[str, float]]:
    """Per cohort of ZONE_COHORTS, the share of its decisions in each β zone: every individual of
    generation 1 over all trials (its training lifetimes), and the last-generation elites' test lifetimes."""
    counts = {"gen1-random": np.concatenate([result.counts for _, result in d.first]),
              "last-elites": d.tests["last"].counts}
    return {cohort: beta_zone_shares(SimpleNamespace(counts=c, count_names=d.count_names)) for cohort, c in counts.items()}


def beta_zones(d: RunData) -> Table:
    t = Table(f"{d.scenario}_beta_zones", f"Scenario {d.scenario.upper()}: decisions per β zone",
              "Share of the decisions taken with the exploration schedule's input below en1 (β1), between en1 and en2 "
              "(β2) and above en2 (β3), by the random first generation and by the last-generation elites on the test "
              "seeds: a zone a random generation never visits cannot evolve its temperature.",
              ["cohort", "zone", "share"])
    t.rows = [[cohort, zone, share] for cohort, shares in zone_shares(d).items() for zone, share in shares.items()]
    return t


def run_statistics(d: RunData, generation: int) -> dict[str, float]:
    """thesis.STATISTICS of one generation (index), averaged over the trials; success in per cent."""
    max_, mean, min_, success = d.generations[:, generation].mean(axis=0)
    return {"max": max_, "mean": mean, "min": min_, "success": 100.0 * success}


def thesis_training(d: RunData) -> Table:
    first, last = sorted(thesis.TRAINING_ROWS[d.scenario])
    n = d.run.campaign.generations
    scale = "" if n == last else f" This run has {n} generations: its last stands beside the thesis's generation {last}."
    t = Table(f"{d.scenario}_thesis_training", f"Scenario {d.scenario.upper()}: training beside the thesis",
              "The thesis's population statistics of the first and last generation (Tables 4.1 / 4.3; success in %), "
              "this run's (averaged over its trials), the band within which a reproduction agrees, and whether this "
              f"run lies in it (min fitness has no band).{scale}",
              ["thesis generation", "run generation", "statistic", "thesis", "this run", "band low", "band high", "agrees"])
    for thesis_generation, index in ((first, 0), (last, n - 1)):
        ours = run_statistics(d, index)
        for statistic in thesis.STATISTICS:
            band = thesis.TOLERANCES[d.scenario][thesis_generation].get(statistic, ("", ""))
            agrees = thesis.agrees(d.scenario, thesis_generation, statistic, ours[statistic])
            t.rows.append([thesis_generation, index + 1, statistic, thesis.TRAINING_ROWS[d.scenario][thesis_generation][statistic],
                           ours[statistic], *band, "no band" if agrees is None else "yes" if agrees else "no"])
    return t


POLICIES_CSV = "policies.csv"
"""Learned agents' test lifetimes beside a run (`baldwin baselines --tests-csv RUN/policies.csv`)."""
LAST = "evolved last-generation elites"


def learned_policies(d: RunData) -> dict[str, SimpleNamespace]:
    """The cohorts of RUN/policies.csv that the report does not compute itself (PPO), if it exists."""
    path = Path(d.run.directory) / POLICIES_CSV
    if not path.is_file():
        return {}
    rows: dict[str, list] = {}
    fix = "not a tests.csv of policies (write it with `baldwin baselines --tests-csv`)"
    for row in records.read_table(path, POLICY_COLUMNS, fix):
        rows.setdefault(row["cohort"], []).append(row)
    return {name: SimpleNamespace(**{key: np.array([float(r[key]) for r in found]) for key in ("survived", "fitness", "mean_energy")})
            for name, found in rows.items() if name.startswith("ppo")}


POLICY_COLUMNS = {"cohort": None, "survived": records.integer_text(0, 1), "fitness": records.number_text(),
                  "mean_energy": records.number_text(0, 1 + 1e-9)}
"""The columns of RUN/policies.csv the report reads, with their ranges (those of a stored lifetime)."""


def baseline_cohorts(d: RunData) -> tuple[dict, dict]:
    """(A's environment scores, name -> per-seed results) on the run's test seeds: random, the scripted
    strategies, no-evolution, PPO where RUN/policies.csv has it, and the first and last elites.
    Computed once per RunData."""
    if "_baselines" not in d.__dict__:
        extras, results = baseline_results(d.run.scenario, d.run.store.test_seeds(None))
        results.update(learned_policies(d))
        results["evolved first-generation elites"], results[LAST] = d.tests["first"], d.tests["last"]
        d.__dict__["_baselines"] = (extras, results)
    return d.__dict__["_baselines"]


def baselines(d: RunData) -> list[Table]:
    """Every baseline (and A's one-environment scores) on the run's test seeds, beside its elites, with
    both tests against the last-generation elites."""
    seeds = d.run.store.test_seeds(None)
    report, results = baseline_cohorts(d)
    s = d.scenario.upper()
    policies = Table(f"{d.scenario}_baselines", f"Scenario {s}: baselines on the test seeds",
                     f"Survival share, mean fitness and mean energy over the {len(seeds)} test seeds of random and "
                     "hand-coded strategies, the no-evolution actor-critic (the Table 4.5 midpoint genome learning "
                     "during its life, no GA), PPO where `baldwin baselines --tests-csv RUN/policies.csv` stored it "
                     "(its budget in its name), and the evolved elites (all trials' test lifetimes), through the same "
                     "world and fitness; p-values of Student's t-test and the Mann–Whitney U test of each against the "
                     "last-generation elites.",
                     ["policy", "survival", "fitness", "mean energy", "survival t-test p", "survival Mann–Whitney p",
                      "fitness t-test p", "fitness Mann–Whitney p"])
    last = results[LAST]
    for name, r in results.items():
        tests = ([two_tests(last.survived, r.survived), two_tests(last.fitness, r.fitness)]
                 if name != LAST else [[float("nan")] * 4] * 2)
        v = summary(r)
        policies.rows.append([name, v["survival"], v["fitness"], v["mean_energy"],
                              tests[0][1], tests[0][3], tests[1][1], tests[1][3]])
    if "environments" not in report:
        return [policies]
    fixed = list(next(iter(report["environments"].values())))
    environments = Table(f"{d.scenario}_baselines_environments", f"Scenario {s}: fixed strategies in one-environment worlds",
                         "Mean fitness of each fixed strategy in a world of one environment only, on the same test "
                         "seeds, and the strategy the phase-oracle plays in that environment (the better one).",
                         ["environment", *(f"{name} fitness" for name in fixed), "phase-oracle plays"])
    environments.rows = [[env, *(scores[name] for name in fixed), report["oracle"][env]]
                         for env, scores in report["environments"].items()]
    return [policies, environments]


def calibration_tables(d: RunData) -> list[Table]:
    return [thesis_training(d), *([beta_zones(d)] if has_zones(d) else []), *baselines(d)]

