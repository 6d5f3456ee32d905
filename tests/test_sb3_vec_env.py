"""The Stable-Baselines3 VecEnv on the vector envs (envs/sb3.py) is the DummyVecEnv of single envs it
replaces, bit for bit: the same steps through many life ends, the same training seeds, the same
PPO model after training; and without SB3 it refuses as envs.ppo does. Skipped without SB3."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from baldwin.config import scenario_from_dict
from baldwin.errors import BaldwinError

# lives of 120-150 s of simulated time on a low battery, so that a few hundred random decisions end
# many of them, about as many by an empty battery (terminated) as at the lifetime (truncated)
SHORT = {"a": {"extends": "a", "time": {"lifetime_ticks": 240, "phase_ticks": 60}, "battery": {"initial_fraction": 0.004}},
         "b": {"extends": "b", "time": {"lifetime_ticks": 300, "phase_ticks": 100}, "battery": {"initial_fraction": 0.15}}}
N = 4


def both(kind, gamma_per_s, later_seeds, seed=7, wrappers=()):
    from baldwin.envs.sb3 import NativeVecEnv, dummy_vec_env

    cfg = scenario_from_dict(SHORT[kind])
    envs = (dummy_vec_env(cfg, N, gamma_per_s, later_seeds, wrappers),
            NativeVecEnv(cfg, N, gamma_per_s, later_seeds, wrappers=wrappers))
    for env in envs:
        env.seed(seed)  # as SB3 does when a model is made: env i's first life on seed + i
    return envs


def assert_same_step(kind, step, dummy, native):
    (o1, r1, d1, i1), (o2, r2, d2, i2) = dummy, native
    for a, b in ((o1, o2), (r1, r2), (d1, d2)):
        assert a.dtype == b.dtype and a.shape == b.shape, step
        np.testing.assert_array_equal(a, b, err_msg=f"{kind} step {step}")
    for i, (x, y) in enumerate(zip(i1, i2)):
        keys = ["duration_s", "ticks", "TimeLimit.truncated"] + (["discount"] if "discount" in x else [])
        if d1[i]:
            keys += ["survived", "fitness", "mean_energy"]
            np.testing.assert_array_equal(x["terminal_observation"], y["terminal_observation"])
            assert x["terminal_observation"].dtype == y["terminal_observation"].dtype
        assert ("terminal_observation" in y) == bool(d1[i]) and ("discount" in y) == ("discount" in x)
        assert {k: x[k] for k in keys} == {k: y[k] for k in keys}, (kind, step, i)


@pytest.mark.parametrize("kind, gamma_per_s, later_seeds, wrapped", [
    ("a", None, 1_030_000, False), ("a", 0.99, 1_030_000, False), ("b", 0.9, 1_030_000, False), ("b", None, None, False),
    ("a", 0.99, None, False), ("a", None, 1_030_000, True), ("b", None, 1_030_000, True)])
def test_native_vec_env_steps_as_the_dummy_vec_env(kind, gamma_per_s, later_seeds, wrapped):
    """`wrapped`: in PhaseObservation, and in B FlattenAction too (the native env in their vector forms)."""
    pytest.importorskip("stable_baselines3")
    from baldwin.envs.wrappers import FlattenAction, PhaseObservation

    wrappers = ([PhaseObservation] + ([FlattenAction] if kind == "b" else [])) if wrapped else []
    dummy, native = both(kind, gamma_per_s, later_seeds, wrappers=wrappers)
    assert dummy.observation_space == native.observation_space and dummy.action_space == native.action_space
    np.testing.assert_array_equal(dummy.reset(), native.reset())
    rng = np.random.default_rng(5)
    ends = {"truncated": 0, "terminated": 0}
    for step in range(900):
        if step == 450:  # a reset in mid-life takes each env's next seed, as TrainingSeeds does
            np.testing.assert_array_equal(dummy.reset(), native.reset())
        if kind == "a" or FlattenAction in wrappers:
            actions = rng.integers(0, native.action_space.n, N)
        else:
            actions = np.stack([rng.integers(0, 2, N), rng.integers(0, 3, N)], 1)
        dummy_step, native_step = dummy.step(actions), native.step(actions)
        assert_same_step(kind, step, dummy_step, native_step)
        for done, info in zip(native_step[2], native_step[3]):
            if done:
                ends["truncated" if info["TimeLimit.truncated"] else "terminated"] += 1
    assert min(ends.values()) >= N, ends  # through many lives, ended both ways


def test_training_seeds_are_trainingseeds():
    """Env i's first life on seed + i, its later ones on later_seeds + i + k * n_envs."""
    pytest.importorskip("stable_baselines3")
    from baldwin.envs.sb3 import NativeVecEnv
    from baldwin.envs.vector import ForagingAVectorEnv

    cfg = scenario_from_dict(SHORT["a"])
    native = NativeVecEnv(cfg, N, later_seeds=1_000_000)
    native.seed(3)
    lives = [native.reset(), native.reset(), native.reset()]
    reference = ForagingAVectorEnv(N, cfg)
    for obs, seed in zip(lives, (3, 1_000_000, 1_000_000 + N)):
        np.testing.assert_array_equal(obs, reference.reset(seed=seed)[0])


