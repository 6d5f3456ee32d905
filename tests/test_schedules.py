"""Non-stationary schedules (docs/scenarios.md): per-phase lengths, environments that override
another's keys, packs active in several environments, per-environment capture units in B; the
kernels against the reference on irregular schedules, and the refusals of bad schedules."""

from __future__ import annotations

import tomllib
from importlib import resources

import numpy as np
import pytest

from baldwin import rng
from baldwin.config import load_scenario, packaged_scenarios, scenario_from_dict
from baldwin.errors import ConfigError
from baldwin.fitness import phase_energy
from baldwin.sim import scenario_a, scenario_b
from conftest import scenario_with
from contract import check_contract, run_cli, snapshot
from test_equivalence_a import MANY as MANY_A
from test_equivalence_a import assert_same_lifetime as same_a
from test_equivalence_b import RANDOM as RANDOM_B
from test_equivalence_b import assert_same_lifetime as same_b
from test_equivalence_b import good_forager


def task_with(name: str, **overrides):
    """A shipped task with dotted-key overrides (a missing table is created: it extends a or b)."""
    data = tomllib.loads(resources.files("baldwin.scenarios").joinpath(f"{name}.toml").read_text())
    for dotted, value in overrides.items():
        *path, key = dotted.split(".")
        node = data
        for part in path:
            node = node.setdefault(part, {})
        node[key] = value
    return scenario_from_dict(data, "test")


# A short irregular A: five phases of unequal length, ENV3 (extends ENV1) and packs in two envs.
IRREGULAR_A = {"time.lifetime_ticks": 2400, "time.phases": ["ENV1", "ENV3", "ENV2", "ENV1", "ENV3"],
               "time.phase_ticks": [700, 300, 500, 401, 499]}


def irregular_b(**time) -> dict:
    """B returning to YELLOW, with an environment TYPE4 (extends TYPE1) that pays another amount."""
    return {"extends": "b",
            "time": {"lifetime_ticks": 3000, "phases": ["TYPE1", "TYPE2", "TYPE4", "TYPE3", "TYPE1"],
                     "phase_ticks": [900, 300, 700, 500, 600], **time},
            "envs": {"TYPE4": {"extends": "TYPE1", "correct_units": 1.5, "wrong_units": -1.0}}}


def test_the_shipped_tasks_load_by_name_and_by_path():
    assert {"a", "b", "a_irregular", "b_return"} <= set(packaged_scenarios())
    a = load_scenario("a_irregular")
    assert a == load_scenario("src/baldwin/scenarios/a_irregular.toml")
    assert a.time.phase_lengths == (18000, 9000, 5400, 10800) and sum(a.time.phase_lengths) == 43200
    assert a.envs["ENV3"].reactivation_ticks == 80 and a.envs["ENV3"].movement_cost_per_m == 9.0
    assert sum("ENV3" in p.envs for p in a.packs.layout) == 6
    b = load_scenario("b_return")
    assert [b.envs[e].rewarded_colour for e in b.time.phases] == ["YELLOW", "RED", "GREEN", "YELLOW"]
    assert b.time.phase_starts == (0, 14400, 25200, 36000) and sum(b.time.phase_lengths) == 43200


def test_one_phase_length_is_every_phase_with_the_last_ending_with_the_lifetime():
    t = scenario_with(**{"time.lifetime_ticks": 2500, "time.phase_ticks": 600,
                         "time.phases": ["ENV1", "ENV2", "ENV1", "ENV2", "ENV1"]}).time
    assert t.phase_starts == (0, 600, 1200, 1800, 2400) and t.phase_lengths == (600, 600, 600, 600, 100)
    assert [t.phase_at(k) for k in (0, 599, 600, 2399, 2400, 2499)] == [0, 0, 1, 3, 4, 4]


@pytest.mark.parametrize("recharging_in_distance", [True, False])
def test_irregular_a_kernel_matches_reference(recharging_in_distance):
    cfg = task_with("a_irregular", **IRREGULAR_A, **{"sensor.recharging_packs_in_distance": recharging_in_distance})
    for i, genome in enumerate(MANY_A[:20]):
        same_a(cfg, genome, seed=i)


def test_irregular_b_kernel_matches_reference():
    cfg = scenario_from_dict(irregular_b(), "test")
    for i, genome in enumerate(RANDOM_B[:8]):
        same_b(cfg, genome, seed=i)
    kernel = same_b(cfg, good_forager(3), 3)
    assert kernel["counts"][:, scenario_b.COUNT_CAPTURED:scenario_b.COUNT_CAPTURED + 3].sum() > 0


def test_b_return_kernel_matches_reference():
    cfg = task_with("b_return", **{"time.lifetime_ticks": 3000, "time.phase_ticks": [1000, 700, 800, 500]})
    for i, genome in enumerate(RANDOM_B[:4]):
        same_b(cfg, genome, seed=i)
    same_b(cfg, good_forager(3), 3)


