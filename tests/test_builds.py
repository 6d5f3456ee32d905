"""The two builds of every world's kernels (sim/options.py): the plain build, compiled without the
optional features' code, is given exactly the worlds without them, and there it lives the full
build's lifetimes bit for bit (the full build is the one the option tests hold to the reference)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import baldwin
from baldwin import rng
from baldwin.config.scenario import load_scenario
from baldwin.config.sections import OPTION_SECTIONS
from baldwin.sim.registry import world
from baldwin.simulate.lifetimes import lifetime_outputs, run_rows, seed_keys

SHIPPED = sorted(p.stem for p in (Path(baldwin.__file__).parent / "scenarios").glob("*.toml"))
FEATURE_FLAGS = ("noise_on", "fault_on", "wander_on", "obstacles_on", "discs_move", "occlude")
"""The params fields whose code only the full build holds (with `n_robots` above 1)."""


@pytest.mark.parametrize("name", SHIPPED)
def test_a_task_runs_on_the_plain_build_only_without_the_optional_features(name):
    cfg = load_scenario(name)
    kind, p = world(cfg), world(cfg).params(cfg)[0]
    uses_features = any(bool(p[flag]) for flag in FEATURE_FLAGS) or p["n_robots"] > 1
    has_sections = any(getattr(cfg, section) is not None for section in OPTION_SECTIONS)
    build = kind.learner_build(cfg)
    assert kind.kernels(cfg) is (build.full if has_sections else build.plain)
    assert build.learner.id == cfg.learner.model
    assert not uses_features or has_sections  # the plain build never meets a feature it left out


def rows(cfg, kernel, shared: tuple, inputs: tuple) -> list[list]:
    outputs = lifetime_outputs(cfg, inputs[0].shape[0])
    run_rows(kernel, shared, (*inputs, *outputs), parallel=False)
    return [o.tolist() for o in outputs]


@pytest.mark.parametrize("name", ["a", "b", "a_irregular", "b_return"])
def test_the_plain_build_lives_the_full_builds_lifetimes(name):
    cfg = load_scenario(name)
    kind = world(cfg)
    assert kind.kernels(cfg) is kind.plain
    genomes = kind.layout.random(rng.derive_key("builds", name), 6)
    keys = seed_keys(np.arange(6) + 1000)
    params = (kind.params(cfg),)
    full, plain = (rows(cfg, build.population, params, (genomes, *keys)) for build in (kind.full, kind.plain))
    assert full == plain and sum(full[0]) > 0
    for strategy in range(len(kind.strategies)):
        shared = kind.scripted_args(cfg, strategy, None)
        assert rows(cfg, kind.full.scripted, shared, keys) == rows(cfg, kind.plain.scripted, shared, keys)
    logs = []
    for build in (kind.full, kind.plain):
        counts = np.zeros((len(cfg.time.phases), kind.n_counts), dtype=np.int64)
        battery = (np.zeros(len(cfg.time.phases)),) if kind.per_phase_battery else ()
        log = np.zeros((20_000, kind.decision_width), dtype=np.int64)
        out = build.lifetime(params[0][0], genomes[0], keys[0][0], keys[1][0], counts, *battery, log)
        logs.append((out, counts.tolist(), log[: out[-1]].tolist()))
    assert logs[0] == logs[1]
