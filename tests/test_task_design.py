"""The task design of 2.1.1 / 2.1.2 holds in the shipped economies: scripted strategies, run by the
same world kernels as the learners on the check's 30 development seeds (not the test seeds), rank
as the thesis designs them (docs/assumptions.md [design])."""

from __future__ import annotations

import pytest

from baldwin.experiments.baselines import (DESIGN_SEEDS, one_environment, play, run_baselines, summary,
                                           task_design_violations)
from baldwin.config import load_scenario
from conftest import scenario_with

SEEDS = list(DESIGN_SEEDS)


@pytest.fixture(scope="module")
def a_report():
    return run_baselines(load_scenario("a"), SEEDS)


@pytest.fixture(scope="module")
def b_report():
    return run_baselines(load_scenario("b"), SEEDS)


def test_a_wait_by_pack_wins_env2_and_loses_env1(a_report):
    env = a_report["environments"]
    assert env["ENV2"]["wait-by-pack"] > env["ENV2"]["search-capture"]
    assert env["ENV1"]["search-capture"] > env["ENV1"]["wait-by-pack"]
    assert a_report["oracle"] == {"ENV1": "search-capture", "ENV2": "wait-by-pack"}


def test_a_phase_oracle_beats_every_fixed_strategy(a_report):
    p = a_report["policies"]
    for name in ("random", "search-capture", "wait-by-pack"):
        assert p["phase-oracle"]["fitness"] > p[name]["fitness"], name


def test_b_capture_rewarded_beats_capture_any_and_capture_wrong_dies(b_report):
    p = b_report["policies"]
    assert p["capture-rewarded"]["fitness"] >= p["capture-any"]["fitness"] + 0.5
    assert p["capture-rewarded"]["survival"] > p["capture-any"]["survival"]
    assert p["capture-wrong"]["survival"] == 0.0


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_no_violation_in_the_shipped_economies(scenario):
    assert task_design_violations(load_scenario(scenario)) == []  # on DESIGN_SEEDS, as calibration runs it


def test_the_nearest_capture_rule_traps_even_the_oracle():
    """Measured reason for [B-capture-rule]: with CAPTURE bound to the nearest ColorBot in view, the
    rewarded-colour oracle is stuck in front of a nearer ColorBot of another colour (CAPTURE is
    penalised, SEARCH for the rewarded colour ends at once) and dies in every lifetime."""
    trapped = summary(play(scenario_with("b", **{"actions.capture_rule": "nearest"}), "capture-rewarded", SEEDS))
    assert trapped["survival"] == 0.0
    assert summary(play(load_scenario("b"), "capture-rewarded", SEEDS))["survival"] == 1.0


def test_a_strategies_are_deterministic_per_seed():
    cfg = one_environment(load_scenario("a"), "ENV2")
    first, again = play(cfg, "random", SEEDS[:5]), play(cfg, "random", SEEDS[:5])
    assert (first.ticks == again.ticks).all() and (first.fitness == again.fitness).all()