def test_a_kernel_switches_phase_at_each_start_with_that_envs_packs():
    cfg = task_with("a_irregular", **IRREGULAR_A)
    params = scenario_a.params_a(cfg)
    worlds = scenario_a.start_world_a(params, rng.stream_key(5, rng.STREAM_ARENA))
    w = worlds[0]
    seen = set()
    while w["tick"] < cfg.time.lifetime_ticks and not w["died"]:
        phase = cfg.time.phase_at(int(w["tick"]))
        env = cfg.time.phases[phase]
        assert (w["phase"], w["env"]) == (phase, cfg.env_names.index(env))
        active = [env in p.envs for p in cfg.packs.layout]
        assert [bool(a) for a in w["pack_active"][: len(active)]] == active  # WAIT captures nothing
        seen.add(phase)
        scenario_a.step_world_a(worlds, params, scenario_a.WAIT)
    assert seen == set(range(len(cfg.time.phases)))


def test_b_capture_units_per_environment():
    cfg = scenario_from_dict(irregular_b(), "test")
    p = scenario_b.params_b(cfg)[0]
    envs = cfg.env_names
    assert [p["env_correct_units"][envs.index(e)] for e in cfg.time.phases] == [3.0, 3.0, 1.5, 3.0, 3.0]
    assert [p["env_wrong_units"][envs.index(e)] for e in cfg.time.phases] == [-0.4, -0.4, -1.0, -0.4, -0.4]
    assert cfg.envs["TYPE4"].rewarded_colour == "YELLOW"


def test_phase_energy_divides_each_phase_by_its_own_length():
    lengths = (100, 300, 50)
    battery = np.array([[100 * 20.0, 300 * 40.0, 50 * 80.0], [100 * 20.0, 30 * 40.0, 0.0]])
    ticks = np.array([450, 130])
    np.testing.assert_allclose(phase_energy(battery, ticks, lengths, 100.0, "phase_ticks"),
                               [[0.2, 0.4, 0.8], [0.2, 0.04, 0.0]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(phase_energy(battery, ticks, lengths, 100.0, "lived_ticks"),
                               [[0.2, 0.4, 0.8], [0.2, 0.4, 0.0]], rtol=0, atol=1e-15)


@pytest.mark.parametrize("body, expect", [
    ('extends = "a"\n[time]\nphase_ticks = [20000, 5000, 8000, 10000]\n',
     "time.phase_ticks sums to 43000 ticks but time.lifetime_ticks is 43200"),
    ('extends = "a"\n[time]\nphase_ticks = [20000, 5000, 18200]\n',
     "time.phase_ticks has 3 lengths but time.phases has 4 entries"),
    ('extends = "a"\n[time]\nphase_ticks = [20000, 0, 8000, 15200]\n', "time.phase_ticks[1] = 0: must be an integer"),
    ('extends = "a"\n[time]\nphase_ticks = [20000, 5000.0, 8000, 10200]\n', "time.phase_ticks[1] = 5000.0"),
    ('extends = "a"\n[time]\nphase_ticks = []\n', "time.phase_ticks: a list of phase lengths must have 1 to"),
    ('extends = "a"\n[time]\nphases = ["ENV1", "ENV2", "ENV3", "ENV1"]\n',
     "time.phases[2]: unknown environment 'ENV3' (known: ENV1, ENV2)"),
    ('extends = "a"\n[envs.ENV3]\nextends = "ENV9"\n', "envs.ENV3.extends = 'ENV9': unknown environment"),
    ('extends = "a"\n[envs.ENV3]\nextends = "ENV4"\n[envs.ENV4]\nextends = "ENV3"\n', "in a cycle"),
    ('extends = "a"\n[envs.ENV3]\nreactivation_ticks = 5\n', "envs.ENV3.movement_cost_per_m"),
    ('extends = "a"\n[packs]\nlayout = [{ env = ["ENV1", "ENV7"], x_m = 0.0, y_m = 0.0 }]\n',
     "packs.layout[0].env: unknown environment 'ENV7'"),
    ('extends = "b"\n[envs.TYPE1]\ncorrect_units = inf\n', "envs.TYPE1.correct_units"),
])
def test_bad_schedules_are_named_in_one_line(tmp_path, body, expect):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    with pytest.raises(ConfigError) as err:
        load_scenario(str(path))
    assert expect in str(err.value) and "\n" not in str(err.value), str(err.value)
    before = snapshot(tmp_path)
    outcome = run_cli(["simulate", "bad.toml", "--seed", "1", "--json"], tmp_path)
    check_contract(outcome, before, snapshot(tmp_path))
    assert outcome.code == 2 and expect in outcome.stderr, outcome.stderr
