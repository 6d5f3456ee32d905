"""The discounting wrapper, and with Stable-Baselines3 installed (the [rl] extra) the PPO example end
to end at a tiny budget and `baldwin baselines --ppo-budget`; skipped cleanly without it."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import baldwin  # noqa: F401
from baldwin.config import load_scenario
from baldwin.envs.wrappers import DurationDiscount, TrainingSeeds
from baldwin.envs.policies import evaluate_policy
from baldwin.experiments.baselines import play

ROOT = Path(__file__).resolve().parents[1]
IDS = {"a": "baldwin/ForagingA-v0", "b": "baldwin/ColorsB-v0"}
SHORT = 'extends = "a"\n[time]\nlifetime_ticks = 1200\nphase_ticks = 300\n'


def test_duration_discount_is_gamma_to_the_duration():
    env = DurationDiscount(gym.make("baldwin/ForagingA-v0"), gamma=0.9)
    env.reset(seed=1)
    for action in (0, 1, 2, 1):
        info = env.step(action)[4]
        assert info["discount"] == math.pow(0.9, info["duration_s"])  # eq. 1.4
    with pytest.raises(ValueError, match="gamma"):
        DurationDiscount(gym.make("baldwin/ForagingA-v0"), gamma=1.5)


def test_training_seeds_are_the_stated_ones():
    env = TrainingSeeds(gym.make("baldwin/ForagingA-v0"), first=1_000_000, stride=4)
    a, b = env.reset()[0], env.reset()[0]
    fresh = gym.make("baldwin/ForagingA-v0")
    assert (a == fresh.reset(seed=1_000_000)[0]).all() and (b == fresh.reset(seed=1_000_004)[0]).all()


def test_evaluating_a_policy_equals_the_scripted_kernel():
    """search-capture written as a Gymnasium policy scores exactly as the scripted kernel on the same seeds."""
    cfg = load_scenario("a")
    seeds = [1000, 1001, 1002]
    as_policy = evaluate_policy(cfg, lambda obs: 0 if obs[2] >= 1.0 else 2, seeds)
    kernel = play(cfg, "search-capture", seeds)
    assert (as_policy.fitness == kernel.fitness).all() and (as_policy.counts == kernel.counts).all()


def test_ppo_example_trains_and_evaluates(tmp_path):
    pytest.importorskip("stable_baselines3")
    (tmp_path / "short.toml").write_text(SHORT)
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "ppo_a.py"), "--decisions", "64", "--seeds", "1000-1001",
                          "--scenario", str(tmp_path / "short.toml")], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    assert summary["decisions"] >= 64 and 0 <= summary["survival"] <= 1


def test_baselines_with_a_ppo_budget(tmp_path):
    pytest.importorskip("stable_baselines3")
    (tmp_path / "short.toml").write_text(SHORT)
    out = subprocess.run([sys.executable, "-m", "baldwin", "baselines", str(tmp_path / "short.toml"), "--seeds", "1000-1001", "--ppo-budget", "64",
                          "--ppo-gamma-per-s", "0.99", "--tests-csv", str(tmp_path / "policies.csv"), "--json"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    report = json.loads(out.stdout)
    assert report["ppo"]["decisions"] >= 64 and any(k.startswith("ppo") for k in report["policies"])
    assert "no-evolution" in report["policies"]
    assert (tmp_path / "policies.csv").read_text().count("ppo (") == 2


def test_baselines_refuse_ppo_options_that_do_not_fit(tmp_path):
    for args, message in ((["--ppo-gamma-per-s", "0.9"], "go with --ppo-budget"),
                          (["--ppo-budget", "10", "--ppo-model", "m.zip"], "not both")):
        out = subprocess.run([sys.executable, "-m", "baldwin", "baselines", "a", "--seeds", "1000", *args],
                             capture_output=True, text=True, timeout=300)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr


def test_ppo_trains_and_acts_on_one_torch_thread_whatever_ran_before(monkeypatch):
    """Whatever torch's thread count (numba's OpenMP layer resets it when a prange kernel runs), PPO's
    training and its evaluation set it to one at each entry, and give it back after."""
    pytest.importorskip("stable_baselines3")
    import torch
    from stable_baselines3 import PPO

    from baldwin import rng
    from baldwin.config import scenario_from_dict
    from baldwin.envs.ppo import policy_of, train_ppo
    from baldwin.evolve.genome import LAYOUT_A
    from baldwin.simulate import run_population

    cfg = scenario_from_dict({"extends": "a", "time": {"lifetime_ticks": 400, "phase_ticks": 100}})
    seen = []
    monkeypatch.setattr(PPO, "train", lambda self: seen.append(torch.get_num_threads()))
    setup = PPO._setup_model
    monkeypatch.setattr(PPO, "_setup_model", lambda self: (seen.append(torch.get_num_threads()), setup(self))[1])
    torch.set_num_threads(2)
    run_population(cfg, LAYOUT_A.random(rng.derive_key("threads"), 2), [1, 2], parallel=True)  # a population on every core first
    model = train_ppo(cfg, 64, n_envs=2)["model"]
    real_predict = model.predict
    monkeypatch.setattr(model, "predict", lambda obs, deterministic: (seen.append(torch.get_num_threads()),
                                                                       real_predict(obs, deterministic=deterministic))[1])
    policy_of(model)(np.ones((2, 3)))
    assert seen and set(seen) == {1} and torch.get_num_threads() == 2


def test_duration_ppo_bootstraps_a_truncated_life_by_gamma_to_its_duration(monkeypatch):
    """The last step of a truncated life gets g V(s_end), g = gamma_per_s ** duration (eq. 1.4), not
    SB3's constant gamma V(s_end): with V fixed at 1000 its reward in the buffer is 1000 g plus the
    step's own (|r| < 5)."""
    pytest.importorskip("stable_baselines3")
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    from baldwin.config import scenario_from_dict
    from baldwin.envs.ppo import _duration_classes, training_env

    cfg = scenario_from_dict({"extends": "a", "time": {"lifetime_ticks": 400, "phase_ticks": 100}})
    model = _duration_classes()("MlpPolicy", training_env(cfg, 1, gamma_per_s=0.5), n_steps=256, batch_size=64,
                                gamma=0.99, seed=0, device="cpu")
    monkeypatch.setattr(model.policy, "predict_values", lambda obs: torch.full((len(obs), 1), 1000.0))
    monkeypatch.setattr(type(model), "train", lambda self: None)
    ends = []

    class Ends(BaseCallback):
        def _on_step(self):
            info = self.locals["infos"][0]
            if self.locals["dones"][0] and info.get("TimeLimit.truncated"):
                ends.append((self.model.rollout_buffer.pos, info["discount"]))
            return True

    model.learn(total_timesteps=256, callback=Ends())
    assert ends, "no life was truncated within the rollout"
    for row, g in ends:
        assert g != 0.99 and abs(model.rollout_buffer.rewards[row, 0] - 1000 * g) < 5


