"""The vector environments (envs/vector.py, sim/vector.py): N worlds in one compiled step are the N
single envs with the same seeds, bit for bit, and Gymnasium's SyncVectorEnv of them across autoresets."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import baldwin  # noqa: F401
from baldwin.config import scenario_from_dict

IDS = {"a": "baldwin/ForagingA-v0", "b": "baldwin/ColorsB-v0"}
SHORT = {"a": {"extends": "a", "time": {"lifetime_ticks": 2000, "phase_ticks": 500}},
         "b": {"extends": "b", "time": {"lifetime_ticks": 1500, "phase_ticks": 500}}}
N, SEED = 6, 40


@pytest.mark.parametrize("kind", ["a", "b"])
def test_vector_env_equals_single_envs(kind):
    cfg = scenario_from_dict(SHORT[kind])
    venv = gym.make_vec(IDS[kind], num_envs=N, vectorization_mode="vector_entry_point", scenario=cfg)
    singles = [gym.make(IDS[kind], scenario=cfg).unwrapped for _ in range(N)]
    obs, _ = venv.reset(seed=SEED)
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(obs[i], env.reset(seed=SEED + i)[0])
    venv.action_space.seed(3)
    alive = np.ones(N, bool)
    ended = {"terminated": 0, "truncated": 0}
    while alive.any():
        actions = venv.action_space.sample()
        obs, rewards, terminated, truncated, info = venv.step(actions)
        for i in np.flatnonzero(alive):
            o, r, te, tr, single_info = singles[i].step(actions[i])
            np.testing.assert_array_equal(obs[i], o)
            assert (rewards[i], terminated[i], truncated[i]) == (r, te, tr)
            assert info["duration_s"][i] == single_info["duration_s"]
            if te or tr:
                assert info["_fitness"][i] and info["fitness"][i] == single_info["fitness"]
                assert info["survived"][i] == single_info["survived"]
                ended["terminated" if te else "truncated"] += 1
                alive[i] = False
    assert ended["truncated"] > 0  # lives that reach the end of the short lifetime, and
    # the next step resets an ended world (next-step autoreset): zero reward, not done
    last = terminated | truncated
    obs, rewards, terminated, truncated, _ = venv.step(venv.action_space.sample())
    assert not (terminated | truncated)[last].any() and (rewards[last] == 0).all()
    np.testing.assert_array_equal(obs[last][:, 0], 1.0)


def test_vector_env_refuses_bad_arguments():
    with pytest.raises(ValueError, match="num_envs"):
        gym.make_vec(IDS["a"], num_envs=0, vectorization_mode="vector_entry_point")
    venv = gym.make_vec(IDS["a"], num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros(2, dtype=np.int64))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="actions"):
        venv.step(np.array([0, 5]))
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=[1, 2, 3])
    for bad in (1.5, "7", True):
        with pytest.raises(ValueError, match="seed"):
            venv.reset(seed=bad)


def test_vector_env_is_deterministic_and_renders():
    runs = []
    for _ in range(2):
        venv = gym.make_vec(IDS["b"], num_envs=3, vectorization_mode="vector_entry_point", render_mode="rgb_array")
        venv.reset(seed=9)
        actions = np.array([[1, 0], [0, 1], [1, 2]])
        runs.append([venv.step(actions)[0] for _ in range(20)])
        frames = venv.render()
        assert len(frames) == 3 and all(f.dtype == np.uint8 and f.shape == frames[0].shape for f in frames)
        assert not np.array_equal(frames[0], frames[1])  # each world its own frame (other arenas, poses)
    np.testing.assert_array_equal(runs[0], runs[1])


def _vector_and_sync(kind, n, mode, wrappers=(), **kwargs):
    vector_kwargs = {"autoreset_mode": mode}
    return [gym.make_vec(IDS[kind], num_envs=n, vectorization_mode=way, vector_kwargs=vector_kwargs,
                         wrappers=list(wrappers), **kwargs) for way in ("vector_entry_point", "sync")]


@pytest.mark.parametrize("kind, mode, wrapped", [("a", "NextStep", False), ("b", "NextStep", False), ("a", "SameStep", True),
                                                 ("b", "SameStep", True), ("b", "NextStep", True)])
def test_vector_entry_point_is_sync_vector_env_across_autoresets(kind, mode, wrapped):
    """Each world's later lives come from its own generator, as each single env's do: the same episodes
    as SyncVectorEnv through many autoresets, in both autoreset modes and in the wrappers' vector forms."""
    from gymnasium.vector import AutoresetMode

    from baldwin.envs.wrappers import FlattenAction, PhaseObservation

    wrappers = ([PhaseObservation] + ([FlattenAction] if kind == "b" else [])) if wrapped else []
    mode = AutoresetMode(mode)
    native, sync = _vector_and_sync(kind, 3, mode, wrappers, phase_ticks=300)
    assert native.observation_space == sync.observation_space and native.action_space == sync.action_space
    assert native.metadata["autoreset_mode"] == mode
    np.testing.assert_array_equal(native.reset(seed=7)[0], sync.reset(seed=7)[0])
    sync.action_space.seed(0)
    ended = 0
    for step in range(600):
        actions = sync.action_space.sample()
        (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) = native.step(actions), sync.step(actions)
        for x, y in ((o1, o2), (r1, r2), (te1, te2), (tr1, tr2)):
            np.testing.assert_array_equal(x, y, err_msg=f"step {step}")
        ended += int((te1 | tr1).sum())
        if mode == AutoresetMode.SAME_STEP:
            assert ("final_obs" in i1) == ("final_obs" in i2)
            if "final_obs" in i2:
                np.testing.assert_array_equal(i1["_final_obs"], i2["_final_obs"])
                for i in np.flatnonzero(i2["_final_obs"]):
                    np.testing.assert_array_equal(i1["final_obs"][i], i2["final_obs"][i])
                    assert i1["final_info"]["fitness"][i] == i2["final_info"]["fitness"][i]
    assert ended >= 2  # through autoresets


