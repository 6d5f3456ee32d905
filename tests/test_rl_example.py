"""The discounting wrapper, and with Stable-Baselines3 installed (the [rl] extra) the PPO example end
to end at a tiny budget and `baldwin baselines --ppo-budget`; skipped cleanly without it."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

import baldwin  # noqa: F401
from baldwin.config import load_scenario
from baldwin.envs.wrappers import DurationDiscount, TrainingSeeds
from baldwin.envs.policies import evaluate_policy
from baldwin.experiments.baselines import play

ROOT = Path(__file__).resolve().parents[1]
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
