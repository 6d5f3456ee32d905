"""Any Gymnasium policy on the test protocol's seeds, scored as the kernels score a lifetime.

`evaluate_policy(cfg, policy, seeds)` lives one life per seed in the vector env (envs/vector.py:
world i on seeds[i], the same arena as a kernel lifetime on that seed) until every life has ended,
and returns a PopulationResult (survival, fitness of eqs. 2.1-2.4, mean energy, per-phase counts).
`policy` is a callable obs -> action, or with `batched=True` observations (N, d) -> actions, or the
path of a Stable-Baselines3 model file. `tests_csv_text` / `write_policy_tests` give tests.csv rows
(protocol.py's format, the policy's name as the cohort, trial 1).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from baldwin.envs.episode import concatenate, raw_outputs
from baldwin.errors import BaldwinError
from baldwin.store.files import write_atomically
from baldwin.experiments.protocol import tests_csv_text
from baldwin.sim.registry import world
from baldwin.simulate import PopulationResult, check_seed, population_result


def as_batched(policy, batched: bool = False) -> Callable[[np.ndarray], np.ndarray]:
    """A batched policy from a callable, or from an SB3 model file (deterministic actions)."""
    if isinstance(policy, (str, Path)):
        from baldwin.envs.ppo import load_model, policy_of

        return policy_of(load_model(Path(policy)))
    if not callable(policy):
        raise TypeError(f"policy must be a callable or an SB3 model file, got {type(policy).__name__}")
    return policy if batched else (lambda obs: np.array([policy(o) for o in obs]))


def evaluate_policy(cfg, policy, seeds, batched: bool = False, with_phases: bool = False) -> PopulationResult:
    """`with_phases`: a batched policy of (observations, each world's phase index) -> actions, for an
    oracle that is told the phase (envs.agents)."""
    import gymnasium as gym

    seeds = [check_seed(int(s)) for s in seeds]
    act = policy if with_phases else as_batched(policy, batched)
    venv = gym.make_vec(world(cfg).env_id, num_envs=len(seeds), vectorization_mode="vector_entry_point", scenario=cfg)
    obs, _ = venv.reset(seed=seeds)
    outputs: list = [None] * len(seeds)
    while any(o is None for o in outputs):
        chosen = act(obs, venv.unwrapped._worlds["phase"]) if with_phases else act(obs)
        actions = np.asarray(chosen).astype(np.int64).reshape(venv.action_space.shape)
        obs, _, terminated, truncated, _ = venv.step(actions)
        for i in np.flatnonzero(terminated | truncated):
            if outputs[i] is None:  # its first life, before the next step resets the world
                outputs[i] = raw_outputs(cfg, venv.unwrapped._worlds[i])
    return population_result(cfg, *concatenate(outputs))


def policy_tests_text(cfg, results: dict[str, tuple[list[int], PopulationResult]]) -> str:
    """tests.csv text of several policies: name -> (seeds, result)."""
    keys, parts = [], []
    for name, (seeds, result) in results.items():
        keys += [(0, name, seed) for seed in seeds]
        parts.append(result)
    extra = {k: np.concatenate([r.extra[k] for r in parts]) for k in parts[0].extra}
    rows = PopulationResult(parts[0].scenario, parts[0].phases, parts[0].count_names,
                            *(np.concatenate([getattr(r, f) for r in parts]) for f in
                              ("ticks", "survived", "non_finite", "mean_energy", "fitness", "counts")),
                            extra=world(cfg).extra.pack(extra, len(keys)))  # packed, as the store gives them
    return tests_csv_text(cfg, keys, rows)


def write_policy_tests(cfg, results: dict[str, tuple[list[int], PopulationResult]], path: Path) -> Path:
    return write_atomically(Path(path), policy_tests_text(cfg, results))


def ppo_baseline(cfg, seeds, budget: int | None, model_file: Path | None, gamma_per_s: float | None = None,
                 save: Path | None = None) -> tuple[str, dict, PopulationResult]:
    """PPO trained for `budget` decisions (or loaded from `model_file`), tested on `seeds`:
    (its name in the baselines, what it is: budget and wall time or the file, its results)."""
    from baldwin.envs.ppo import N_ENVS, TRAIN_SEED_FIRST, check_model, load_model, policy_of, train_ppo

    if (gamma_per_s is not None or save is not None) and budget is None:
        raise BaldwinError("--ppo-gamma-per-s and --ppo-save go with --ppo-budget")
    if (budget is None) == (model_file is None):
        raise BaldwinError("give --ppo-budget (train) or --ppo-model (a trained model), not both")
    if budget is not None:
        trained = train_ppo(cfg, budget, gamma_per_s=gamma_per_s, out=save)
        model, name = trained["model"], f"ppo ({trained['decisions']:,} decisions)"
        info = {"decisions": trained["decisions"], "wall_s": trained["wall_s"], "discount": trained["variant"],
                "training_seeds": f"0-{N_ENVS - 1} (each env's first life), then {TRAIN_SEED_FIRST:,} on"}
    else:
        model, name, info = load_model(model_file), f"ppo ({Path(model_file).name})", {"model": str(model_file)}
        check_model(model, cfg)
    return name, info, evaluate_policy(cfg, policy_of(model), seeds, batched=True)
