"""Every world kind of the registry honours its record: a new record is covered by these tests."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from baldwin import rng
from baldwin.experiments.baselines import play
from baldwin.config import load_scenario
from baldwin.sim.registry import WORLDS, world
from baldwin.simulate import decision_log, run_population
from conftest import scenario_with

KINDS = sorted(WORLDS)


@pytest.fixture(params=KINDS)
def kind(request):
    return WORLDS[request.param]


def short(kind_id: str):
    return scenario_with(kind_id, **{"time.lifetime_ticks": 2000, "time.phase_ticks": 1000,
                                     "time.phases": load_scenario(kind_id).time.phases[:2]})


def test_lookup_by_config_and_id(kind):
    cfg = load_scenario(kind.id)
    assert world(cfg) is kind is world(kind.id)
    with pytest.raises(ValueError, match="unknown world kind"):
        world("no-such-world")


def test_kernel_agrees_with_its_reference(kind):
    cfg = short(kind.id)
    reference = kind.reference_module()
    for i, genome in enumerate(kind.layout.random(rng.derive_key("registry", kind.id), 4)):
        log = decision_log(cfg, genome, seed=10 + i)
        ref = reference.run_lifetime(cfg, genome, 10 + i)
        assert log["decisions"].shape[1] == kind.decision_width
        assert log["decisions"].tolist() == [list(d) for d in ref.decisions]
        for column, name in enumerate(kind.count_names):
            assert log["counts"][:, column].tolist() == ref.counts[name], name


def test_extra_columns_round_trip_and_describe(kind):
    cfg = short(kind.id)
    genomes = kind.layout.random(rng.derive_key("registry-extra", kind.id), 6)
    result = run_population(cfg, genomes, np.arange(6))
    n_phases = len(cfg.time.phases)
    packed = kind.extra.pack(result.extra, 6)
    assert packed.shape == (6, kind.extra.width(n_phases))
    for name, values in kind.extra.split(packed, n_phases).items():
        np.testing.assert_array_equal(values, result.extra[name])
    assert len(kind.extra.csv_columns(n_phases)) == len(kind.extra.csv_values(kind.extra.split(packed, n_phases), 0))
    record = result.lifetime(0)
    assert set(record["actions"]) == set(kind.action_names)
    assert all(len(v) == n_phases for v in record["actions"].values())


def test_names_and_labels(kind):
    cfg = load_scenario(kind.id)
    assert kind.layout.n_actor_out == kind.n_probabilities
    assert set(kind.action_names) <= set(kind.count_names)
    assert len(kind.phase_labels(cfg)) == len(cfg.time.phases)
    assert kind.rewarded(cfg) == [] or len(kind.rewarded(cfg)) == len(cfg.time.phases)
    marks = kind.reference_module().World(cfg, 1).target_marks()
    assert marks and all(-1 <= k < len(kind.target_kinds(cfg)) for _, _, k in marks)
    assert kind.env_id in gym.registry


def test_every_scripted_strategy_plays(kind):
    cfg = short(kind.id)
    for name in kind.strategies:
        result = play(cfg, name, [1, 2])
        assert result.ticks.min() > 0 and np.isfinite(result.fitness).all(), name
