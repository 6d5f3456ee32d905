"""Gymnasium environments on the same physics code as the kernels."""

from __future__ import annotations

from numbers import Integral
from typing import Any


def register_envs() -> None:
    """Register `baldwin/ForagingA-v0` and `baldwin/ColorsB-v0` (envs/registration.py) unless they are."""
    from baldwin.envs.registration import register

    register()


def env_scenario(scenario: Any, kind: str, config_type: type):
    """The `scenario` argument of an env: a built-in id or TOML path, or a config of the right kind."""
    from baldwin.config import load_scenario

    if isinstance(scenario, str):
        scenario = load_scenario(scenario)
    if not isinstance(scenario, config_type) or scenario.scenario != kind:
        raise ValueError(f"scenario must be a Scenario {kind.upper()} id or TOML path (e.g. {kind!r}) or a "
                         f"{config_type.__name__}, got {scenario!r:.60}")
    scenario.require_lone_learner("a Gymnasium environment")
    return scenario


def check_reset(seed: Any, options: Any) -> int | None:
    """`reset(seed=, options=)`: a seed is an integer in [0, 2**63 - 1] (returned as an int, which
    Gymnasium's seeding needs); these envs take no options."""
    from baldwin.simulate import MAX_SEED

    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, Integral) or not 0 <= seed <= MAX_SEED):
        raise ValueError(f"seed must be None or an integer in [0, {MAX_SEED}], got {seed!r:.60}")
    if options is not None and not isinstance(options, dict):
        raise TypeError(f"options must be None or a dict, got {options!r:.60}")
    if options:
        raise ValueError(f"unknown reset options {sorted(map(str, options))}: this environment takes none")
    return None if seed is None else int(seed)
