"""The report's calibration pieces against the store they come from:
β-zone shares, the thesis's training rows beside the run's, scripted strategies, and the time spent
in each action per phase."""

from __future__ import annotations

import csv
import html
import math

import numpy as np
import pytest
from test_protocol_report import runs  # noqa: F401  (the tiny evolved and tested runs of both scenarios)

from baldwin.config import thesis
from baldwin.analysis import calibration, figures, tables
from baldwin.analysis.report import _present, write_report
from baldwin.experiments.baselines import strategies
from baldwin.evolve.campaign import load_run
from baldwin.simulate import count_names

ZONES = {"below_en1": "BETA_BELOW_EN1", "en1_en2": "BETA_EN1_EN2", "above_en2": "BETA_ABOVE_EN2"}
ACTIONS = {"a": ("SEARCH", "WAIT", "CAPTURE"), "b": ("SEARCH", "CAPTURE")}


@pytest.fixture(scope="module")
def report(runs):  # noqa: F811
    index = write_report(runs)
    return runs, index.read_text(encoding="utf-8")


def read_csv(path) -> tuple[list[str], list[dict]]:
    with path.open(newline="") as handle:
        reader = csv.DictReader(handle)
        return list(reader.fieldnames), list(reader)


def stored_counts(directory) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Column names, generation-1 counts of every individual of every trial, and the last elites' test counts."""
    run = load_run(directory)
    first = np.concatenate([run.generation(t, 0)[1].counts for t in range(run.campaign.trials)])
    keys, _, result = run.store.tests(run.layout.size, run.counts_shape, run.extra_width)
    last = result.counts[[i for i, key in enumerate(keys) if key[1] == "last"]]
    return count_names(run.scenario), first, last


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_beta_zone_csv_holds_the_stored_decision_shares(report, scenario):
    root, _ = report
    found = list(root.glob(f"**/{scenario}_beta_zones.csv"))
    assert len(found) == 1
    columns, rows = read_csv(found[0])
    assert columns == ["cohort", "zone", "share"]
    assert [(r["cohort"], r["zone"]) for r in rows] == [(c, z) for c in ("gen1-random", "last-elites") for z in ZONES]
    names, first, last = stored_counts(root / scenario)
    for cohort, counts in (("gen1-random", first), ("last-elites", last)):
        decisions = {z: counts[:, :, names.index(column)].sum() for z, column in ZONES.items()}
        total = sum(decisions.values())
        assert total > 0
        shares = {r["zone"]: float(r["share"]) for r in rows if r["cohort"] == cohort}
        assert abs(sum(shares.values()) - 1.0) < 1e-9
        assert shares == pytest.approx({z: n / total for z, n in decisions.items()}, abs=1e-12)
    # every decision falls in exactly one zone: the zones sum to the action counts
    actions = sum(first[:, :, names.index(a)] for a in ACTIONS[scenario])
    assert np.array_equal(actions, sum(first[:, :, names.index(c)] for c in ZONES.values()))


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_training_table_sets_the_thesis_rows_beside_generations_csv(report, scenario):
    root, _ = report
    columns, rows = read_csv(root / "report" / "tables" / f"{scenario}_thesis_training.csv")
    assert columns == ["thesis generation", "run generation", "statistic", "thesis", "this run", "band low",
                       "band high", "agrees"]
    generations = list(csv.DictReader((root / scenario / "generations.csv").open()))
    last = max(int(r["generation"]) for r in generations)
    fields = {"max": "max_fitness", "mean": "mean_fitness", "min": "min_fitness", "success": "success_rate"}
    assert [(int(r["thesis generation"]), r["statistic"]) for r in rows] == [
        (g, s) for g in (1, 50) for s in ("max", "mean", "min", "success")]
    for row in rows:
        g, statistic = int(row["thesis generation"]), row["statistic"]
        assert float(row["thesis"]) == thesis.TRAINING_ROWS[scenario][g][statistic]
        ours = np.mean([float(r[fields[statistic]]) for r in generations
                        if int(r["generation"]) == int(row["run generation"])]) * (100 if statistic == "success" else 1)
        assert int(row["run generation"]) == (1 if g == 1 else last)
        assert float(row["this run"]) == pytest.approx(ours, rel=1e-12)
        band = thesis.TOLERANCES[scenario][g].get(statistic)
        if band is None:
            assert (row["band low"], row["band high"], row["agrees"]) == ("", "", "no band")
        else:
            assert (float(row["band low"]), float(row["band high"])) == band
            assert row["agrees"] == ("yes" if band[0] <= float(row["this run"]) <= band[1] else "no")


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_tick_shares_follow_the_stored_tick_counters(report, scenario):
    root, _ = report
    columns, rows = read_csv(root / "report" / "tables" / f"{scenario}_behaviour_ticks.csv")
    assert columns == ["phase", "environment", "action", "mean decisions", "mean ticks", "tick share"]
    names, _, last = stored_counts(root / scenario)
    phases = sorted({int(r["phase"]) for r in rows})
    assert [(int(r["phase"]), r["action"]) for r in rows] == [(p, a) for p in phases for a in ACTIONS[scenario]]
    for p in phases:
        ticks = {a: last[:, p - 1, names.index(f"TICKS_{a}")] for a in ACTIONS[scenario]}
        acted = sum(t.sum() for t in ticks.values())
        here = [r for r in rows if int(r["phase"]) == p]
        if acted == 0:  # every elite died before this phase: no share to give
            assert all(math.isnan(float(r["tick share"])) for r in here)
            continue
        assert abs(sum(float(r["tick share"]) for r in here) - 1.0) < 1e-9
        for r in here:
            assert float(r["tick share"]) == pytest.approx(ticks[r["action"]].sum() / acted, abs=1e-12)
            assert float(r["mean ticks"]) == pytest.approx(ticks[r["action"]].mean(), rel=1e-12)
            assert float(r["mean decisions"]) == pytest.approx(last[:, p - 1, names.index(r["action"])].mean(), rel=1e-12)


