"""Shared fixtures and helpers for the test suite."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

import pytest

from baldwin.config import load_scenario, scenario_from_dict

GOLDEN = Path(__file__).resolve().parent / "golden"
"""Recorded ARGoS3 traces (a copy of shared/golden/argos, see its README)."""


def scenario_with(base: str = "a", **overrides) -> object:
    """A built-in scenario with dotted-key overrides, e.g. scenario_with(**{"time.lifetime_ticks": 200})."""
    data = tomllib.loads(resources.files("baldwin.scenarios").joinpath(f"{base}.toml").read_text())
    for dotted, value in overrides.items():
        *path, key = dotted.split(".")
        node = data
        for part in path:
            node = node[part]
        node[key] = value
    return scenario_from_dict(data, "test")


@pytest.fixture(scope="session")
def cfg_a():
    return load_scenario("a")


@pytest.fixture(scope="session")
def cfg_b():
    return load_scenario("b")
