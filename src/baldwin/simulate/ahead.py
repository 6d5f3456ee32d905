"""Compiling, in a second process, the kernels a command needs later, while this one works.

numba compiles on one core, and a cold `baldwin reproduce` spends most of its first minutes
compiling one population kernel per scenario and the scripted strategies its report plays. The
compiled code is shared through numba's on-disk cache, so a helper process can compile the kernels
needed next while this process compiles and runs the first: `compile_ahead` starts it, and every
kernel call waits first for a kernel the helper was asked for (simulate/compiled.py), then loads it
from the cache instead of compiling it a second time. The kernels and their results are the ones of
a cold run; only who compiles them changes.
"""

from __future__ import annotations

import atexit
import functools
import multiprocessing
import pickle
import select
import subprocess
import sys
from dataclasses import dataclass
from typing import Callable

import numpy as np

from baldwin.config import ScenarioConfig
from baldwin.sim.registry import world
from baldwin.simulate.compiled import Helper, expect, kernel_name, kernel_ready
from baldwin.simulate.lifetimes import layout_for, population_kernel, run_population, run_scripted


@dataclass(frozen=True)
class Job:
    """A kernel to compile, and how: `run()` calls it once, as its caller will, on a tiny input."""

    kernel: Callable
    """The numba dispatcher."""
    run: Callable[[], None]
    """Picklable (the helper is a new process): a module-level function or a partial of one."""


def population_job(cfg: ScenarioConfig) -> Job:
    """The kernel `run_population(cfg, ...)` calls, on one thread or several."""
    return Job(population_kernel(cfg), functools.partial(_one_lifetime, cfg))


def scripted_job(cfg: ScenarioConfig) -> Job:
    """The kernel of the scripted strategies (`run_scripted`), which play alone: the first, on seed 0."""
    lone = cfg.model_copy(update={"robots": None})
    return Job(world(lone).kernels(lone).scripted, functools.partial(run_scripted, lone, 0, None, np.array([0]), False))


def compile_ahead(jobs: list[Job]) -> bool:
    """Start one process that compiles, in order, the kernels of `jobs` not yet cached; whether it did.

    Does nothing on one core, or when every kernel is cached already. The helper is a fresh
    interpreter (`python -c`), not a multiprocessing child: a spawned child would first run the
    caller's own main script again, as Python's spawn does for a script without a `__main__` guard.
    It is stopped when this process exits.
    """
    if (multiprocessing.cpu_count() or 1) < 2:
        return False
    waiting = {kernel_name(job.kernel): job.run for job in jobs if not kernel_ready(job.kernel)}
    if not waiting:
        return False
    process = subprocess.Popen([sys.executable, "-c", HELPER], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                               stderr=subprocess.DEVNULL, bufsize=0)  # unbuffered: poll() sees every report
    request = memoryview(pickle.dumps(sys.path) + pickle.dumps(list(waiting.items())))
    try:
        while request:
            request = request[process.stdin.write(request):]
        process.stdin.close()
    except OSError:  # it died at once: the caller compiles for itself
        process.kill()
        return False
    atexit.register(_stop, process)
    expect(Helper(Reports(process.stdout), set(waiting)))
    return True


HELPER = "import pickle, sys; sys.path[:0] = pickle.load(sys.stdin.buffer); " \
         "from baldwin.simulate.ahead import serve; serve(pickle.load(sys.stdin.buffer))"
"""The helper's program: the caller's import path, then its jobs, from its standard input."""


def serve(jobs: list[tuple[str, Callable[[], None]]]) -> None:
    """The helper: compile each kernel by running it once, and report its name on a line."""
    for name, run in jobs:
        run()
        sys.stdout.write(name + "\n")
        sys.stdout.flush()


class Reports:
    """The helper's reports, read as a pipe's end: `poll()` without waiting, `recv()` a kernel's name
    (EOFError once the helper has stopped)."""

    def __init__(self, stream):
        self._stream = stream

    def poll(self) -> bool:
        return bool(select.select([self._stream], [], [], 0)[0])

    def recv(self) -> str:
        line = self._stream.readline()
        if not line:
            raise EOFError("the compile-ahead helper stopped")
        return line.decode().strip()


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.kill()
        process.wait()


def _one_lifetime(cfg: ScenarioConfig) -> None:
    run_population(cfg, layout_for(cfg).random(0, 1), np.array([0]), parallel=False)