def test_scripted_strategies_and_calibration_section_are_in_the_report(report):
    root, page = report
    for scenario in ("a", "b"):
        _, rows = read_csv(root / "report" / "tables" / f"{scenario}_baselines.csv")
        cfg = load_run(root / scenario).scenario
        assert [r["policy"] for r in rows] == [*strategies(cfg), "no-evolution", "evolved first-generation elites",
                                               "evolved last-generation elites"]
        assert all(0 <= float(r["fitness Mann–Whitney p"]) <= 1 for r in rows[:-1])
        assert all(0 <= float(r["survival"]) <= 1 for r in rows)
        assert f"id='calibration-{scenario}'" in page
        assert f"Scenario {scenario.upper()}: decisions per β zone" in page
    columns, rows = read_csv(root / "report" / "tables" / "a_baselines_environments.csv")
    assert columns[0] == "environment" and columns[-1] == "phase-oracle plays"
    for row in rows:
        fixed = {c.removesuffix(" fitness"): float(row[c]) for c in columns[1:-1]}
        assert row["phase-oracle plays"] == max(fixed, key=fixed.get)
    assert not (root / "report" / "tables" / "b_baselines_environments.csv").exists()
    for needle in ("training beside the thesis", "decisions and time per action and phase", "baselines on the test seeds"):
        assert page.count(needle) >= 1


def test_a_store_without_the_new_counters_skips_their_pieces(runs, tmp_path, monkeypatch):  # noqa: F811
    data = tables.load(load_run(runs / "a"))
    old = [n for n in data.count_names if not n.startswith(("TICKS_", "BETA_"))]
    assert old == data.count_names[: len(old)]  # the new counters are appended columns
    monkeypatch.setattr(tables, "count_names", lambda cfg: old)
    for result in [*data.tests.values(), *(r for _, r in data.first), *(r for _, r in data.last)]:
        result.counts = result.counts[:, :, : len(old)]
    keys = [t.key for t in tables.all_tables(data) + calibration.calibration_tables(data)]
    assert "a_behaviour_ticks" not in keys and "a_beta_zones" not in keys and "a_thesis_training" in keys
    assert "a_beta_zones" not in [f.key for f in figures.all_figures(data, tmp_path)]
    assert _present({}, {}, "beta_zones", calibration.NO_ZONES) == [f"<p class='what'>{html.escape(calibration.NO_ZONES)}</p>"]
