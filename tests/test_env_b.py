"""The Gymnasium environment `baldwin/ColorsB-v0` (envs/colors_b.py)."""

from __future__ import annotations

import math

import gymnasium as gym
import numba
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import baldwin  # noqa: F401  (registers the environment)
from baldwin.config import COLOURS, load_scenario, scenario_from_dict
from baldwin.envs.colors_b import ColorsBEnv
from baldwin.sim.scenario_b import sense

SCALE = load_scenario("b").reward.energy_scale_units  # [B-reward]
SHORT = {
    "extends": "b",
    "time": {"lifetime_ticks": 300, "phase_ticks": 100, "phases": ["TYPE1", "TYPE2", "TYPE3"]},
}
SEARCH, CAPTURE = 0, 1
YELLOW, RED, GREEN = 0, 1, 2


@numba.njit
def _resense(worlds, params):
    worlds[0].bots_changed = True
    sense(worlds[0], params[0], params[0])


def test_env_is_registered_and_passes_the_checker():
    assert "baldwin/ColorsB-v0" in gym.registry
    env = gym.make("baldwin/ColorsB-v0")
    assert isinstance(env.unwrapped, ColorsBEnv)
    check_env(env.unwrapped, skip_render_check=True)


def test_checker_passes_on_a_short_config_too():
    env = gym.make("baldwin/ColorsB-v0", scenario=scenario_from_dict(SHORT))
    assert env.unwrapped.cfg.time.lifetime_ticks == 300
    check_env(env.unwrapped, skip_render_check=True)


def test_spaces_and_first_observation():
    env = ColorsBEnv()
    assert env.action_space == gym.spaces.MultiDiscrete([2, 3])
    assert env.observation_space.shape == (5,)
    assert env.observation_space.dtype == np.float64
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert obs[0] == 1.0 and obs[1] == 0.0  # bias, no reward yet
    assert np.all((obs[2:] >= 0.0) & (obs[2:] <= 1.0))
    # the colour readings are 1 - d / 3 of the world's nearest ColorBot of each colour in view
    d2 = env._worlds[0]["colour_d2"]
    expected = [0.0 if math.isinf(v) else 1.0 - math.sqrt(v) / 3.0 for v in d2]
    np.testing.assert_allclose(obs[2:], expected, rtol=0, atol=1e-15)
    assert info["tick"] == 0 and info["ticks"] == 0 and info["duration_s"] == 0.0
    assert info["battery"] == 100.0
    assert (info["phase"], info["env"], info["rewarded_colour"]) == (0, "TYPE1", "YELLOW")
    assert info["captured"] is None and info["correct"] is None and info["penalty"] is False


def _rollout(env, seed, actions):
    out = [env.reset(seed=seed)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return out


def test_same_seed_same_actions_same_trajectory():
    actions = np.random.default_rng(7).integers(0, [2, 3], size=(300, 2)).tolist()
    a = _rollout(gym.make("baldwin/ColorsB-v0").unwrapped, 1234, actions)
    b = _rollout(ColorsBEnv(), 1234, actions)
    assert len(a) == len(b) > 50
    np.testing.assert_array_equal(a[0][0], b[0][0])
    assert a[0][1] == b[0][1]
    for sa, sb in zip(a[1:], b[1:]):
        np.testing.assert_array_equal(sa[0], sb[0])
        assert sa[1:] == sb[1:]  # reward, terminated, truncated, info: exactly equal
    # reset restarts the same episode on the same environment object
    env = ColorsBEnv()
    first = _rollout(env, 99, actions)
    second = _rollout(env, 99, actions)
    assert len(first) == len(second)
    for sa, sb in zip(first[1:], second[1:]):
        np.testing.assert_array_equal(sa[0], sb[0])
        assert sa[1:] == sb[1:]
    # another seed gives another arena
    c = _rollout(ColorsBEnv(), 4321, actions[:50])
    assert not np.array_equal(a[0][0], c[0][0]) or any(
        not np.array_equal(x[0], y[0]) for x, y in zip(a[1:51], c[1:]))


def test_reward_is_the_decision_energy_over_the_scale_and_feeds_the_average():
    """reward.mode "outcome": the decision's energy terms / the reward scale, which is the battery change unless a
    capture met the clamp at capacity."""
    env = ColorsBEnv()
    obs, info = env.reset(seed=5)
    battery, tick, average = info["battery"], info["tick"], 0.0
    rng = np.random.default_rng(5)
    kinds = set()
    for _ in range(400):
        action = [int(rng.random() < 0.7), int(rng.integers(0, 3))]
        obs, reward, terminated, truncated, info = env.step(action)
        if terminated:  # the battery stops at 0
            assert reward <= (info["battery"] - battery) / SCALE
        elif battery + SCALE * reward < 100.0 - 1e-9:  # the clamp at capacity did not act
            assert reward == pytest.approx((info["battery"] - battery) / SCALE, abs=1e-12)
        else:
            kinds.add("clamped")
            assert reward > (info["battery"] - battery) / SCALE
        average += 0.1 * (reward - average)
        assert obs[1] == pytest.approx(average, abs=1e-15)
        assert env.observation_space.contains(obs)
        assert info["duration_s"] == info["ticks"] / 2
        assert info["tick"] == tick + info["ticks"] and info["ticks"] >= 1
        if action[0] == SEARCH:
            assert info["ticks"] <= 72 and not info["penalty"] and info["captured"] is None
        else:
            assert info["ticks"] <= 120
        if info["penalty"]:
            kinds.add("penalty")
            assert action[0] == CAPTURE and info["ticks"] == 1 and info["captured"] is None
            assert reward == pytest.approx(-0.4 / SCALE, abs=1e-12)
        if info["captured"] is not None:
            kinds.add("capture")
            assert info["captured"] == COLOURS[action[1]]
            assert info["correct"] == (info["captured"] == info["rewarded_colour"] == "YELLOW")
        else:
            assert info["correct"] is None
        battery, tick = info["battery"], info["tick"]
        if terminated or truncated:
            break
    assert {"penalty", "capture"} <= kinds


def _drain(env, seed, policy):
    obs, info = env.reset(seed=seed)
    steps = []
    i = 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(i, obs))
        steps.append((terminated, truncated, info))
        i += 1
        if terminated or truncated:
            return obs, steps


