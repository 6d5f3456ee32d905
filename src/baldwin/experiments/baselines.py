"""Scripted strategies on the test seeds, and the task design of 2.1.1 / 2.1.2 as checkable facts.

`run_baselines` plays each strategy of sim/scripted.py on the same seeds through the same world
kernels as the learners and scores it with the same fitness (eqs. 2.1-2.4), beside `no-evolution`:
the actor-critic of the Table 4.5 midpoint genome (learnability.midpoint), learning during its
lifetime with no GA, in the same kernels on the same seeds; learned agents evaluated elsewhere
(PPO: baldwin.envs.policies) join the table as further entries. `task_design_violations`
states what the thesis's task design says must hold between them (docs/assumptions.md [design]),
by default on DESIGN_SEEDS of the development range (a calibration constraint tunes on them):

  A  wait-by-pack beats search-capture in worlds of ENV2 only, and loses in worlds of ENV1 only;
     phase-oracle beats every fixed strategy over a lifetime;
  B  capture-rewarded beats capture-any by at least 0.5 fitness and in survival; capture-wrong dies.
"""

from __future__ import annotations

import numpy as np

from baldwin.config import ScenarioConfig, with_schedule
from baldwin.experiments.learnability import midpoint
from baldwin.experiments.protocol import TEST_SEEDS, parse_seeds
from baldwin.experiments.seeds import DEVELOPMENT
from baldwin.sim.registry import world
from baldwin.simulate import PopulationResult, check_seed, layout_for, run_population, run_scripted

DESIGN_MARGIN_B = 0.5
"""Fitness by which capture-rewarded must beat capture-any: the task design of 2.1.2 ([design])."""
DESIGN_SEEDS = DEVELOPMENT[:30]
"""The task-design check's seeds: as many as the test protocol's, none of them (7000-7029)."""


def strategies(cfg: ScenarioConfig) -> tuple[str, ...]:
    return world(cfg).strategies


def one_environment(cfg: ScenarioConfig, env: str) -> ScenarioConfig:
    """The same world with every phase in environment `env`."""
    return with_schedule(cfg, [env] * len(cfg.time.phases))


def play(cfg: ScenarioConfig, strategy: str, seeds, env_strategy: dict[str, str] | None = None) -> PopulationResult:
    """One lifetime of `strategy` per seed. A's phase-oracle plays env_strategy[env] in each env."""
    cfg.require_lone_learner("a scripted strategy")
    names = strategies(cfg)
    if strategy not in names:
        raise ValueError(f"unknown strategy {strategy!r} for scenario {cfg.scenario}: use one of {', '.join(names)}")
    seeds = np.array([check_seed(int(s)) for s in seeds], dtype=np.int64)
    return run_scripted(cfg, names.index(strategy), env_strategy, seeds)


NO_EVOLUTION = "no-evolution"
"""The Table 4.5 midpoint genome learning during its lifetime, without evolution."""


def no_evolution(cfg: ScenarioConfig, seeds) -> PopulationResult:
    seeds = np.array([check_seed(int(s)) for s in seeds], dtype=np.int64)
    return run_population(cfg, np.tile(midpoint(layout_for(cfg)), (len(seeds), 1)), seeds)


def summary(result: PopulationResult) -> dict[str, float]:
    return {"survival": float(result.survived.mean()), "fitness": float(result.fitness.mean()),
            "mean_energy": float(result.mean_energy.mean())}


FIXED_A = ("search-capture", "wait-by-pack")
ORACLE = "phase-oracle"


def environment_scores(cfg: ScenarioConfig, seeds) -> dict[str, dict[str, float]]:
    """Scenario A: mean fitness of each fixed strategy of FIXED_A in a world of each environment only."""
    return {env: {s: summary(play(one_environment(cfg, env), s, seeds))["fitness"] for s in FIXED_A}
            for env in cfg.env_names}


