"""Learnability: with learning on and no evolution, the designed behaviour of 2.1.1 / 2.1.2 emerges
in the shipped economies (baldwin.experiments.learnability, docs/assumptions.md [learnability]).

Scenario B runs populations of one hand-set genome on 100 seeds of the development range through
the kernel; Scenario A reads the learner's P(WAIT) decision by decision from the reference's trace
(which the equivalence tests tie to the kernel).
"""

from __future__ import annotations

import pytest

from baldwin.config import load_scenario
from baldwin.evolve.genome import LAYOUT_B
from baldwin.experiments.learnability import (B_MIN_RED_PER_LIFE, B_SEEDS, GENOMES, captures_by_phase, explorer,
                                              learnability_violations, wait_rise)
from baldwin.sim.scenario_b import GREEN, RED, YELLOW
from conftest import scenario_with

B = load_scenario("b")


@pytest.mark.parametrize("name", sorted(GENOMES))
def test_b_the_rewarded_colour_comes_to_dominate_within_a_phase(name):
    """TYPE1 throughout: by the last third of the life nearly every capture is YELLOW."""
    captured = captures_by_phase(B, ["TYPE1"] * 3, GENOMES[name](LAYOUT_B))
    late = captured[2]
    assert late[YELLOW] > 100 and late[YELLOW] >= 10 * (late[RED] + late[GREEN]), captured.tolist()


def test_b_re_adapts_after_a_switch_to_another_colour():
    """TYPE1, then TYPE2 twice as long: the explorer unlearns YELLOW and captures RED."""
    captured = captures_by_phase(B, ["TYPE1", "TYPE2", "TYPE2"], explorer(LAYOUT_B))
    assert captured[0][YELLOW] > 3 * (captured[0][RED] + captured[0][GREEN]), captured.tolist()
    late = captured[2]
    assert late[RED] >= B_MIN_RED_PER_LIFE * len(B_SEEDS) and late[RED] >= 3 * (late[YELLOW] + late[GREEN]), captured.tolist()


def test_b_the_check_fails_where_beta_cannot_move():
    """The check can fail: with beta driven by eq. 3.2's normalised performance at the reward scale
    of 3 units, every decision of the explorer falls below en1 and it keeps capturing YELLOW into TYPE2,
    where nearly every life ends (the few that re-adapt leave the mean far below B_MIN_RED_PER_LIFE)."""
    stuck = scenario_with("b", **{"learner.beta_input": "performance_norm", "reward.energy_scale_units": 3.0})
    assert any("TYPE2" in v for v in learnability_violations(stuck))


def test_a_waiting_by_a_just_captured_env2_pack_rises():
    """In ENV2 the pack comes back in 20 ticks: the patient learner learns to WAIT after a capture."""
    early, late = wait_rise(load_scenario("a"))
    assert late > early + 0.1, (early, late)


PREVIOUS_A = {"actions.wait_ends_on": "cone"}
"""Scenario A's rule before [A-wait-end]: a WAIT ended early by a pack in the cone only."""


def test_a_the_check_fails_where_waiting_pays_only_through_a_discounted_capture():
    """The check can fail: under the previous rules a WAIT after a capture lasted until the pack came
    back (up to 20 ticks, 10 s), so its reward came only through the capture after it, discounted by
    gamma^10, and the patient learner's P(WAIT) after a capture fell ([learnability])."""
    early, late = wait_rise(scenario_with("a", **PREVIOUS_A))
    assert not late > early + 0.1, (early, late)
