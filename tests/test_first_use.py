"""The environments answer from their first call: their kernels' source run by the interpreter
(sim/interpreted.py) lives the compiled kernels' lives bit for bit, an env that switches to the
compiled kernels mid-life goes on exactly as one compiled throughout, a cold first use compiles
nothing in the caller's process (a helper does), and where no helper can compile, the env says so."""

from __future__ import annotations

import json
import multiprocessing
import os
import subprocess
import sys

import numpy as np
import pytest

import baldwin  # noqa: F401
from baldwin import rng
from baldwin.config import load_scenario
from baldwin.envs import first_use
from baldwin.envs.colors_b import ColorsBEnv
from baldwin.envs.foraging_a import ForagingAEnv
from baldwin.envs.vector import VECTOR_ENVS
from baldwin.sim import scenario_a, scenario_b
from baldwin.sim.interpreted import interpreted
from baldwin.simulate import compiled
from conftest import scenario_with

SHIPPED = ["a", "a_fault", "a_fault_phase", "a_irregular", "a_maze", "a_moving_obstacles", "a_noise", "a_obstacles",
           "b", "b_moving", "b_return"]


def short(task: str):
    """`task` with phases of 300 ticks: every phase of a life, in about a second."""
    return scenario_with(task, **{"time.phase_ticks": 300, "time.lifetime_ticks": 300 * len(load_scenario(task).time.phases)})


def live(cfg, start, step, seed=1000):
    """A life of random decisions: the world record after each."""
    a = cfg.scenario == "a"
    params = (scenario_a.params_a if a else scenario_b.params_b)(cfg)
    worlds = start(params, np.uint64(rng.stream_key(seed, rng.STREAM_ARENA)))
    draw, records = np.random.default_rng(seed), []
    while not worlds[0]["died"] and worlds[0]["tick"] < cfg.time.lifetime_ticks:
        if a:
            step(worlds, params, int(draw.integers(3)))
        else:
            step(worlds, params, int(draw.integers(2)), int(draw.integers(3)))
        records.append(worlds[0].copy())
    return records


def fields(record) -> list:
    return [np.asarray(record[name]).tobytes() for name in record.dtype.names]


@pytest.mark.parametrize("task", SHIPPED)
def test_the_interpreted_world_lives_the_compiled_life_bit_for_bit(task):
    cfg = short(task)
    kind = scenario_a if cfg.scenario == "a" else scenario_b
    start, step = (kind.start_world_a, kind.step_world_a) if kind is scenario_a else (kind.start_world_b, kind.step_world_b)
    lived, expected = live(cfg, interpreted(start), interpreted(step)), live(cfg, start, step)
    assert len(lived) == len(expected) > 10
    assert [fields(r) for r in lived] == [fields(r) for r in expected]


@pytest.fixture
def restore_functions():
    yield
    for functions in (first_use.WORLD_A, first_use.WORLD_B):
        functions._use(interpreted=False)


def episode(env, seed, steps, switch_at=None, functions=None):
    env.reset(seed=seed)
    env.action_space.seed(seed)
    out = []
    for t in range(steps):
        if t == switch_at:
            functions._use(interpreted=False)
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        out.append((np.asarray(obs).tobytes(), np.asarray(reward).tobytes(), np.asarray(terminated).tobytes()))
        if np.all(np.logical_or(terminated, truncated)):  # every world's life over (one for a single env)
            break
    return out


@pytest.mark.parametrize("scenario", ["a", "b"])
@pytest.mark.parametrize("vectorised", [False, True])
def test_an_env_that_switches_to_the_kernels_mid_life_goes_on_as_one_compiled_throughout(scenario, vectorised,
                                                                                         restore_functions):
    cfg = short(scenario)
    functions = first_use.WORLD_A if scenario == "a" else first_use.WORLD_B
    make = (lambda: VECTOR_ENVS[scenario](3, cfg)) if vectorised else (lambda: (ForagingAEnv if scenario == "a" else ColorsBEnv)(cfg))
    functions._use(interpreted=False)
    expected = episode(make(), 7, 200)
    functions._use(interpreted=True)
    switched = episode(make(), 7, 200, switch_at=80, functions=functions)
    assert len(switched) == len(expected) > 80 and switched == expected


COLD = """
import json, sys
import gymnasium as gym
import baldwin
from baldwin.envs import first_use
from baldwin.simulate import compiled
env = gym.make(sys.argv[1])
env.reset(seed=1000)
env.step(env.action_space.sample())
functions = first_use.WORLD_A if "Foraging" in sys.argv[1] else first_use.WORLD_B
print(json.dumps({"compiled_here": sum(len(k.overloads) for k in functions._kernels.values()),
                  "interpreted": functions._ready is False, "helpers": len(compiled._helpers)}))
"""


@pytest.mark.parametrize("env_id", ["baldwin/ForagingA-v0", "baldwin/ColorsB-v0"])
def test_a_cold_first_use_compiles_nothing_in_the_callers_process(env_id, tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "empty-cache")}
    done = subprocess.run([sys.executable, "-c", COLD, env_id], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads(done.stdout) == {"compiled_here": 0, "interpreted": True, "helpers": 1}
    assert "compiling" not in done.stderr


def test_the_env_switches_once_the_helper_reports_its_kernels(monkeypatch, restore_functions):
    functions = first_use.WORLD_B
    ForagingAEnv(), ColorsBEnv()  # cached (or compiled) here
    reports, sender = multiprocessing.Pipe(duplex=False)
    names = {compiled.kernel_name(k) for k in functions._kernels.values()}
    monkeypatch.setattr(compiled, "_helpers", [compiled.Helper(reports, set(names))])
    monkeypatch.setattr(functions, "_ready", False)
    functions._use(interpreted=True)
    env = ColorsBEnv()
    env.reset(seed=3)
    for name in sorted(names)[:-1]:
        sender.send(name)
    env.step(env.action_space.sample())
    assert functions._ready is False and functions.step is not scenario_b.step_world_b
    sender.send(sorted(names)[-1])
    env.step(env.action_space.sample())
    assert functions._ready is True and functions.step is scenario_b.step_world_b


def test_with_no_helper_the_env_compiles_here_and_says_so(monkeypatch, capsys, restore_functions):
    functions = first_use.WORLD_A
    ForagingAEnv()
    monkeypatch.setattr(functions, "_ready", None)
    monkeypatch.setattr(compiled, "kernel_ready", lambda kernel: False)  # as with an empty cache
    monkeypatch.setattr(first_use, "compile_ahead", lambda jobs: False)  # one core: no helper
    ForagingAEnv()
    said = capsys.readouterr().err.strip().splitlines()
    assert len(said) == 1 and said[0].startswith("baldwin: compiling the kernels of baldwin/ForagingA-v0 once (about")
    assert functions._ready is True and functions.step is scenario_a.step_world_a


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_the_helpers_warm_up_compiles_exactly_what_the_envs_call(scenario, restore_functions):
    functions = first_use.WORLD_A if scenario == "a" else first_use.WORLD_B
    functions._warm()  # what the helper runs
    before = {name: len(k.overloads) for name, k in functions._kernels.items()}
    cfg = short(scenario)
    for env in ((ForagingAEnv if scenario == "a" else ColorsBEnv)(cfg), VECTOR_ENVS[scenario](2, cfg)):
        episode(env, 5, 400)  # past a life's end: the vector env resets the world that ended
    assert {name: len(k.overloads) for name, k in functions._kernels.items()} == before
    assert all(before.values())