def test_native_vec_env_refuses_and_renders():
    pytest.importorskip("stable_baselines3")
    from baldwin.envs.sb3 import NativeVecEnv
    from baldwin.envs.wrappers import DurationDiscount, TrainingSeeds

    with pytest.raises(ValueError, match="gamma"):
        NativeVecEnv("a", 2, gamma_per_s=1.5)
    native = NativeVecEnv(scenario_from_dict(SHORT["b"]), 3, 0.99, render_mode="rgb_array")
    native.seed(1)
    native.reset()
    assert native.env_is_wrapped(DurationDiscount) == [True] * 3 and native.env_is_wrapped(TrainingSeeds) == [False] * 3
    assert native.get_attr("cfg", indices=[0])[0].scenario == "b"
    frames = native.env_method("render")
    assert frames[0].dtype == np.uint8 and not np.array_equal(frames[0], frames[1])  # each world its own arena
    assert native.render().shape[0] == 2 * frames[0].shape[0]  # 3 frames tiled 2 x 2
    with pytest.raises(ValueError, match="step"):
        native.env_method("step", [0, 0])
    native.set_options({"x": 1})
    with pytest.raises(ValueError, match="options"):
        native.reset()
    for bad in (3, -1, [0, 5], 1.5):
        with pytest.raises(ValueError, match=r"indices \(worlds 0-2\) must be an integer in \[0, 2\]"):
            native.get_attr("cfg", indices=bad)
    assert len(native.env_method("render", indices=np.int64(2))) == 1
    with pytest.raises(ValueError, match="NativeVecEnv takes the wrappers"):
        NativeVecEnv("a", 2, wrappers=[DurationDiscount])
    scheduled = NativeVecEnv("b", 2, phases=["TYPE2", "TYPE1"], phase_ticks=np.int64(50))
    assert (scheduled.cfg.time.phases, scheduled.cfg.time.lifetime_ticks) == (["TYPE2", "TYPE1"], 100)


@pytest.mark.parametrize("kind, gamma_per_s, agent", [("a", 0.99, "ppo"), ("b", None, "ppo"), ("b", None, "dqn")])
def test_an_agent_trains_the_same_model_on_both(kind, gamma_per_s, agent):
    """The same seed, the same steps: PPO's rollouts and updates, hence every parameter, are identical;
    so are DQN's on B through FlattenAction and PhaseObservation (envs.agents trains it so)."""
    pytest.importorskip("stable_baselines3")
    import torch
    from stable_baselines3 import DQN, PPO

    from baldwin.envs.ppo import _duration_classes
    from baldwin.envs.wrappers import FlattenAction, PhaseObservation

    params = []
    wrappers = [PhaseObservation, FlattenAction] if agent == "dqn" else []
    for env in both(kind, gamma_per_s, 1_000_000, seed=0, wrappers=wrappers):
        if agent == "dqn":
            model = DQN("MlpPolicy", env, learning_starts=64, seed=0, device="cpu")
        else:
            algorithm = _duration_classes() if gamma_per_s is not None else PPO
            model = algorithm("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=2, seed=0, device="cpu")
        model.learn(total_timesteps=3 * 64 * N)  # 192 decisions an env: past several ends of life
        params.append([p.detach().clone() for p in model.policy.parameters()])
    assert all(torch.equal(a, b) for a, b in zip(*params))


def test_training_env_is_the_native_vec_env():
    pytest.importorskip("stable_baselines3")
    from baldwin.envs.ppo import training_env
    from baldwin.envs.sb3 import NativeVecEnv
    from baldwin.envs.vector import ForagingAVectorEnv

    cfg = scenario_from_dict(SHORT["a"])
    env = training_env(cfg, 2, 0.99, seed=1)
    assert isinstance(env, NativeVecEnv) and env.gamma_per_s == 0.99
    env.reset()  # unseeded: the first of the later lives, 1,000,000 + 10,000 * seed + i
    np.testing.assert_array_equal(env.reset(), ForagingAVectorEnv(2, cfg).reset(seed=1_010_002)[0])


def test_without_sb3_it_refuses_as_ppo_does(monkeypatch):
    """The module's import fails with require_sb3()'s message when Stable-Baselines3 is absent."""
    from baldwin.envs.ppo import require_sb3

    for name in [m for m in sys.modules if m == "stable_baselines3" or m.startswith("stable_baselines3.")] + ["stable_baselines3"]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.delitem(sys.modules, "baldwin.envs.sb3", raising=False)
    with pytest.raises(BaldwinError) as expected:
        require_sb3()
    with pytest.raises(BaldwinError) as refused:
        import baldwin.envs.sb3  # noqa: F401
    assert str(refused.value) == str(expected.value)