def test_vector_env_calls_the_single_env_world_by_world_and_refuses_what_it_lacks():
    from baldwin.envs.wrappers import DurationDiscount, PhaseObservation

    venv = gym.make_vec(IDS["b"], num_envs=2, vectorization_mode="vector_entry_point", render_mode="rgb_array",
                        wrappers=[PhaseObservation])  # which passes them on
    assert [cfg.scenario for cfg in venv.get_attr("cfg")] == ["b", "b"]
    venv.reset(seed=1)
    frames = venv.call("render")
    assert len(frames) == 2 and not np.array_equal(*frames)  # each world its own arena
    assert venv.call("render_mode") == ("rgb_array", "rgb_array")
    with pytest.raises(ValueError, match="own step"):
        venv.call("step", [0, 0])
    with pytest.raises(ValueError, match="autoreset_mode"):
        gym.make_vec(IDS["a"], vectorization_mode="vector_entry_point", vector_kwargs={"autoreset_mode": "Disabled"})
    with pytest.raises(ValueError, match="autoreset_mode' only"):
        gym.make_vec(IDS["a"], vectorization_mode="vector_entry_point", vector_kwargs={"copy": False})
    with pytest.raises(ValueError, match="vectorization_mode='sync'"):
        gym.make_vec(IDS["a"], vectorization_mode="vector_entry_point", wrappers=[DurationDiscount])


def test_gymnasiums_own_make_vec_refuses_what_baldwin_lets_it_take_for_its_ids():
    from baldwin.envs.wrappers import PhaseObservation

    original = gym.make_vec.baldwin_wrapped  # Gymnasium's, which `import baldwin` wraps for its two ids
    with pytest.raises(gym.error.Error, match="vector_kwargs"):
        original(IDS["a"], 2, "vector_entry_point", {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP})
    with pytest.raises(gym.error.Error, match="wrappers"):
        original(IDS["a"], 2, "vector_entry_point", None, [PhaseObservation])
