"""Measure the environments' first use: `gym.make(id)`, `reset()` and one `step()` in a new process,
cold (an empty numba cache: the kernels' source answers while a helper compiles them) and warm (the
kernels cached), and how long a cold env takes to go on compiled.

    python scripts/env_first_use.py             # cold and warm first reset+step of each env id
    python scripts/env_first_use.py --switch    # also: seconds and decisions until a cold env runs compiled (minutes)

Each time is the whole process, interpreter start and `import baldwin` included, as a user's
script meets it; prints the machine (cores, CPU model, load average before each measurement).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from baldwin.experiments.bench import machine

IDS = ("baldwin/ForagingA-v0", "baldwin/ColorsB-v0")
FIRST = """
import sys
import gymnasium as gym
import baldwin
env = gym.make(sys.argv[1])
env.reset(seed=1000)
env.step(env.action_space.sample())
"""
FILL = "from baldwin.envs import first_use; first_use.WORLD_A._warm(); first_use.WORLD_B._warm()"
SWITCH = """
import sys, time
start = time.perf_counter()
import gymnasium as gym
import baldwin
from baldwin.envs import first_use
env = gym.make(sys.argv[1])
env.reset(seed=1000)
functions = first_use.WORLD_A if "Foraging" in sys.argv[1] else first_use.WORLD_B
decisions = 0
while not functions._ready:
    *_, terminated, truncated, _ = env.step(env.action_space.sample())
    decisions += 1
    if terminated or truncated:
        env.reset()
print(f"{time.perf_counter() - start:.0f} s, {decisions} decisions")
"""


def run(code: str, cache: Path, *args: str) -> tuple[float, str]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", code, *args], env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(args) or code[:40]} failed: {done.stderr.strip().splitlines()[-1:]}")
    return time.perf_counter() - start, done.stdout.strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--switch", action="store_true", help="also time a cold env until it runs compiled")
    args = parser.parse_args()
    print(f"machine: {machine()}", flush=True)
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        warm_cache = work / "warm"
        run(FILL, warm_cache)
        for env_id in IDS:
            load = os.getloadavg()[0]
            cold = run(FIRST, Path(tempfile.mkdtemp(dir=work)), env_id)[0]
            warm = min(run(FIRST, warm_cache, env_id)[0] for _ in range(2))
            print(f"{env_id} first reset+step: cold {cold:.1f} s, warm {warm:.1f} s (load average {load:.1f} before)",
                  flush=True)
        if args.switch:
            for env_id in IDS:
                load = os.getloadavg()[0]
                said = run(SWITCH, Path(tempfile.mkdtemp(dir=work)), env_id)[1]
                print(f"{env_id} cold, compiled from: {said} (load average {load:.1f} before)", flush=True)


if __name__ == "__main__":
    main()
