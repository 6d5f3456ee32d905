"""The world functions the environments call, answering from the first call.

numba compiles an env's kernels in tens of seconds; with an empty cache a first `reset()` would
wait that long. So an env's first decisions run its kernels' own source in the interpreter
(sim/interpreted.py: the same arithmetic on the same state, bit for bit) while a helper process
compiles the kernels into numba's cache (simulate/ahead.py); the step after the helper reports them,
the env goes on with the compiled kernels, on the same world records. With the kernels cached, the
env is compiled from its first call. On one core there is no helper: the env compiles here, once,
and says so in one line.
"""

from __future__ import annotations

import functools
import sys
from typing import Callable

import numpy as np

from baldwin.config import load_scenario
from baldwin.sim import scenario_a, scenario_b, vector
from baldwin.sim.interpreted import interpreted
from baldwin.simulate import compiled
from baldwin.simulate.ahead import Job, compile_ahead

COMPILE_S = 60
"""About how long one world's env kernels take to compile on the 2-core machine (s): 63 s measured at load 5."""


class WorldFunctions:
    """The kernels of one world's envs by name (`start`, `step`, `observe`, ...): attributes that
    call the compiled kernel once it is ready, and its interpreted twin until then."""

    def __init__(self, env_id: str, warm: Callable[[], None], **kernels):
        self.env_id = env_id
        self._warm = warm
        self._kernels = kernels
        self._ready: bool | None = None  # None: not asked yet
        self._use(interpreted=False)

    def _use(self, interpreted: bool) -> None:
        for name, kernel in self._kernels.items():
            setattr(self, name, _interpreted(kernel) if interpreted else kernel)

    def prepare(self) -> None:
        """Before an env's first call: compiled kernels where all are ready, else the interpreter while
        a helper compiles them (or, with no helper, a compile here, announced)."""
        if self._ready is not None:
            return
        kernels = list(self._kernels.values())
        if all(compiled.kernel_ready(k) for k in kernels):
            self._ready = True
        elif compile_ahead([Job(k, self._warm) for k in kernels]):
            self._ready = False
            self._use(interpreted=True)
        else:
            self._compile_here()

    def poll(self) -> None:
        """Switch to the compiled kernels once the helper has reported them all."""
        if self._ready is False and not any(compiled.pending(k) for k in self._kernels.values()):
            if all(compiled.kernel_ready(k) for k in self._kernels.values()):
                self._ready = True
                self._use(interpreted=False)
            else:  # the helper stopped before it had compiled them
                self._compile_here()

    def _compile_here(self) -> None:
        sys.stderr.write(f"baldwin: compiling the kernels of {self.env_id} once (about {COMPILE_S} s; cached for later runs)\n")
        sys.stderr.flush()
        self._warm()
        self._ready = True
        self._use(interpreted=False)


@functools.cache
def _interpreted(kernel) -> Callable:
    return interpreted(kernel)


def _warm_a() -> None:
    """Compile A's env kernels by calling them as ForagingAEnv and its vector env do (the same types)."""
    functions = _compiling_here(WORLD_A)
    params = scenario_a.params_a(load_scenario("a"))
    worlds = functions.start(params, np.uint64(1))
    ticks = functions.step(worlds, params, 0)
    functions.reward(params[0], float(worlds[0]["battery"]), float(worlds[0]["battery"]), ticks)
    functions.observe(worlds[0], params[0], np.empty(3))
    many = np.zeros(2, dtype=scenario_a.WORLD_A)
    many[:] = worlds[0]
    obs = np.zeros((2, 3))
    functions.observe_worlds(many, params, obs)
    functions.step_worlds(many, params, np.zeros(2, dtype=np.int64), np.ones(2, dtype=np.bool_), obs, np.zeros(2),
                          np.zeros(2, dtype=np.int64))


def _warm_b() -> None:
    """Compile B's env kernels by calling them as ColorsBEnv and its vector env do (the same types)."""
    functions = _compiling_here(WORLD_B)
    params = scenario_b.params_b(load_scenario("b"))
    worlds = functions.start(params, np.uint64(1))
    functions.step(worlds, params, 0, 0)
    functions.observe(worlds[0], params[0], 0.0, np.empty(5))
    many = np.zeros(2, dtype=scenario_b.WORLD_B)
    many[:] = worlds[0]
    obs, average = np.zeros((2, 5)), np.zeros(2)
    functions.observe_worlds(many, params, average, obs)
    functions.step_worlds(many, params, np.zeros((2, 2), dtype=np.int64), np.ones(2, dtype=np.bool_), average, obs,
                          np.zeros(2), np.zeros(2, dtype=np.int64))


def _compiling_here(functions: WorldFunctions) -> WorldFunctions:
    functions._ready = True
    functions._use(interpreted=False)
    return functions


WORLD_A = WorldFunctions("baldwin/ForagingA-v0", _warm_a, start=scenario_a.start_world_a,
                         step=scenario_a.step_world_a, observe=scenario_a.observe_a, reward=scenario_a.reward_a,
                         observe_worlds=vector.observe_worlds_a, step_worlds=vector.step_worlds_a)
WORLD_B = WorldFunctions("baldwin/ColorsB-v0", _warm_b, start=scenario_b.start_world_b,
                         step=scenario_b.step_world_b, observe=scenario_b.observe_b,
                         observe_worlds=vector.observe_worlds_b, step_worlds=vector.step_worlds_b)
