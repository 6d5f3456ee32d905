"""What an RL researcher passes to `gym.make` and wraps the envs in: schedule kwargs, the flattened B
action, the phase oracle; every env and wrapper passes Gymnasium's `check_env`, and a bad argument is a
ValueError naming it."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import baldwin
from baldwin.config import load_scenario
from baldwin.envs.wrappers import DurationDiscount, FlattenAction, PhaseObservation, TrainingSeeds

gym.register_envs(baldwin)
IDS = {"a": "baldwin/ForagingA-v0", "b": "baldwin/ColorsB-v0"}


def _checked(env):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # check_env's warnings are failures here, but the one that a wrapper is one
        warnings.filterwarnings("ignore", message=".*is different from the unwrapped version")
        check_env(env, skip_render_check=True)
    return env


def _phases_seen(env, seed=3):
    _, info = env.reset(seed=seed)
    seen, done = [info["env"]], False
    while not done:
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        if info["env"] != seen[-1]:
            seen.append(info["env"])
        done = terminated or truncated
    return seen, info["tick"]


def test_schedule_kwargs_set_the_phases_and_their_length():
    env = gym.make(IDS["a"], phases=["ENV2", "ENV1"], phase_ticks=600)
    time = env.unwrapped.cfg.time
    assert (time.phases, time.phase_ticks, time.lifetime_ticks) == (["ENV2", "ENV1"], 600, 1200)
    env.action_space.seed(0)
    seen, ticks = _phases_seen(env)
    assert seen[0] == "ENV2" and (ticks <= 600 or seen == ["ENV2", "ENV1"])
    split = gym.make(IDS["b"], phases=["TYPE3", "TYPE1"]).unwrapped.cfg.time  # the lifetime split in two
    assert (split.phases, split.phase_ticks, split.lifetime_ticks) == (["TYPE3", "TYPE1"], 21_600, 43_200)
    longer = gym.make(IDS["b"], phase_ticks=600).unwrapped.cfg.time  # the same phases, shorter
    assert (longer.phases, longer.lifetime_ticks) == (load_scenario("b").time.phases, 1800)
    venv = gym.make_vec(IDS["a"], num_envs=2, vectorization_mode="vector_entry_point", phases=["ENV2"], phase_ticks=50)
    assert venv.unwrapped.cfg.time.lifetime_ticks == 50


@pytest.mark.parametrize("kwargs, message", [
    ({"phases": ["ENV3"]}, "unknown environment 'ENV3'"),
    ({"phases": "ENV2"}, "phases must be a list"),
    ({"phases": ["ENV1"] * 7}, "give phase_ticks"),
    ({"phase_ticks": 0}, "phase_ticks"),
    ({"scenario": "a_robots"}, "one lone learner"),
    ({"scenario": "no/such.toml"}, "no/such.toml: no such file"),
])
def test_bad_arguments_are_value_errors_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make(IDS["a"], **kwargs)


def test_a_config_of_the_other_kind_is_named_whole():
    with pytest.raises(ValueError, match=r"got Scenario B's ScenarioBConfig$"):
        gym.make(IDS["a"], scenario=load_scenario("b"))


@pytest.mark.parametrize("kind", ["a", "b"])
def test_the_envs_and_their_schedules_pass_check_env(kind):
    _checked(gym.make(IDS[kind]).unwrapped)
    _checked(gym.make(IDS[kind], phase_ticks=300).unwrapped)


WRAPPERS = {"DurationDiscount": lambda env: DurationDiscount(env, 0.9), "TrainingSeeds": lambda env: TrainingSeeds(env, 10**6, 4),
            "PhaseObservation": PhaseObservation, "FlattenAction": FlattenAction}


@pytest.mark.parametrize("kind, name", [(k, n) for k in IDS for n in WRAPPERS if not (k == "a" and n == "FlattenAction")])
def test_every_wrapper_passes_gymnasium_s_and_sb3_s_checkers(kind, name):
    _checked(WRAPPERS[name](gym.make(IDS[kind]).unwrapped))
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3.check_env(WRAPPERS[name](gym.make(IDS[kind]).unwrapped), warn=True)


@pytest.mark.parametrize("kind", IDS)
def test_training_seeds_start_over_at_a_seeded_reset(kind):
    """reset(seed=s) lives on s, and the next reset() is on `first` again: determined by the seeded reset."""
    env, fresh = TrainingSeeds(gym.make(IDS[kind]).unwrapped, 1_000_000, 4), gym.make(IDS[kind]).unwrapped
    lives = [env.reset(seed=5)[0], env.reset()[0], env.reset()[0], env.reset(seed=6)[0], env.reset()[0]]
    for obs, seed in zip(lives, (5, 1_000_000, 1_000_004, 6, 1_000_000)):
        np.testing.assert_array_equal(obs, fresh.reset(seed=seed)[0])
    for bad in ({"first": -1}, {"first": 2.5}, {"first": 0, "stride": 0}, {"first": 0, "stride": True}):
        with pytest.raises(ValueError, match="first|stride"):
            TrainingSeeds(gym.make(IDS[kind]).unwrapped, **bad)
    assert TrainingSeeds(gym.make(IDS[kind]).unwrapped, np.int64(7), np.int32(2)).next_seed == 7


def test_flattened_action_refuses_what_the_env_refuses():
    env = FlattenAction(gym.make(IDS["b"]).unwrapped)
    env.reset(seed=3)
    for bad in (2.5, np.float64(1.5), 1.0, "3", True, 6, -1, [1], np.array([2])):
        with pytest.raises(ValueError, match=r"action must be an integer in \[0, 5\]"):
            env.step(bad)
    for good in (np.int64(4), np.int32(0), np.array(5), 3):
        env.step(good)


def test_numpy_integers_are_integers_for_every_kwarg():
    env = gym.make(IDS["a"], phases=["ENV1", "ENV2"], phase_ticks=np.int32(300))
    assert env.unwrapped.cfg.time.lifetime_ticks == 600 and type(env.unwrapped.cfg.time.phase_ticks) is int
    assert gym.make(IDS["b"], phase_ticks=np.int64(100)).unwrapped.cfg.time.lifetime_ticks == 300
    venv = gym.make_vec(IDS["a"], num_envs=np.int64(2), vectorization_mode="vector_entry_point", phase_ticks=np.int64(50))
    assert venv.num_envs == 2 and venv.unwrapped.cfg.time.phase_ticks == 50
    assert DurationDiscount(gym.make(IDS["a"]), np.float32(0.5)).gamma == 0.5
    with pytest.raises(ValueError, match="gamma"):
        DurationDiscount(gym.make(IDS["a"]), True)


def test_flattened_b_action_is_head_and_colour_row_major():
    env = _checked(FlattenAction(gym.make(IDS["b"]).unwrapped))
    assert env.action_space == gym.spaces.Discrete(6)
    assert [env.action(k).tolist() for k in range(6)] == [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]]
    plain = gym.make(IDS["b"]).unwrapped
    flat, direct = env.reset(seed=5)[0], plain.reset(seed=5)[0]
    for k in (4, 0, 5, 3):
        flat, direct = env.step(k)[0], plain.step(np.array(divmod(k, 3)))[0]
        np.testing.assert_array_equal(flat, direct)
    with pytest.raises(TypeError, match="MultiDiscrete"):
        FlattenAction(gym.make(IDS["a"]))


@pytest.mark.parametrize("kind, names", [("a", ["ENV1", "ENV2"]), ("b", ["TYPE1", "TYPE2", "TYPE3"])])
def test_phase_oracle_appends_the_current_environment(kind, names):
    env = _checked(PhaseObservation(gym.make(IDS[kind], phase_ticks=40).unwrapped))
    obs, info = env.reset(seed=2)
    plain = gym.make(IDS[kind], phase_ticks=40).unwrapped
    base = plain.reset(seed=2)[0]
    envs_seen = set()
    for _ in range(60):
        assert obs[len(base):].tolist() == [float(n == info["env"]) for n in names]
        np.testing.assert_array_equal(obs[:len(base)], base)
        envs_seen.add(info["env"])
        action = env.action_space.sample()
        obs, _, terminated, truncated, info = env.step(action)
        base = plain.step(action)[0]
        if terminated or truncated:
            break
    assert len(envs_seen) > 1  # the one-hot followed a switch