@pytest.mark.parametrize("action", [[SEARCH, RED], [CAPTURE, GREEN], [CAPTURE, YELLOW]])
def test_terminated_only_when_the_battery_is_empty(action):
    cfg = scenario_from_dict({**SHORT, "time": {**SHORT["time"], "lifetime_ticks": 3000, "phases": ["TYPE1", "TYPE2", "TYPE3"] * 10},
                              "battery": {"initial_fraction": 0.01}})
    assert cfg.battery.capacity_units * cfg.battery.initial_fraction == 1.0
    obs, steps = _drain(ColorsBEnv(cfg), 8, lambda i, obs: action)
    *alive, last = steps
    for terminated, truncated, info in alive:
        assert not terminated and not truncated
        assert info["battery"] > 0.0
    terminated, truncated, info = last
    assert terminated and not truncated
    assert info["battery"] == 0.0
    assert info["tick"] < 3000
    if action[0] == SEARCH:
        assert len(steps) == 2  # 1.0 -> 0.5 -> 0.0: the second SEARCH empties the battery


def test_terminated_with_a_toml_path(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text('extends = "b"\n\n[battery]\ninitial_fraction = 0.004\n', encoding="utf-8")
    env = gym.make("baldwin/ColorsB-v0", scenario=str(path)).unwrapped
    assert env.cfg.battery.initial_fraction == 0.004
    obs, steps = _drain(env, 2, lambda i, obs: [CAPTURE, YELLOW] if obs[2] == 0.0 else [CAPTURE, RED])
    # 0.4 units, a 0.05 penalty per step (or driving to a ColorBot): dead within a few steps
    assert len(steps) <= 9  # 0.4 / 0.05 = 8 penalties, one more as 0.4 - 8 x 0.05 rounds above 0
    terminated, truncated, info = steps[-1]
    assert terminated and not truncated and info["battery"] == 0.0
    with pytest.raises(RuntimeError):
        env.step([0, 0])


@pytest.mark.parametrize("action", [[CAPTURE, YELLOW], [CAPTURE, RED], "mixed"])
def test_truncated_only_at_the_time_limit(action):
    # penalties small enough that 300 penalised CAPTUREs leave the battery positive
    env = ColorsBEnv(scenario_from_dict({**SHORT, "actions": {"capture_penalty_units": 0.05}}))
    rng = np.random.default_rng(21)

    def policy(i, obs):
        if action == "mixed":
            return [int(rng.random() < 0.8), int(rng.integers(0, 3))]
        return action

    obs, steps = _drain(env, 21, policy)
    *alive, last = steps
    for terminated, truncated, info in alive:
        assert not terminated and not truncated
        assert info["tick"] < 300
        assert info["phase"] == info["tick"] // 100
        assert info["rewarded_colour"] == ["YELLOW", "RED", "GREEN"][info["tick"] // 100]
        assert info["env"] == ["TYPE1", "TYPE2", "TYPE3"][info["tick"] // 100]
    terminated, truncated, info = last
    assert truncated and not terminated
    assert info["tick"] == 300
    assert info["battery"] > 0.0
    assert info["duration_s"] == info["ticks"] / 2
    assert (info["phase"], info["rewarded_colour"]) == (2, "GREEN")
    with pytest.raises(RuntimeError):
        env.step([0, 0])
    env.reset(seed=21)  # a reset starts over
    _, _, terminated, truncated, info = env.step([CAPTURE, RED])
    assert not terminated and not truncated and info["tick"] > 0


def _place_next_to(env, k, battery=50.0):
    """Robot at rest 0.2 m from ColorBot k, facing it (inside the 0.25 m capture radius)."""
    w = env._worlds[0]
    bx, by = float(w["bot_x"][k]), float(w["bot_y"][k])
    w["x"], w["y"] = bx * (1 - 0.2 / math.hypot(bx, by)), by * (1 - 0.2 / math.hypot(bx, by))
    w["heading"] = math.atan2(by - w["y"], bx - w["x"])
    w["trig_stale"] = True
    w["prev_vx"] = w["prev_vy"] = w["prev_w"] = 0.0
    w["battery"] = battery
    _resense(env._worlds, env._params)
    assert w["nearest"] == k


@pytest.mark.parametrize("tick, colour, correct", [(50, YELLOW, True), (50, RED, False), (150, RED, True),
                                                   (150, GREEN, False), (250, GREEN, True), (250, YELLOW, False)])
def test_info_of_a_capture(tick, colour, correct):
    env = ColorsBEnv(scenario_from_dict(SHORT))
    env.reset(seed=3)
    w = env._worlds[0]
    w["tick"] = tick
    w["phase"] = tick // 100
    w["env"] = tick // 100
    w["next_phase_tick"] = (tick // 100 + 1) * 100
    _place_next_to(env, colour)  # ColorBot k of the layout has colour k % 3
    obs, reward, terminated, truncated, info = env.step([CAPTURE, colour])
    assert info["ticks"] == 1 and info["tick"] == tick + 1
    assert info["captured"] == COLOURS[colour]
    assert info["correct"] is correct
    assert info["penalty"] is False
    assert reward == pytest.approx((3.0 if correct else -0.4) / SCALE, abs=1e-12)
    assert info["battery"] == pytest.approx(53.0 if correct else 49.6, abs=1e-12)
    # a CAPTURE aimed at a colour not in view: a penalty
    env.reset(seed=3)
    _place_next_to(env, colour)
    other = (colour + 1) % 3
    assert env._worlds[0]["colour_d2"][other] == math.inf
    obs, reward, terminated, truncated, info = env.step([CAPTURE, other])
    assert info["penalty"] is True and info["captured"] is None and info["correct"] is None
    assert reward == pytest.approx(-0.4 / SCALE, abs=1e-12)


def test_info_correct_of_a_capture_on_the_last_tick_of_a_phase():
    """A YELLOW capture on tick 99, the last tick of TYPE1: the kernel pays +3 (correct), the step
    ends at tick 100 in TYPE2, and info['correct'] should still say True."""
    env = ColorsBEnv(scenario_from_dict(SHORT))
    env.reset(seed=3)
    env._worlds[0]["tick"] = 99
    _place_next_to(env, YELLOW)
    obs, reward, terminated, truncated, info = env.step([CAPTURE, YELLOW])
    assert info["tick"] == 100 and info["captured"] == "YELLOW"
    assert reward == pytest.approx(3.0 / SCALE, abs=1e-12)  # +3 units: the kernel counted it correct
    assert info["correct"] is True


@pytest.mark.parametrize("bad", [[2, 0], [0, 3], [-1, 0], [0, -1], [0, 1, 2], [1], 1, [[0, 1]]])
def test_invalid_actions_raise_value_error(bad):
    env = ColorsBEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(bad)
    env.step([0, 0])  # still usable


def test_non_integer_action_raises_value_error():
    env = ColorsBEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step([0.5, 1.7])


def test_step_before_reset_and_wrong_scenario():
    env = ColorsBEnv()
    with pytest.raises(RuntimeError):
        env.step([0, 0])
    with pytest.raises(ValueError):
        ColorsBEnv("a")
