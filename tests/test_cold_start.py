"""Cold start: with numba's cache empty, a single lifetime is answered by the plain-Python reference
instead of compiling the kernel first, and the answer is the kernel's, byte for byte."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest


def baldwin(*args: str, cache: str | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    return subprocess.run([sys.executable, "-m", "baldwin", *args], capture_output=True, text=True, env=env, timeout=900)


def compiled_files(cache) -> list:
    return [p for p in cache.rglob("*") if p.suffix in (".nbi", ".nbc")]


@pytest.mark.parametrize("scenario", ["a", "b", "a_noise"])
def test_a_cold_simulate_prints_what_the_warm_kernel_prints(scenario, tmp_path):
    cold = baldwin("simulate", scenario, "--seed", "1000", "--json", cache=str(tmp_path / "cache"))
    assert cold.returncode == 0, cold.stderr
    assert compiled_files(tmp_path / "cache") == []  # answered without compiling a kernel
    warm = baldwin("simulate", scenario, "--seed", "1000", "--json")  # the suite's own cache: the kernel
    assert warm.returncode == 0, warm.stderr
    assert cold.stdout == warm.stdout


def test_a_kernel_counts_as_ready_once_compiled_or_cached(tmp_path):
    (tmp_path / "probe.py").write_text("import numba\n\n@numba.njit(cache=True)\ndef plus_one(x):\n    return x + 1\n")
    probe = ("from probe import plus_one; from baldwin.simulate import kernel_ready;"
             "before = kernel_ready(plus_one); plus_one(1); print(before, kernel_ready(plus_one))")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": os.pathsep.join(
        [str(tmp_path), *filter(None, [os.environ.get("PYTHONPATH")])])}
    first = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, timeout=300)
    assert first.stdout.split() == ["False", "True"], first.stderr
    again = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, timeout=300)
    assert again.stdout.split() == ["True", "True"], again.stderr  # the compile went into the cache
