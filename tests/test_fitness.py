"""Fitness of Scenario A (thesis 2.3.3): eq. 2.1 for survivors, eq. 2.2 for failures."""

from __future__ import annotations

import numpy as np
import pytest

from baldwin.config import scenario_from_dict
from baldwin.evolve.genome import LAYOUT_A
from baldwin.fitness import fitness_a
from baldwin.simulate import run_population

T = 43_200


@pytest.mark.parametrize("energy, expected", [(0.0, 1.0), (0.25, 1.25), (0.5, 1.5), (1.0, 2.0)])
def test_eq_2_1_survivors_score_one_plus_mean_energy(energy, expected):
    f = fitness_a(np.array([True]), np.array([T]), T, np.array([energy]))
    assert f.shape == (1,)
    assert f[0] == expected


@pytest.mark.parametrize(
    "ticks, energy, expected",
    [
        (21_600, 0.5, 0.5 * 0.5 + 0.49 * 0.5),  # 0.495
        (0, 0.0, 0.0),
        (4_320, 0.2, 0.5 * 0.1 + 0.49 * 0.2),  # 0.148
        (43_199, 1.0, 0.5 * 43_199 / 43_200 + 0.49),
        (10_800, 0.0, 0.125),
    ],
)
def test_eq_2_2_failures_score_half_t_norm_plus_0_49_e_avg(ticks, energy, expected):
    f = fitness_a(np.array([False]), np.array([ticks]), T, np.array([energy]))
    assert f[0] == pytest.approx(expected, abs=1e-15)


def test_thesis_values():
    assert fitness_a(np.array([False]), np.array([21_600]), T, np.array([0.5]))[0] == pytest.approx(0.495, abs=1e-15)
    assert fitness_a(np.array([False]), np.array([4_320]), T, np.array([0.2]))[0] == pytest.approx(0.148, abs=1e-15)


def test_vectorised_mixed_population():
    survived = np.array([True, False, True, False, False])
    ticks = np.array([T, 21_600, T, 100, 43_000])
    energy = np.array([0.3, 0.5, 0.9, 0.1, 0.8])
    f = fitness_a(survived, ticks, T, energy)
    expected = np.array(
        [1.3, 0.5 * 0.5 + 0.49 * 0.5, 1.9, 0.5 * 100 / T + 0.49 * 0.1, 0.5 * 43_000 / T + 0.49 * 0.8]
    )
    assert f.shape == (5,)
    assert f.dtype == np.float64
    np.testing.assert_allclose(f, expected, rtol=0, atol=1e-15)


def test_integer_ticks_are_not_floor_divided():
    f = fitness_a(np.array([False]), np.array([1], dtype=np.int64), 2, np.array([0.0]))
    assert f[0] == 0.25


def test_every_survivor_beats_every_failure():
    rng = np.random.default_rng(0)
    n = 2000
    energy = rng.uniform(0.0, 1.0, n)
    ticks = rng.integers(0, T, n)  # failures die before the end
    survivors = fitness_a(np.ones(n, bool), np.full(n, T), T, energy)
    failures = fitness_a(np.zeros(n, bool), ticks, T, energy)
    assert survivors.min() >= 1.0 and survivors.max() <= 2.0
    assert failures.min() >= 0.0 and failures.max() < 0.99 + 1e-12
    assert failures.max() < survivors.min()
    # the best possible failure (T_norm -> 1, E_avg = 1) still scores below 1
    assert fitness_a(np.array([False]), np.array([T]), T, np.array([1.0]))[0] == pytest.approx(0.99, abs=1e-15)


SHORT = {
    "extends": "a",
    "time": {"lifetime_ticks": 200, "phase_ticks": 50, "phases": ["ENV1", "ENV2", "ENV1", "ENV2"]},
}


def _genomes(n, seed=3):
    return LAYOUT_A.random(seed, n)


def test_run_population_survivors_use_eq_2_1():
    cfg = scenario_from_dict(SHORT)
    res = run_population(cfg, _genomes(6), 11, parallel=False)
    assert res.survived.all()  # 200 ticks cost at most a few hundred units of the battery at birth
    np.testing.assert_array_equal(res.ticks, 200)
    np.testing.assert_allclose(res.fitness, 1.0 + res.mean_energy, rtol=0, atol=1e-15)
    assert ((res.fitness >= 1.0) & (res.fitness <= 2.0)).all()
    # mean battery of a lifetime that started at the birth fraction and changed by a little
    assert (np.abs(res.mean_energy - cfg.battery.initial_fraction) < 0.05).all()


def test_run_population_failures_use_eq_2_2():
    cfg = scenario_from_dict({**SHORT, "battery": {"initial_fraction": 10.0 / 21600.0}})  # 10 units
    res = run_population(cfg, _genomes(6), 11, parallel=False)
    assert not res.survived.any()
    assert (res.ticks < 200).all() and (res.ticks >= 1).all()
    expected = 0.5 * res.ticks / 200 + 0.49 * res.mean_energy
    np.testing.assert_allclose(res.fitness, expected, rtol=0, atol=1e-15)
    assert (res.fitness < 1.0).all()


def test_failure_energy_over_the_lifetime_reads_the_dead_ticks_as_zero():
    """[A-energy-mean] eq. 2.2 with fitness.energy_over = "lifetime_ticks": a failure at T_norm 0.25 with a
    mean battery of 0.4 over its lived ticks has E_avg_norm 0.1 over the lifetime; survivors are unchanged."""
    from baldwin.fitness import fitness_a

    survived, ticks, energy = np.array([False, True]), np.array([10800, 43200]), np.array([0.4, 0.6])
    lived = fitness_a(survived, ticks, 43200, energy)
    whole = fitness_a(survived, ticks, 43200, energy, "lifetime_ticks")
    assert lived[0] == pytest.approx(0.5 * 0.25 + 0.49 * 0.4)
    assert whole[0] == pytest.approx(0.5 * 0.25 + 0.49 * 0.1)
    assert lived[1] == whole[1] == pytest.approx(1.6)
