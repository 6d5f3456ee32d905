"""Gymnasium environments on the same physics code as the kernels."""

from __future__ import annotations

from numbers import Integral
from typing import Any

from baldwin.errors import BaldwinError, brief

SB3_MISSING = ('this needs Stable-Baselines3 and PyTorch: pip install "torch==2.13.0+cpu" "stable-baselines3>=2.3" '
               '(the CPU-only torch; docs/rl.md, "Installing the extra")')


def register_envs() -> None:
    """Register `baldwin/ForagingA-v0` and `baldwin/ColorsB-v0` (envs/registration.py) unless they are."""
    from baldwin.envs.registration import register

    register()


def env_scenario(scenario: Any, kind: str, config_type: type, phases: Any = None, phase_ticks: Any = None):
    """The `scenario` argument of an env: a built-in id or TOML path, or a config of the right kind;
    `phases` (names of the scenario's environments) and `phase_ticks` give it another schedule:
    these phases of that length (the lifetime their sum), or these phases splitting the lifetime, or
    the scenario's phases at that length. Refusals are ValueErrors."""
    from baldwin.config import load_scenario, with_schedule

    if isinstance(scenario, str):
        scenario = load_scenario(scenario)
    if not isinstance(scenario, config_type) or scenario.scenario != kind:
        got = (f"Scenario {scenario.scenario.upper()}'s {type(scenario).__name__}" if hasattr(scenario, "scenario")
               else brief(repr(scenario)))
        raise ValueError(f"scenario must be a Scenario {kind.upper()} id or TOML path (e.g. {kind!r}) or a "
                         f"{config_type.__name__}, got {got}")
    try:
        if phases is not None or phase_ticks is not None:
            if phases is not None and (isinstance(phases, str) or not isinstance(phases, (list, tuple))):
                raise ValueError(f"phases must be a list of environment names, got {brief(repr(phases))}")
            if phase_ticks is not None and (isinstance(phase_ticks, bool) or not isinstance(phase_ticks, Integral)
                                            or phase_ticks < 1):
                raise ValueError(f"phase_ticks must be a positive integer (ticks), got {brief(repr(phase_ticks))}")
            if phase_ticks is not None:
                phase_ticks = int(phase_ticks)  # a numpy integer is one too
            phases = list(scenario.time.phases if phases is None else phases)
            if phase_ticks is None:  # the lifetime split into these phases
                if not phases or scenario.time.lifetime_ticks % len(phases):
                    raise ValueError(f"{len(phases)} phases do not split the lifetime of "
                                     f"{scenario.time.lifetime_ticks} ticks evenly: give phase_ticks too")
                phase_ticks = scenario.time.lifetime_ticks // len(phases)
            scenario = with_schedule(scenario, phases, phase_ticks)
        scenario.require_lone_learner("a Gymnasium environment")
    except BaldwinError as err:
        raise ValueError(str(err)) from None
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
