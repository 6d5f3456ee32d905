"""Stable-Baselines3 throughput on the baldwin worlds, two ways side by side: SB3's DummyVecEnv of
single envs (how PPO trained before) and envs.sb3.NativeVecEnv (all worlds in one compiled call).

For each scenario it measures env-steps per second (decisions summed over the envs) of
- the VecEnv alone, stepped with random actions drawn beforehand, and
- PPO `learn` on it (MlpPolicy, n_steps 256, batch 64, as train_ppo sets them), split into the
  rollouts (env steps and the policy's forward passes) and the updates (the gradient epochs),
with torch on one thread. Both ways run the same seeds and, as tests/test_sb3_vec_env.py checks, the
same steps, so PPO trains the same model both ways and only the time differs. `--wrappers` puts both
in envs.wrappers' FlattenAction (where the action is MultiDiscrete, B) and PhaseObservation: the
DummyVecEnv's single envs in the wrappers, NativeVecEnv in their vector forms.

    python scripts/bench_ppo.py                       # 8 envs, 4,096 PPO steps, A and B
    python scripts/bench_ppo.py --wrappers FlattenAction PhaseObservation
    python scripts/bench_ppo.py --envs 16 --ppo-steps 8192 --scenarios a
"""

from __future__ import annotations

import time

import numpy as np

from baldwin.cli.scripts import Parser, run
from baldwin.experiments.bench import machine


def applicable(cfg, names) -> list:
    """The wrappers of these names that fit the scenario: FlattenAction only on a MultiDiscrete action."""
    from baldwin.envs import wrappers as W
    from baldwin.sim.registry import world

    return [getattr(W, n) for n in names if n != "FlattenAction" or world(cfg).target_names]


def make(way: str, cfg, n_envs: int, wrappers=()):
    from baldwin.envs.ppo import TRAIN_SEED_FIRST
    from baldwin.envs.sb3 import NativeVecEnv, dummy_vec_env

    build = NativeVecEnv if way == "native" else dummy_vec_env
    env = build(cfg, n_envs, None, TRAIN_SEED_FIRST, wrappers=wrappers)  # training_env's seeds for seed 0
    env.seed(0)
    return env


def raw_rate(way: str, cfg, n_envs: int, steps: int, wrappers=()) -> float:
    env = make(way, cfg, n_envs, wrappers)
    env.reset()
    space = env.action_space
    space.seed(0)
    actions = np.stack([np.stack([space.sample() for _ in range(n_envs)]) for _ in range(steps + 20)])
    for a in actions[:20]:  # compiled kernels loaded, buffers warm
        env.step(a)
    start = time.perf_counter()
    for a in actions[20:]:
        env.step(a)
    return steps * n_envs / (time.perf_counter() - start)


def ppo_rates(way: str, cfg, n_envs: int, steps: int, wrappers=()) -> tuple[float, float, float]:
    """(env-steps/s over the whole learn, env-steps/s in the rollouts, update seconds)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    class Clock(BaseCallback):
        """Times the rollouts; the rest of learn is the updates (and SB3's bookkeeping)."""

        def __init__(self):
            super().__init__()
            self.rollout_s, self._start = 0.0, 0.0

        def _on_rollout_start(self):
            self._start = time.perf_counter()

        def _on_rollout_end(self):
            self.rollout_s += time.perf_counter() - self._start

        def _on_step(self):
            return True

    model = PPO("MlpPolicy", make(way, cfg, n_envs, wrappers), n_steps=256, batch_size=64, seed=0, device="cpu", verbose=0)
    clock = Clock()
    start = time.perf_counter()
    model.learn(total_timesteps=steps, callback=clock)
    wall = time.perf_counter() - start
    return model.num_timesteps / wall, model.num_timesteps / clock.rollout_s, wall - clock.rollout_s


def main() -> None:
    parser = Parser(prog="scripts/bench_ppo.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--envs", type=int, default=8, help="worlds per VecEnv (default 8)")
    parser.add_argument("--ppo-steps", type=int, default=4096, help="PPO decisions over all envs (default 4,096)")
    parser.add_argument("--raw-steps", type=int, default=2000, help="VecEnv steps of the raw measurement (default 2,000)")
    parser.add_argument("--scenarios", nargs="+", default=["a", "b"], help="built-in ids or TOML paths (default a b)")
    parser.add_argument("--wrappers", nargs="*", default=[], choices=["FlattenAction", "PhaseObservation"],
                        help="envs.wrappers to put both VecEnvs in (FlattenAction where the action is MultiDiscrete)")
    args = parser.parse_args()

    import torch

    import baldwin  # noqa: F401  (registers the Gymnasium ids the DummyVecEnv makes)
    from baldwin.config import load_scenario

    torch.set_num_threads(1)  # PPO's small MLP is fastest on one thread, and the comparison fair
    print(f"machine: {machine()}")
    print(f"torch {torch.__version__} on {torch.get_num_threads()} thread; {args.envs} envs, "
          f"{args.ppo_steps:,} PPO steps (n_steps 256, batch 64), {args.raw_steps:,} raw VecEnv steps; "
          f"wrappers: {', '.join(args.wrappers) or 'none'}\n")
    # torch's and SB3's first-use costs out of the measured runs
    ppo_rates("native", load_scenario(args.scenarios[0]), 2, 64)

    rows = []
    for scenario in args.scenarios:
        cfg = load_scenario(scenario)
        wrappers = applicable(cfg, args.wrappers)
        for way in ("dummy", "native"):
            rows.append((scenario, way, raw_rate(way, cfg, args.envs, args.raw_steps, wrappers),
                         *ppo_rates(way, cfg, args.envs, args.ppo_steps, wrappers)))
            if torch.get_num_threads() != 1:  # numba's OpenMP layer can reset it; keep the runs alike
                torch.set_num_threads(1)

    header = ("scenario", "VecEnv", "raw steps/s", "PPO steps/s", "in rollouts steps/s", "updates s")
    print("| " + " | ".join(header) + " |")
    print("|" + " --- |" * len(header))
    names = ({"dummy": "DummyVecEnv of wrapped single envs", "native": "NativeVecEnv, vector wrappers"} if args.wrappers
             else {"dummy": "DummyVecEnv of single envs", "native": "NativeVecEnv"})
    for scenario, way, raw, ppo, rollout, update in rows:
        print(f"| {scenario} | {names[way]} | {raw:,.0f} | {ppo:,.0f} | {rollout:,.0f} | {update:.2f} |")
    print()
    for scenario in args.scenarios:
        (_, _, raw_d, ppo_d, roll_d, _), (_, _, raw_n, ppo_n, roll_n, _) = [r for r in rows if r[0] == scenario]
        print(f"{scenario}: native / dummy = {raw_n / raw_d:.1f}x raw, {ppo_n / ppo_d:.2f}x PPO "
              f"({roll_n / roll_d:.1f}x in the rollouts; the updates are the same work both ways)")


if __name__ == "__main__":
    run(main)
