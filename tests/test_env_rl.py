"""The envs as an RL researcher uses them: registration by Gymnasium's convention, rgb_array frames,
the scenario as a `gym.make` kwarg, the end-of-episode info scored by the world's own rules."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import baldwin  # noqa: F401
from baldwin.config import load_scenario, scenario_from_dict
from baldwin.simulate import population_result

SHORT = {"a": {"extends": "a", "time": {"lifetime_ticks": 400, "phase_ticks": 100}},
         "b": {"extends": "b", "time": {"lifetime_ticks": 400, "phase_ticks": 100, "phases": ["TYPE1", "TYPE2", "TYPE3", "TYPE1"]}}}
IDS = {"a": "baldwin/ForagingA-v0", "b": "baldwin/ColorsB-v0"}


def _fresh(code: str) -> list[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()


def test_gymnasium_s_convention_registers_the_envs_in_a_fresh_interpreter():
    code = ("import sys, warnings; warnings.simplefilter('error'); import gymnasium as gym\n"
            "before = 'baldwin/ColorsB-v0' in gym.registry  # nothing runs at start-up\n"
            "gym.make('baldwin:baldwin/ColorsB-v0').reset(seed=3)  # the id names its module\n"
            "import baldwin; gym.register_envs(baldwin); baldwin.envs.register_envs()  # no re-registration warning\n"
            "print(before, gym.spec('baldwin/ForagingA-v0').vector_entry_point)")
    assert _fresh(code) == ["False", "baldwin.envs.vector:ForagingAVectorEnv"]


def test_no_installed_start_up_file_runs_code():
    """The only .pth files of the install are path lines (an editable install's); none imports code."""
    import site

    files = [f for d in site.getsitepackages() for f in Path(d).glob("*.pth") if "baldwin" in f.name]
    assert all(not line.startswith("import") for f in files for line in f.read_text().splitlines()), files


def test_importing_baldwin_leaves_gymnasium_unloaded_and_registers_once_it_loads():
    code = ("import sys\n"
            "import baldwin\n"
            "loaded = 'gymnasium' in sys.modules\n"
            "import gymnasium as gym\n"
            "print(loaded, 'baldwin/ColorsB-v0' in gym.registry)")
    assert _fresh(code) == ["False", "True"]


def test_importing_baldwin_twice_registers_once():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        baldwin.envs.register_envs()
        baldwin.envs.register_envs()


@pytest.mark.parametrize("kind", ["a", "b"])
def test_rgb_array_frames(kind):
    env = gym.make(IDS[kind], render_mode="rgb_array")
    assert "rgb_array" in env.metadata["render_modes"]
    env.reset(seed=5)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3 and first.std() > 0
    env.step(env.action_space.sample())
    assert env.render().shape == first.shape
    plain = gym.make(IDS[kind])
    plain.reset(seed=5)
    assert plain.render() is None  # no render mode: nothing drawn
    with pytest.raises(ValueError, match="render_mode"):
        type(env.unwrapped)(render_mode="ansi")


def test_frames_draw_the_worlds_walls_and_discs():
    from baldwin.envs.render import WALL

    def wall_pixels(scenario):
        env = gym.make(IDS["a"], scenario=scenario, render_mode="rgb_array")
        env.reset(seed=5)
        frame = env.render()
        return int(np.all(frame[8:-8, 8:-8] == WALL, axis=2).sum()), int(np.all(frame == (150, 150, 150), axis=2).sum())

    plain = wall_pixels(scenario_from_dict({"extends": "a"}))
    maze = wall_pixels(scenario_from_dict({"extends": "a", "obstacles": {"maze": {"cells_x": 4, "cells_y": 5}}}))
    disc = wall_pixels(scenario_from_dict({"extends": "a", "obstacles": {"discs": [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.3}]}}))
    assert plain == (0, 0) and maze[0] > 300 and disc[0] == 0 and disc[1] > 500


@pytest.mark.parametrize("kind", ["a", "b"])
def test_scenario_kwarg_config_or_toml_validated(kind, tmp_path):
    cfg = scenario_from_dict(SHORT[kind])
    assert gym.make(IDS[kind], scenario=cfg).unwrapped.cfg.time.lifetime_ticks == 400
    toml = tmp_path / "short.toml"
    toml.write_text(f'extends = "{kind}"\n[time]\nlifetime_ticks = 600\nphase_ticks = {600 // len(load_scenario(kind).time.phases)}\n')
    assert gym.make(IDS[kind], scenario=str(toml)).unwrapped.cfg.time.lifetime_ticks == 600
    other = "b" if kind == "a" else "a"
    with pytest.raises(ValueError, match="scenario must be"):
        gym.make(IDS[kind], scenario=load_scenario(other))


def _episode(env, seed, rng):
    env.reset(seed=seed)
    while True:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert "duration_s" in info
        if terminated or truncated:
            return info
        assert "fitness" not in info  # only at the end


@pytest.mark.parametrize("kind", ["a", "b"])
def test_end_of_episode_info_is_the_kernels_scoring(kind):
    cfg = scenario_from_dict(SHORT[kind])
    env = gym.make(IDS[kind], scenario=cfg)
    env.action_space.seed(1)
    info = _episode(env, 11, None)
    w = env.unwrapped._worlds[0]
    n = len(cfg.time.phases)
    raw = [np.array([w["tick"]]), np.array([w["died"]]), np.zeros(1, bool), np.array([w["battery_sum"]]),
           np.array(w["counts"][:n])[None]] + ([np.array(w["phase_battery_sum"][:n])[None]] if kind == "b" else [])
    expected = population_result(cfg, *raw).lifetime(0)
    assert info["lifetime"] == expected
    assert (info["survived"], info["fitness"], info["mean_energy"]) == (expected["survived"], expected["fitness"], expected["mean_energy"])
    assert info["survived"] == (info["tick"] >= 400)
    json.dumps(info["lifetime"])  # the simulate --json record
    if kind == "b":
        assert len(info["phase_battery_sum"]) == n and sum(info["phase_battery_sum"]) == pytest.approx(float(w["battery_sum"]))