@pytest.mark.parametrize("scenario, algorithm, oracle", [("a", "a2c", False), ("a", "dqn", True), ("b", "dqn", False),
                                                         ("b", "ppo", True)])
def test_standard_agents_train_and_play_the_protocol(scenario, algorithm, oracle):
    """Each agent trains on its budget and plays the test lives in the vector env: DQN on B through the
    flattened action, the oracle with the phase appended, as it was trained."""
    pytest.importorskip("stable_baselines3")
    from baldwin.config import scenario_from_dict
    from baldwin.envs.agents import agent_policy, train_agent

    phases = {"a": ["ENV1", "ENV2", "ENV1", "ENV2"], "b": ["TYPE1", "TYPE2", "TYPE3", "TYPE1"]}[scenario]
    cfg = scenario_from_dict({"extends": scenario, "time": {"lifetime_ticks": 400, "phase_ticks": 100, "phases": phases}})
    trained = train_agent(cfg, algorithm, 64, n_envs=2, phase_oracle=oracle)
    assert trained.decisions >= 64 and (trained.flat_actions == (2, 3)) == (scenario == "b" and algorithm == "dqn")
    expected = gym.make(IDS[scenario], scenario=cfg).observation_space.shape[0] + (len(cfg.envs) if oracle else 0)
    assert trained.model.observation_space.shape == (expected,)
    result = evaluate_policy(cfg, agent_policy(trained, cfg), [1000, 1001], with_phases=True)
    assert len(result.fitness) == 2 and np.isfinite(result.fitness).all()


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_baselines_write_their_tests_csv_rows(scenario, tmp_path):
    """The policies' lifetimes in tests.csv format, B's extra columns (score, phase energy) included."""
    out = subprocess.run([sys.executable, "-m", "baldwin", "baselines", scenario, "--seeds", "1000-1001",
                          "--tests-csv", str(tmp_path / "policies.csv")], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    head, *rows = (tmp_path / "policies.csv").read_text().splitlines()
    cohorts = [row.split(",")[2] for row in rows]
    assert "no-evolution" in cohorts and all(cohorts.count(c) == 2 for c in cohorts)  # one row per seed
    assert all(len(row.split(",")) == len(head.split(",")) for row in rows)


def test_evaluate_policy_takes_what_a_user_has(tmp_path):
    """A model object of any of PPO, A2C, DQN, its zip loaded by its own class (an A2C zip is not
    loaded as PPO), a flat DQN on B unflattened; the scenario as a name, a TOML path or a config;
    a bad input one clear error."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import A2C, DQN, PPO

    from baldwin.config import scenario_from_dict
    from baldwin.envs.ppo import load_model
    from baldwin.envs.sb3 import NativeVecEnv
    from baldwin.envs.wrappers import FlattenAction
    from baldwin.errors import BaldwinError

    toml = tmp_path / "short.toml"
    toml.write_text('extends = "b"\n[time]\nlifetime_ticks = 300\nphase_ticks = 100\n')
    cfg = scenario_from_dict({"extends": "b", "time": {"lifetime_ticks": 300, "phase_ticks": 100}})
    seeds = [1000, 1001]
    for kind, wrappers in ((PPO, []), (A2C, []), (DQN, [FlattenAction])):
        model = kind("MlpPolicy", NativeVecEnv(cfg, 2, wrappers=wrappers), seed=0, device="cpu")
        model.save(tmp_path / kind.__name__)
        loaded = load_model(tmp_path / f"{kind.__name__}.zip")
        assert type(loaded) is kind
        by_object = evaluate_policy(cfg, model, seeds)
        for same in (evaluate_policy(str(toml), loaded, seeds), evaluate_policy(toml, str(tmp_path / f"{kind.__name__}.zip"), seeds)):
            assert (same.fitness == by_object.fitness).all() and (same.counts == by_object.counts).all()
    assert len(evaluate_policy("b", model, [1000]).fitness) == 1  # a built-in name
    with pytest.raises(BaldwinError, match="not Scenario A's"):
        evaluate_policy("a", model, seeds)
    (tmp_path / "junk.zip").write_text("not a zip")
    for scenario, policy, bad_seeds, message in (("b", model, [2.5], "seed must be an integer"), ("b", model, [], "at least one"),
                                                 ("b", 3, seeds, "policy must be a callable"), (3, model, seeds, "scenario must be"),
                                                 ("b", tmp_path / "junk.zip", seeds, "not a Stable-Baselines3 model file"),
                                                 ("b", lambda obs: 1.5, seeds, "integer actions")):
        with pytest.raises(BaldwinError, match=message):
            evaluate_policy(scenario, policy, bad_seeds)
