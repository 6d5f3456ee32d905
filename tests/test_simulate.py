"""The population driver: determinism, parallel == serial, rows spread over threads, isolation of
failing lifetimes."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from baldwin import rng
from baldwin.errors import BaldwinError
from baldwin.evolve import genome as g
from baldwin.evolve.genome import LAYOUT_A
from baldwin.simulate import lifetimes, run_population, run_rows
from conftest import scenario_with

SHORT = scenario_with(**{"time.lifetime_ticks": 4000, "time.phase_ticks": 1000})
POP = LAYOUT_A.random(rng.derive_key("simulate-test"), 24)


def as_tuple(r):
    return r.ticks.tolist(), r.survived.tolist(), r.fitness.tolist(), r.counts.tolist()


def test_parallel_equals_serial_bit_for_bit():
    seeds = np.arange(24) + 5
    assert as_tuple(run_population(SHORT, POP, seeds, parallel=True)) == as_tuple(run_population(SHORT, POP, seeds, parallel=False))


class SlowRows:
    """A stand-in kernel: doubles its rows, sleeping (without the GIL) to let other threads in."""

    def __init__(self):
        self.threads, self.calls = set(), 0
        self.py_func = SlowRows.__call__

    def __call__(self, factor, source, out):
        self.calls += 1
        self.threads.add(threading.get_ident())
        time.sleep(0.01)
        out[:] = factor * source


@pytest.mark.parametrize("parallel", [True, False])
def test_rows_are_spread_one_at_a_time_over_the_threads_or_run_in_one_call(parallel, monkeypatch):
    monkeypatch.setattr(lifetimes, "worker_threads", lambda: 2)
    kernel, source = SlowRows(), np.arange(10.0)
    out = np.zeros(10)
    run_rows(kernel, (2.0,), (source, out), parallel)
    assert out.tolist() == (2.0 * source).tolist()
    assert (kernel.calls, len(kernel.threads)) == ((10, 2) if parallel else (1, 1))


def test_a_lifetime_does_not_depend_on_its_batch():
    seeds = np.arange(24)
    whole = run_population(SHORT, POP, seeds)
    alone = run_population(SHORT, POP[7:8], seeds[7:8])
    assert whole.fitness[7] == alone.fitness[0] and whole.ticks[7] == alone.ticks[0]


def test_non_finite_lifetime_fails_alone():
    cfg = scenario_with(**{"time.lifetime_ticks": 4000, "time.phase_ticks": 1000, "reward.energy_scale_units": 1e-300})
    pop = POP.copy()
    pop[3, [g.ALPHA1, g.ALPHA2, g.P1, g.P2]] = 1.0
    pop[3, [g.ACTOR_HIDDEN, g.CRITIC_HIDDEN]] = 5
    result = run_population(cfg, pop, 1)
    assert result.non_finite[3] and not result.survived[3]
    assert np.isfinite(result.fitness).all()
    assert 0.0 <= result.fitness[3] < 1.0


def test_one_seed_broadcasts_and_seeds_matter():
    a = run_population(SHORT, POP[:4], 3)
    b = run_population(SHORT, POP[:4], [3, 3, 3, 3])
    c = run_population(SHORT, POP[:4], [4, 4, 4, 4])
    assert as_tuple(a) == as_tuple(b)
    assert as_tuple(a) != as_tuple(c)


def test_fitness_ranges_match_eqs_2_1_and_2_2(cfg_a):
    result = run_population(cfg_a, POP, np.arange(24))
    survivors, failures = result.fitness[result.survived], result.fitness[~result.survived]
    assert ((survivors >= 1.0) & (survivors <= 2.0)).all()
    assert ((failures >= 0.0) & (failures <= 0.99)).all()
    assert result.survived.any() and (~result.survived).any()


def test_rejects_bad_input():
    with pytest.raises(BaldwinError, match="genes per row"):
        run_population(SHORT, POP[:, :-1], 1)
    with pytest.raises(BaldwinError, match="seed"):
        run_population(SHORT, POP[:2], -1)
