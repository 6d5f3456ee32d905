"""Running baldwin leaves the caller's thread settings alone: numba's threading layer is never started
(its OpenMP runtime is torch's too, so starting it turns `torch.get_num_threads()` from 1 into the
core count), and with torch installed its thread count is the same after every entry point that runs
a kernel. The entry points run in a fresh interpreter, as in a user's process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

ENTRY_POINTS = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    try:
        import torch
    except ImportError:
        torch = None
    import gymnasium as gym
    import numba.np.ufunc.parallel as numba_parallel
    import baldwin
    from baldwin.backends.local import ThreadsBackend
    from baldwin.cli.app import app
    from baldwin.config import load_scenario
    from baldwin.evolve.genome import LAYOUT_A
    from baldwin.simulate import run_population, run_scripted

    before = torch.get_num_threads() if torch else None
    seen = {}

    def after(name):
        seen[name] = {"layer": bool(numba_parallel._is_initialized),
                      "torch": torch.get_num_threads() if torch else None}

    cfg = load_scenario("a")
    run_population(cfg, LAYOUT_A.random(1, 3), np.arange(1000, 1003, dtype=np.uint64), parallel=True)
    after("run_population(parallel=True)")
    run_scripted(cfg, 0, None, np.array([1000, 1001]), True)
    after("run_scripted(parallel=True)")
    ThreadsBackend(2)
    after("ThreadsBackend(2)")
    out = sys.argv[1]
    for args in (["evolve", "a", "--trials", "1", "--generations", "1", "--population", "6", "--backend", "threads",
                  "--out", out],
                 ["test", out, "--seeds", "1000-1001"],
                 ["simulate", "b", "--seed", "1000"]):
        try:
            app(args, standalone_mode=False)
        except SystemExit:
            pass
        after("baldwin " + args[0])
    for eid in ("baldwin/ForagingA-v0", "baldwin/ColorsB-v0"):
        env = gym.make(eid)
        env.reset(seed=1)
        env.step(env.action_space.sample())
        after(eid)
        vec = gym.make_vec(eid, num_envs=2, vectorization_mode="vector_entry_point")
        vec.reset(seed=1)
        vec.step(vec.action_space.sample())
        after(eid + " vector")
    print(json.dumps({"before": before, "seen": seen}))
    """
)


def test_no_entry_point_starts_numbas_threading_layer_or_moves_torchs_thread_count(tmp_path):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    env.pop("NUMBA_THREADING_LAYER", None)
    done = subprocess.run([sys.executable, "-c", ENTRY_POINTS, str(tmp_path / "run")], capture_output=True,
                          text=True, env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert len(report["seen"]) == 10
    started = [name for name, s in report["seen"].items() if s["layer"]]
    assert not started, f"numba's threading layer started by {started}"
    moved = [name for name, s in report["seen"].items() if s["torch"] != report["before"]]
    assert not moved, f"torch's thread count moved from {report['before']} by {moved}"
