"""Shared fixtures and helpers for the test suite."""

from __future__ import annotations

import os
import shutil
import subprocess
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


def find_browser() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


BROWSER = find_browser()
needs_browser = pytest.mark.skipif(BROWSER is None and not os.environ.get("BALDWIN_REQUIRE_BROWSER"),
                                   reason="no Chromium here (CI installs it and sets BALDWIN_REQUIRE_BROWSER)")


def chromium(url: str, profile: Path, *extra: str) -> subprocess.CompletedProcess:
    """Headless Chromium on `url` with a fresh profile `profile`, making no background requests."""
    assert BROWSER is not None, "BALDWIN_REQUIRE_BROWSER is set but no Chromium is installed"
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0"]
    return subprocess.run([BROWSER, *flags, *extra, url], capture_output=True, text=True, timeout=120)
