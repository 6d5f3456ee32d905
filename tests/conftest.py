"""Shared fixtures and helpers for the test suite."""

from __future__ import annotations

import os
import tomllib
from importlib import resources
from pathlib import Path

import pytest

from baldwin.config import load_scenario, scenario_from_dict

GOLDEN = Path(__file__).resolve().parent / "golden"
"""Recorded ARGoS3 traces (tests/golden; its README says how they were recorded)."""

# Fuzzing profiles (docs/guarantees.md): "ci", the default, keeps the whole fuzz suite to a couple of
# minutes; HYPOTHESIS_PROFILE=long runs 20 times as many cases. Found cases are kept in
# tests/.hypothesis (committed) and replayed first, and each one fixed is also an explicit example.
# Without the [test] extra (a single test file run with bare pytest) the fuzz suites are absent anyway.
try:
    from hypothesis import HealthCheck, settings
    from hypothesis.database import DirectoryBasedExampleDatabase
except ImportError:
    pass
else:
    _FUZZ = dict(deadline=None, database=DirectoryBasedExampleDatabase(str(Path(__file__).parent / ".hypothesis")),
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                        HealthCheck.data_too_large, HealthCheck.filter_too_much])
    settings.register_profile("ci", max_examples=100, **_FUZZ)
    settings.register_profile("long", max_examples=2000, **_FUZZ)
    settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def scenario_with(base: str = "a", **overrides) -> object:
    """A built-in scenario with dotted-key overrides, e.g. scenario_with(**{"time.lifetime_ticks": 200})."""
    data = tomllib.loads(resources.files("baldwin.scenarios").joinpath(f"{base}.toml").read_text())
    for dotted, value in overrides.items():
        *path, key = dotted.split(".")
        node = data
        for part in path:
            node = node.setdefault(part, {})  # an optional section ([noise], ...) may be absent
        node[key] = value
    return scenario_from_dict(data, "test")


@pytest.fixture(scope="session")
def cfg_a():
    return load_scenario("a")


@pytest.fixture(scope="session")
def cfg_b():
    return load_scenario("b")


@pytest.fixture(scope="session")
def pristine(tmp_path_factory):
    """A sandbox of small runs, traces and genomes (tests/contract.py); copy it before writing."""
    from contract import build_sandbox

    return build_sandbox(tmp_path_factory.mktemp("pristine") / "sandbox")
