"""Fitness of Scenario B (thesis 2.3.3): eq. 2.3 for survivors, eq. 2.4 for failures, and their inputs
E_avg_norm (`phase_energy`) and S_total_norm (`capture_score`)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from baldwin.config import scenario_from_dict
from baldwin.evolve import genome as g
from baldwin.evolve.genome import LAYOUT_B
from baldwin.fitness import capture_score, fitness_b, phase_energy
from baldwin.simulate import run_population

T = 43_200
PHASE = 14_400
CAPACITY = 100.0


def f_b(survived, ticks, energy, score):
    return fitness_b(np.array([survived]), np.array([ticks]), T, np.array([energy]), np.array([score]))


# --- eq. 2.3: survivors -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "energy, score, expected",
    [
        (0.5, 0.5, 4.0),
        (1.0, 1.0, 5.0),  # the maximum
        (0.0, 0.0, 3.0),  # S = 0 counts as S >= 0
        (0.7, 0.0, 3.7),
        (0.2, -0.3, 3.1),  # any S < 0 costs exactly 0.1
        (0.2, -1.0, 3.1),
        (0.0, -1.0, 2.9),  # the minimum
        (0.0, -1e-12, 2.9),
        (0.6, 0.25, 3.85),
    ],
)
def test_eq_2_3_survivors(energy, score, expected):
    f = f_b(True, T, energy, score)
    assert f.shape == (1,) and f.dtype == np.float64
    assert f[0] == pytest.approx(expected, abs=1e-15)


# --- eq. 2.4: failures --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "ticks, energy, score, expected",
    [
        (21_600, 0.4, 0.5, 0.25 + 0.2 + 1.5),  # 1.95
        (21_600, 0.4, 0.0, 0.25 + 0.2 + 1.0),  # S = 0: S + 1
        (21_600, 0.4, -0.5, 0.25 + 0.2),  # S < 0: nothing
        (21_600, 0.4, -1.0, 0.45),
        (0, 0.0, -1.0, 0.0),  # the minimum
        (0, 0.0, 0.0, 1.0),
        (4_320, 0.2, 1.0, 0.05 + 0.1 + 2.0),
        (43_199, 1.0, 1.0, 0.5 * 43_199 / T + 0.5 + 2.0),  # just below the maximum 3
        (10_800, 0.0, -0.2, 0.125),
    ],
)
def test_eq_2_4_failures(ticks, energy, score, expected):
    assert f_b(False, ticks, energy, score)[0] == pytest.approx(expected, abs=1e-15)


def test_survival_dominates_failure_unless_scores_differ():
    """The same lifetime statistics always score higher as a survivor (T_norm < 1 for a failure)."""
    rng = np.random.default_rng(0)
    energy = rng.random(1000)
    score = rng.uniform(-1, 1, 1000)
    ticks = rng.integers(0, T, 1000)
    surv = fitness_b(np.ones(1000, bool), np.full(1000, T), T, energy, score)
    fail = fitness_b(np.zeros(1000, bool), ticks, T, energy, score)
    assert np.all(surv > fail)


def test_ranges_2_9_to_5_and_0_to_3():
    rng = np.random.default_rng(1)
    n = 20_000
    energy = np.concatenate([rng.random(n), [0.0, 1.0, 0.0, 1.0]])
    score = np.concatenate([rng.uniform(-1, 1, n), [-1.0, 1.0, 0.0, -1e-9]])
    ticks = np.concatenate([rng.integers(0, T, n), [0, T - 1, 0, T - 1]])
    m = energy.size
    surv = fitness_b(np.ones(m, bool), np.full(m, T), T, energy, score)
    fail = fitness_b(np.zeros(m, bool), ticks, T, energy, score)
    assert surv.min() >= 2.9 - 1e-15 and surv.max() <= 5.0 + 1e-15
    assert fail.min() >= 0.0 and fail.max() <= 3.0
    assert surv.min() == pytest.approx(2.9, abs=1e-15) and surv.max() == 5.0
    assert fail.min() == 0.0 and fail.max() == pytest.approx(3.0 - 0.5 / T, abs=1e-12)


def test_vectorised_mixed_population():
    survived = np.array([True, False, True, False])
    ticks = np.array([T, 21_600, T, 100])
    energy = np.array([0.3, 0.5, 0.9, 0.1])
    score = np.array([0.2, 0.2, -0.5, -0.5])
    f = fitness_b(survived, ticks, T, energy, score)
    expected = [3.0 + 0.3 + 0.2, 0.25 + 0.25 + 1.2, 3.0 + 0.9 - 0.1, 0.5 * 100 / T + 0.05]
    np.testing.assert_allclose(f, expected, rtol=0, atol=1e-15)


def test_integer_ticks_are_not_floor_divided():
    f = fitness_b(np.array([False]), np.array([1], dtype=np.int64), 2, np.array([0.0]), np.array([-1.0]))
    assert f[0] == 0.25


# --- phase_energy -------------------------------------------------------------------------------


def test_phase_energy_full_lifetime_averages_each_phase():
    battery = np.array([[PHASE * 50.0, PHASE * 100.0, PHASE * 25.0]])
    e = phase_energy(battery, np.array([T]), PHASE, CAPACITY)
    assert e.shape == (1, 3)
    np.testing.assert_allclose(e, [[0.5, 1.0, 0.25]], rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    "ticks, battery, expected",
    [
        (20_000, [PHASE * 80.0, 5_600 * 40.0, 0.0], [0.8, 0.4, 0.0]),  # phase 2 part-lived, phase 3 never
        (PHASE, [PHASE * 60.0, 0.0, 0.0], [0.6, 0.0, 0.0]),  # died on the last tick of TYPE1
        (PHASE + 1, [PHASE * 60.0, 1 * 30.0, 0.0], [0.6, 0.3, 0.0]),  # one tick of TYPE2
        (2 * PHASE + 10, [PHASE * 10.0, PHASE * 20.0, 10 * 90.0], [0.1, 0.2, 0.9]),
        (0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
        (100, [100 * 50.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
    ],
)
def test_phase_energy_partial_lives(ticks, battery, expected):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # 0 / 0 of an unreached phase must not warn
        e = phase_energy(np.array([battery]), np.array([ticks]), PHASE, CAPACITY)
    np.testing.assert_allclose(e[0], expected, rtol=0, atol=1e-15)
    assert np.all(np.isfinite(e))


def test_phase_energy_unreached_phase_counts_zero_even_with_a_stray_sum():
    e = phase_energy(np.array([[PHASE * 50.0, 7.0, 7.0]]), np.array([PHASE]), PHASE, CAPACITY)
    assert list(e[0]) == [0.5, 0.0, 0.0]


def test_phase_energy_vectorised():
    battery = np.array([[PHASE * 50.0, PHASE * 50.0, PHASE * 50.0], [100 * 20.0, 0.0, 0.0]])
    e = phase_energy(battery, np.array([T, 100]), PHASE, CAPACITY)
    np.testing.assert_allclose(e, [[0.5, 0.5, 0.5], [0.2, 0.0, 0.0]], rtol=0, atol=1e-15)


# --- capture_score ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "correct, wrong, expected",
    [(3, 1, 0.5), (1, 3, -0.5), (2, 0, 1.0), (0, 2, -1.0), (5, 5, 0.0), (7, 2, 5 / 9)],
)
def test_capture_score(correct, wrong, expected):
    s = capture_score(np.array([correct]), np.array([wrong]), -1.0)
    assert s[0] == pytest.approx(expected, abs=1e-15)


@pytest.mark.parametrize("no_capture", [-1.0, 0.0, 0.25])
def test_capture_score_without_captures(no_capture):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = capture_score(np.array([0, 1, 0]), np.array([0, 0, 1]), no_capture)
    assert list(s) == [no_capture, 1.0, -1.0]


def test_capture_score_range():
    rng = np.random.default_rng(2)
    c, w = rng.integers(0, 50, 1000), rng.integers(0, 50, 1000)
    s = capture_score(c, w, -1.0)
    assert np.all(s >= -1.0) and np.all(s <= 1.0)


@pytest.mark.parametrize("correct, wrong, expected", [(30, 10, 0.2), (10, 30, -0.2), (0, 5, -0.05), (150, 0, 1.0)])
def test_capture_score_over_the_most_correct_captures(correct, wrong, expected):
    s = capture_score(np.array([correct, 0]), np.array([wrong, 0]), -1.0, 100.0)
    assert s[0] == pytest.approx(expected, abs=1e-15) and s[1] == -1.0  # clipped to [-1, 1]; no capture: -1


def test_the_bound_follows_the_schedule_and_the_layout():
    from baldwin.sim.registry import _max_captures_b

    assert _max_captures_b(scenario_from_dict({"extends": "b"})) == 4 * 144 * 3  # [B-score]: 1,728
    two_phases = scenario_from_dict({"extends": "b", "time": {"lifetime_ticks": 1000, "phase_ticks": 500,
                                                               "phases": ["TYPE1", "TYPE2"]}})
    assert _max_captures_b(two_phases) == 4 * 5 * 2
    no_yellow = scenario_from_dict({"extends": "b", "bots": {"layout": [{"colour": "RED", "x_m": 1.0, "y_m": 0.0}]}})
    assert _max_captures_b(no_yellow) == 144  # only TYPE2 rewards a colour present
    ratio = scenario_from_dict({"extends": "b", "fitness": {"score_over": "captures"}})
    assert "score_over" not in ratio.model_dump()["fitness"]  # the old default is not serialised


# --- through run_population ---------------------------------------------------------------------


SHORT = scenario_from_dict({"extends": "b", "time": {"lifetime_ticks": 900, "phase_ticks": 300}})


def test_population_fitness_is_eq_2_3_2_4_of_its_own_statistics():
    genomes = LAYOUT_B.random(42, 12)
    genomes[:, g.ACTOR_HIDDEN] = 0
    res = run_population(SHORT, genomes, np.arange(12), parallel=False)
    energy = res.extra["phase_energy"]
    score = res.extra["score"]
    assert energy.shape == (12, 3) and score.shape == (12,)
    assert np.all((energy >= 0) & (energy <= 1))
    np.testing.assert_array_equal(res.fitness, fitness_b(res.survived, res.ticks, 900, energy.mean(axis=1), score))
    assert np.all(res.fitness[res.survived] >= 2.9) and np.all(res.fitness[res.survived] <= 5.0)
    assert np.all(res.fitness[~res.survived] >= 0.0) and np.all(res.fitness[~res.survived] <= 3.0)
    # correct = captures of each phase's rewarded colour (YELLOW, RED, GREEN), wrong = the others
    captured = res.counts[:, :, 5:8]
    for phase, colour in enumerate([0, 1, 2]):
        np.testing.assert_array_equal(res.extra["correct_per_phase"][:, phase], captured[:, phase, colour])
        np.testing.assert_array_equal(res.extra["wrong_per_phase"][:, phase],
                                      captured[:, phase].sum(axis=1) - captured[:, phase, colour])
    c, w = res.extra["correct_per_phase"].sum(axis=1), res.extra["wrong_per_phase"].sum(axis=1)
    # S_total_norm over the bound of [B-score]: 4 rewarded ColorBots x 300 // 100 ticks x 3 phases
    assert SHORT.fitness.score_over == "max_captures"
    np.testing.assert_array_equal(score, capture_score(c, w, -1.0, 36.0))
    # the whole-life mean energy and the per-phase ones come from the same battery readings
    # (phase_energy_over = "phase_ticks": each phase's battery sum over all its 300 ticks)
    assert SHORT.fitness.phase_energy_over == "phase_ticks"
    np.testing.assert_allclose((energy * 300).sum(axis=1) / np.maximum(res.ticks, 1), res.mean_energy,
                               rtol=1e-12, atol=1e-12)
