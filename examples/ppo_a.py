"""PPO from Stable-Baselines3 on baldwin/ForagingA-v0 with duration-aware discounting (eq. 1.4),
then the test protocol's evaluation. Needs `pip install "baldwin-erl[rl]"`.

    python examples/ppo_a.py --decisions 20000            # about a minute on 2 cores
    python examples/ppo_a.py --decisions 64 --seeds 1000-1001 --scenario short.toml   # CI's tiny run
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym

from baldwin.config import load_scenario
from baldwin.envs.wrappers import DurationDiscount
from baldwin.envs.policies import evaluate_policy
from baldwin.envs.ppo import policy_of, train_ppo
from baldwin.experiments.protocol import TEST_SEEDS, parse_seeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--decisions", type=int, default=20_000, help="training budget, env steps")
    parser.add_argument("--gamma-per-s", type=float, default=0.99, help="discount per second (eq. 1.4)")
    parser.add_argument("--seeds", default=TEST_SEEDS, help="test seeds")
    parser.add_argument("--scenario", default="a", help="'a' or a Scenario A TOML")
    args = parser.parse_args()
    cfg = load_scenario(args.scenario)

    # the wrapper on its own: every step's info carries gamma ** duration_s
    env = DurationDiscount(gym.make("baldwin/ForagingA-v0", scenario=cfg), gamma=args.gamma_per_s)
    env.reset(seed=1_000_000)
    print("one SEARCH:", {k: v for k, v in env.step(0)[4].items() if k in ("duration_s", "discount")})

    trained = train_ppo(cfg, args.decisions, gamma_per_s=args.gamma_per_s)  # training seeds 0-3, then 1,000,000+ (docs/rl.md)
    result = evaluate_policy(cfg, policy_of(trained["model"]), parse_seeds(args.seeds), batched=True)
    print(json.dumps({"decisions": trained["decisions"], "wall_s": round(trained["wall_s"], 1),
                      "survival": float(result.survived.mean()), "fitness": float(result.fitness.mean()),
                      "mean_energy": float(result.mean_energy.mean())}))


if __name__ == "__main__":
    main()