def baseline_results(cfg: ScenarioConfig, seeds) -> tuple[dict, dict[str, PopulationResult]]:
    """(A's "environments" and "oracle" entries, or {}; per-seed results of every scripted strategy
    and of the no-evolution actor-critic). With [robots] the scripted strategies play alone (their
    names say so) and no-evolution learns beside clones of itself."""
    extras, table = {}, None
    lone, suffix = cfg, ""
    if cfg.robots is not None and cfg.robots.on:
        lone, suffix = cfg.model_copy(update={"robots": None}), " (alone)"
    if ORACLE in strategies(cfg):  # it plays, in each environment, the fixed strategy that scores best there
        extras["environments"] = environment_scores(lone, seeds)
        table = extras["oracle"] = {env: max(s, key=s.get) for env, s in extras["environments"].items()}
    results = {name + suffix: play(lone, name, seeds, table) for name in strategies(cfg)}
    results[NO_EVOLUTION] = no_evolution(cfg, seeds)
    return extras, results


def run_baselines(cfg: ScenarioConfig, seeds=None, learned: dict[str, PopulationResult] | None = None) -> dict:
    """The scripted strategies and the no-evolution learner on the protocol's seeds
    (`baldwin baselines`).

    Args:
        cfg: the scenario.
        seeds (Sequence[int] | None): the seeds (default: the test protocol's, 1000-1029).
        learned: other results to table beside them, by name (e.g. the evolved elites, PPO).

    Returns:
        `{"scenario", "seeds", "policies": {name: {survival, fitness, mean_energy}}}`; for A also
        `"environments"` (each fixed strategy's fitness in one-environment worlds) and `"oracle"`
        (the better one there, which phase-oracle plays in that environment).
    """
    seeds = parse_seeds(TEST_SEEDS) if seeds is None else list(seeds)
    extras, results = baseline_results(cfg, seeds)
    results.update(learned or {})
    return {"scenario": cfg.scenario, "seeds": seeds, "policies": {name: summary(r) for name, r in results.items()}, **extras}


def task_design_violations(cfg: ScenarioConfig, seeds=None) -> list[str]:
    """Check the task design of 2.1.1 / 2.1.2 (the module docstring) on a scenario.

    Args:
        cfg: the scenario.
        seeds (Sequence[int] | None): the seeds (default: `DESIGN_SEEDS`).

    Returns:
        One sentence per part of the design that does not hold; empty when all does.
    """
    seeds = list(DESIGN_SEEDS if seeds is None else seeds)
    return DESIGN.get(cfg.scenario, lambda report: [])(run_baselines(cfg, seeds))


def _design_a(report: dict) -> list[str]:
    policies, bad = report["policies"], []
    for env, winner in (("ENV1", "search-capture"), ("ENV2", "wait-by-pack")):
        if env not in report["environments"]:
            continue
        scores = report["environments"][env]
        loser = FIXED_A[1 - FIXED_A.index(winner)]
        if not scores[winner] > scores[loser]:
            bad.append(f"{env} only: {winner} fitness {scores[winner]:.3f} does not beat {loser} {scores[loser]:.3f}")
    oracle = policies[ORACLE]["fitness"]
    for name in ("random", "search-capture", "wait-by-pack"):
        if not oracle > policies[name]["fitness"]:
            bad.append(f"{ORACLE} fitness {oracle:.3f} does not beat {name} {policies[name]['fitness']:.3f}")
    return bad


def _design_b(report: dict) -> list[str]:
    policies, bad = report["policies"], []
    rewarded, anything = policies["capture-rewarded"], policies["capture-any"]
    if rewarded["fitness"] - anything["fitness"] < DESIGN_MARGIN_B:
        bad.append(f"capture-rewarded fitness {rewarded['fitness']:.3f} beats capture-any {anything['fitness']:.3f} "
                   f"by less than {DESIGN_MARGIN_B}")
    if not rewarded["survival"] > anything["survival"]:
        bad.append(f"capture-rewarded survival {rewarded['survival']:.2f} is not above capture-any {anything['survival']:.2f}")
    if policies["capture-wrong"]["survival"] > 0:
        bad.append(f"capture-wrong survives {policies['capture-wrong']['survival']:.2f} of lifetimes")
    return bad


DESIGN = {"a": _design_a, "b": _design_b}
"""The task design of each world kind (module docstring), as checks of a run_baselines report."""
