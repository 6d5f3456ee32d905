"""Trials pooled over campaign seeds: the pooled paired comparison is the one over the concatenated
trials, each seed's own difference is kept, runs are compared with their base, and Holm adjusts each
measure's family."""

from __future__ import annotations

import numpy as np
import pytest

from baldwin.analysis.replication import COLUMNS, SeedTrials, pooled_table
from baldwin.analysis.trials import holm, mann_whitney_p, paired
from baldwin.experiments.study import base_cell


def _seed(first_success, last_success, shift=0.0):
    first, last = np.array(first_success, dtype=float), np.array(last_success, dtype=float)
    return SeedTrials({"success": first, "fitness": first + shift}, {"success": last, "fitness": last + shift})


RUNS = {
    "fixed": {0: _seed([0.2, 0.4, 0.3], [0.5, 0.6, 0.7]), 1: _seed([0.1, 0.2, 0.2], [0.2, 0.1, 0.4])},
    "fresh": {0: _seed([0.2, 0.3, 0.3], [0.9, 0.8, 0.9]), 1: _seed([0.3, 0.2, 0.1], [0.8, 0.9, 1.0])},
}


def _rows(table):
    return {(r[0], r[1]): dict(zip(table.columns, r)) for r in table.rows}


def test_pooled_rows_are_the_paired_comparison_of_all_trials_with_each_seeds_difference():
    rows = _rows(pooled_table(RUNS))
    r = rows[("fixed", "success")]
    expected = paired([0.2, 0.4, 0.3, 0.1, 0.2, 0.2], [0.5, 0.6, 0.7, 0.2, 0.1, 0.4], "fixed success")
    assert (r["trials"], r["first"], r["last"], r["difference"]) == (6, expected.first, expected.last, expected.difference)
    assert r["paired_wilcoxon_p"] == expected.wilcoxon_p and r["ci95_low"] <= r["difference"] <= r["ci95_high"]
    assert r["seed difference min"] == pytest.approx(0.0666666, abs=1e-6) and r["seed difference max"] == pytest.approx(0.3)
    assert r["seeds with last > first"] == "2 of 2" and r["campaign seeds"] == "0, 1"


def test_holm_runs_over_each_measures_rows():
    rows = _rows(pooled_table(RUNS))
    for measure in ("success", "fitness"):
        raw = [rows[(n, measure)]["paired_wilcoxon_p"] for n in RUNS]
        assert [rows[(n, measure)]["holm_p"] for n in RUNS] == list(holm(raw))


def test_runs_against_their_base():
    table = pooled_table(RUNS, {"fresh": ("fixed", RUNS["fixed"])})
    assert table.columns[:len(COLUMNS)] == COLUMNS
    rows = _rows(table)
    fresh, fixed = rows[("fresh", "success")], rows[("fixed", "success")]
    base_last = np.concatenate([RUNS["fixed"][s].last["success"] for s in (0, 1)])
    ours = np.concatenate([RUNS["fresh"][s].last["success"] for s in (0, 1)])
    assert fresh["base"] == "fixed" and fresh["last − base"] == pytest.approx(ours.mean() - base_last.mean())
    assert fresh["vs base ci95_low"] <= fresh["last − base"] <= fresh["vs base ci95_high"]
    assert fresh["vs base mwu_p"] == mann_whitney_p(base_last, ours) and fresh["vs base holm_p"] == fresh["vs base mwu_p"]
    assert fixed["base"] == "" and np.isnan(fixed["vs base mwu_p"])


def test_mann_whitney_of_equal_constants_is_one_and_cells_compare_with_fixed():
    assert mann_whitney_p(np.ones(3), np.ones(4)) == 1.0
    assert base_cell("random-k3-budget") == "random-fixed" and base_cell("jitter-fixed") == "jitter-fixed"
