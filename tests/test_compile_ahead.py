"""Compile ahead: a helper process compiles a kernel into numba's cache while the caller works; the
caller waits for it and loads it from the cache instead of compiling it again, and each job compiles
exactly the specialisation its caller then asks for."""

from __future__ import annotations

import json
import multiprocessing
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

from baldwin.config import load_scenario
from baldwin.experiments.baselines import play
from baldwin.sim.registry import world
from baldwin.simulate import compiled, run_population
from baldwin.simulate.ahead import population_job, scripted_job
from baldwin.simulate.compiled import Helper, kernel_name

PROBE = """
import numba

@numba.njit(cache=True)
def plus_one(x):
    return x + 1

def warm():
    plus_one(1)
"""

HELPED = """
import json
import baldwin  # first, as for baldwin's own kernels: the probe then caches where they do (kernel_cache.py)
import probe
from baldwin.simulate import compiled
from baldwin.simulate.ahead import Job, compile_ahead

if __name__ == "__main__":
    compile_ahead([Job(probe.plus_one, probe.warm)])
    started = [sorted(h.pending) for h in compiled._helpers]
    compiled.wait(probe.plus_one)
    value = probe.plus_one(41)
    print(json.dumps({"started": started, "value": value, "hits": sum(probe.plus_one.stats.cache_hits.values()),
                      "misses": sum(probe.plus_one.stats.cache_misses.values())}))
"""


def test_a_helper_compiles_the_kernel_and_the_caller_loads_it_from_the_cache(tmp_path):
    (tmp_path / "probe.py").write_text(PROBE)
    (tmp_path / "helped.py").write_text(HELPED)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
           "PYTHONPATH": os.pathsep.join([str(tmp_path), *filter(None, [os.environ.get("PYTHONPATH")])])}
    done = subprocess.run([sys.executable, str(tmp_path / "helped.py")], capture_output=True, text=True,
                          env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == {"started": [["probe.plus_one"]], "value": 42, "hits": 1, "misses": 0}


@pytest.mark.parametrize("scenario", ["a", "b", "a_robots"])
@pytest.mark.parametrize("parallel", [True, False])
def test_a_population_job_compiles_what_run_population_calls(scenario, parallel):
    cfg = load_scenario(scenario)
    job = population_job(cfg)
    run_population(cfg, world(cfg).layout.random(3, 2), np.array([3, 4]), parallel=parallel)
    before = len(job.kernel.overloads)
    job.run()  # what the helper runs: no new specialisation, so the caller loads the helper's compile
    assert before >= 1 and len(job.kernel.overloads) == before


@pytest.mark.parametrize("scenario", ["a", "b", "a_robots"])
def test_a_scripted_job_compiles_what_the_baselines_call(scenario):
    cfg = load_scenario(scenario)
    job = scripted_job(cfg)
    play(cfg.model_copy(update={"robots": None}), world(cfg).strategies[0], [3, 4])
    before = len(job.kernel.overloads)
    job.run()
    assert before >= 1 and len(job.kernel.overloads) == before


def helper_of(kernel) -> tuple[Helper, object]:
    reports, sender = multiprocessing.Pipe(duplex=False)
    return Helper(reports, {kernel_name(kernel)}), sender


def test_wait_returns_once_the_helper_reports_the_kernel(monkeypatch):
    kernel = world("b").plain.scripted
    helper, sender = helper_of(kernel)
    monkeypatch.setattr(compiled, "_helpers", [helper])
    later = threading.Timer(0.2, lambda: (sender.send("some.other_kernel"), sender.send(kernel_name(kernel))))
    later.start()
    compiled.wait(kernel)
    assert helper.pending == set()
    later.join()


def test_wait_gives_up_on_a_helper_that_stopped(monkeypatch):
    kernel = world("b").plain.scripted
    helper, sender = helper_of(kernel)
    monkeypatch.setattr(compiled, "_helpers", [helper])
    sender.close()  # it stopped before reporting: the caller compiles for itself
    compiled.wait(kernel)
    assert helper.pending == set()


def test_a_kernel_nobody_was_asked_for_does_not_wait(monkeypatch):
    kernel, other = world("a").plain.scripted, world("b").plain.scripted
    helper, _sender = helper_of(other)
    monkeypatch.setattr(compiled, "_helpers", [helper])
    compiled.wait(kernel)  # returns at once
    assert helper.pending == {kernel_name(other)}


def test_nothing_starts_when_every_kernel_is_cached(monkeypatch):
    from baldwin.simulate.ahead import compile_ahead

    cfg = load_scenario("a")
    play(cfg, "search-capture", [3])  # compiled or loaded here
    monkeypatch.setattr(compiled, "_helpers", [])
    compile_ahead([scripted_job(cfg)])
    assert compiled._helpers == []
