"""The Gymnasium environment `baldwin/ForagingA-v0` (envs/foraging_a.py)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import baldwin  # noqa: F401  (registers the environment)
from baldwin.config import load_scenario, scenario_from_dict
from baldwin.envs.foraging_a import ForagingAEnv

A = load_scenario("a")
SCALE = A.reward.energy_scale_units  # [A-reward]
SHORT = {
    "extends": "a",
    "time": {"lifetime_ticks": 200, "phase_ticks": 50, "phases": ["ENV1", "ENV2", "ENV1", "ENV2"]},
}


def test_env_is_registered_and_passes_the_checker():
    assert "baldwin/ForagingA-v0" in gym.registry
    env = gym.make("baldwin/ForagingA-v0")
    check_env(env.unwrapped, skip_render_check=True)


def test_spaces():
    env = ForagingAEnv()
    assert env.action_space == gym.spaces.Discrete(3)
    assert env.observation_space.shape == (3,)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert obs[0] == 1.0
    assert obs[1] == A.battery.initial_fraction  # the battery at birth / the 21,600-unit capacity
    assert info["tick"] == 0 and info["ticks"] == 0 and info["env"] == "ENV1"


def _rollout(env, seed, actions):
    out = [env.reset(seed=seed)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return out


def test_same_seed_same_actions_same_trajectory():
    actions = np.random.default_rng(7).integers(0, 3, 400).tolist()
    a = _rollout(gym.make("baldwin/ForagingA-v0").unwrapped, 1234, actions)
    b = _rollout(ForagingAEnv(), 1234, actions)
    assert len(a) == len(b) == 401
    np.testing.assert_array_equal(a[0][0], b[0][0])
    assert a[0][1] == b[0][1]
    for sa, sb in zip(a[1:], b[1:]):
        np.testing.assert_array_equal(sa[0], sb[0])
        assert sa[1:] == sb[1:]  # reward, terminated, truncated, info: exactly equal
    # a different seed gives another arena
    c = _rollout(ForagingAEnv(), 4321, actions[:50])
    assert any(not np.array_equal(x[0], y[0]) for x, y in zip(a[1:51], c[1:]))


def test_reset_restarts_the_same_episode():
    env = ForagingAEnv()
    actions = [2, 0, 1, 2, 0, 0, 2, 1] * 10
    first = _rollout(env, 99, actions)
    second = _rollout(env, 99, actions)
    for sa, sb in zip(first[1:], second[1:]):
        np.testing.assert_array_equal(sa[0], sb[0])
        assert sa[1:] == sb[1:]


def test_reward_info_and_durations():
    env = ForagingAEnv()
    obs, info = env.reset(seed=5)
    battery = info["battery"]
    tick = info["tick"]
    energy = 0.0
    for a in [0, 1, 2] * 100:
        obs, reward, terminated, truncated, info = env.step(a)
        assert info["duration_s"] == info["ticks"] / 2
        assert info["tick"] == tick + info["ticks"]
        assert reward == pytest.approx((info["battery"] - battery) / SCALE, abs=1e-12)
        assert obs[1] == info["battery"] / 21600.0
        assert info["battery_sum"] >= energy
        if a == 0:
            assert info["ticks"] == 2 and reward == pytest.approx(-1.5 / SCALE, abs=1e-15)
        if a == 1:
            assert 1 <= info["ticks"] <= 20
        if a == 2 and info["penalty"]:
            assert info["ticks"] == 1 and reward == pytest.approx(-2.5 / SCALE, abs=1e-15)
        if info["captured"]:
            assert reward > 0
        assert not terminated and not truncated
        battery, tick, energy = info["battery"], info["tick"], info["battery_sum"]


def test_phase_and_env_in_info():
    env = ForagingAEnv(scenario_from_dict(SHORT))
    env.reset(seed=3)
    seen = set()
    truncated = False
    while not truncated:
        _, _, terminated, truncated, info = env.step(1)
        assert not terminated
        if info["tick"] < 200:
            phase = info["tick"] // 50
            assert info["phase"] == phase
            assert info["env"] == ["ENV1", "ENV2", "ENV1", "ENV2"][phase]
            seen.add(info["env"])
    assert seen == {"ENV1", "ENV2"}


def _drain(env, seed, action):
    env.reset(seed=seed)
    steps = []
    while True:
        obs, reward, terminated, truncated, info = env.step(action)
        steps.append((terminated, truncated, info))
        if terminated or truncated:
            return obs, steps


@pytest.mark.parametrize("action", [0, 1, 2])
def test_terminated_only_when_the_battery_is_empty_dict_config(action):
    cfg = scenario_from_dict({"extends": "a", "battery": {"initial_fraction": 20.0 / 21600.0}})
    obs, steps = _drain(ForagingAEnv(cfg), 8, action)
    *alive, last = steps
    for terminated, truncated, info in alive:
        assert not terminated and not truncated
        assert info["battery"] > 0.0
    terminated, truncated, info = last
    assert terminated and not truncated
    assert info["battery"] == 0.0
    assert obs[1] == 0.0
    assert info["tick"] < 43_200


def test_terminated_with_a_toml_path(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text('extends = "a"\n\n[battery]\ninitial_fraction = 0.0001\n', encoding="utf-8")
    env = gym.make("baldwin/ForagingA-v0", scenario=str(path)).unwrapped
    assert env.cfg.battery.initial_fraction == 0.0001
    obs, steps = _drain(env, 2, 0)  # 2.16 units, 0.75 per SEARCH tick: dies on the 3rd tick
    assert len(steps) == 2
    assert not steps[0][0] and steps[0][2]["battery"] == pytest.approx(0.66, abs=1e-12)
    terminated, truncated, info = steps[-1]
    assert terminated and not truncated and info["battery"] == 0.0
    assert info["tick"] == 3 and info["ticks"] == 1
    with pytest.raises(RuntimeError):
        env.step(0)


@pytest.mark.parametrize("action", [0, 1])
def test_truncated_only_at_the_end_of_the_lifetime(action):
    env = ForagingAEnv(scenario_from_dict(SHORT))
    obs, steps = _drain(env, 21, action)
    *alive, last = steps
    for terminated, truncated, info in alive:
        assert not terminated and not truncated
        assert info["tick"] < 200
    terminated, truncated, info = last
    assert truncated and not terminated
    assert info["tick"] == 200
    assert info["battery"] > 0.0
    assert info["duration_s"] == info["ticks"] / 2
    with pytest.raises(RuntimeError):
        env.step(action)
    env.reset(seed=21)  # a reset starts over
    _, _, terminated, truncated, info = env.step(action)
    assert not terminated and not truncated and info["tick"] > 0


def test_default_lifetime_truncates_at_43200():
    # 43,200 WAIT ticks cost 21,600 units: a 50,000-unit battery outlives the default lifetime
    env = ForagingAEnv(scenario_from_dict({"extends": "a", "battery": {"capacity_units": 50_000.0, "initial_fraction": 1.0}}))
    assert env.cfg.time.lifetime_ticks == 43_200
    env.reset(seed=0)
    terminated = truncated = False
    n = 0
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(1)  # WAIT: at most 20 ticks, 0.5 per tick
        n += 1
        assert truncated == (info["tick"] >= 43_200)
    assert truncated and not terminated
    assert info["tick"] == 43_200
    assert n >= 43_200 // 20


def test_invalid_actions_and_step_before_reset():
    env = ForagingAEnv()
    with pytest.raises(RuntimeError):
        env.step(0)
    env.reset(seed=0)
    for bad in (3, -1):
        with pytest.raises(ValueError):
            env.step(bad)
