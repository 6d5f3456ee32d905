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

import functools
import multiprocessing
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


def compile_ahead(jobs: list[Job]) -> None:
    """Start one process that compiles, in order, the kernels of `jobs` not yet cached.

    Does nothing on one core, or when every kernel is cached already.
    """
    if (multiprocessing.cpu_count() or 1) < 2:
        return
    waiting = {kernel_name(job.kernel): job.run for job in jobs if not kernel_ready(job.kernel)}
    if not waiting:
        return
    context = multiprocessing.get_context("spawn")  # no fork of a process that may hold numba's threads
    reports, sender = context.Pipe(duplex=False)
    context.Process(target=_compile, args=(list(waiting.items()), sender), daemon=True,
                    name="baldwin-compile-ahead").start()
    sender.close()
    expect(Helper(reports, set(waiting)))


def _compile(jobs: list[tuple[str, Callable[[], None]]], sender) -> None:
    """The helper: compile each kernel by running it once, and report its name."""
    for name, run in jobs:
        run()
        sender.send(name)
    sender.close()


def _one_lifetime(cfg: ScenarioConfig) -> None:
    run_population(cfg, layout_for(cfg).random(0, 1), np.array([0]), parallel=False)
