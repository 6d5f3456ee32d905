"""Re-measure the times the README states, cold (an empty numba cache) and warm, and say on what.

    python scripts/readme_times.py                 # single lifetimes and reproduce --scale quick
    python scripts/readme_times.py --line-one      # also README line 1 from a fresh clone, and again compiled (minutes)

Cold: numba's cache in a new empty directory (NUMBA_CACHE_DIR), so every kernel a command needs is
compiled (or, for a single lifetime, answered by the reference while it is not). Warm: the same
command again with that cache. `--line-one` clones the checkout, makes a fresh venv and times
`pip install . && baldwin reproduce` with an empty cache, as a newcomer runs it, then the full
reproduce again with the cache that run filled. Prints the machine
(cores, CPU model, load average before each command) and one line per measurement.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from baldwin.cli.scripts import Parser, run
from baldwin.experiments.bench import machine

ROOT = Path(__file__).resolve().parents[1]


def timed(command: list[str], cache: Path, cwd: Path | None = None, shell: bool = False) -> float:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    start = time.perf_counter()
    done = subprocess.run(" ".join(command) if shell else command, cwd=cwd, env=env, shell=shell,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed: {done.stderr.strip().splitlines()[-1:]}")
    return time.perf_counter() - start


def cold_and_warm(label: str, command: list[str], work: Path, output: Path | None = None,
                  warm_cache: Path | None = None) -> Path:
    """`command` with an empty cache, then again with `warm_cache` or else the cache the first run
    filled (`output` removed between, so the second run does the work again instead of resuming).
    Returns the cold run's cache."""
    cache = Path(tempfile.mkdtemp(dir=work))
    load = os.getloadavg()[0]
    cold = timed(command, cache, cwd=work)
    if output is not None:
        shutil.rmtree(output)
    warm = timed(command, warm_cache or cache, cwd=work)
    print(f"{label}: cold {cold:.1f} s, warm {warm:.1f} s (load average {load:.1f} before)", flush=True)
    return cache


def main() -> None:
    parser = Parser(prog="scripts/readme_times.py", description=__doc__.splitlines()[0])
    parser.add_argument("--line-one", action="store_true", help="also README line 1 from a fresh clone")
    args = parser.parse_args()
    print(f"machine: {machine()}", flush=True)
    baldwin = [sys.executable, "-m", "baldwin"]
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        compiled = cold_and_warm("reproduce --scale quick", [*baldwin, "reproduce", "--scale", "quick", "--quiet", "--out",
                                                              "quick"], work, output=work / "quick")
        for scenario in ("a", "b"):  # warm: with the kernels reproduce compiled (a cold one is answered uncompiled)
            cold_and_warm(f"simulate {scenario} --seed 1000 --json", [*baldwin, "simulate", scenario, "--seed", "1000", "--json"],
                          work, warm_cache=compiled)
        if args.line_one:
            clone = work / "clone"
            subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
            line = ["python3 -m venv .venv && . .venv/bin/activate && pip install -q . && baldwin reproduce --quiet"]
            load = os.getloadavg()[0]
            seconds = timed(line, work / "line-one-cache", cwd=clone, shell=True)
            print(f"README line 1 from a fresh clone (pip install, compile, full reproduce): {seconds / 60:.1f} min "
                  f"(load average {load:.1f} before)", flush=True)
            load = os.getloadavg()[0]
            warm = timed([". .venv/bin/activate && baldwin reproduce --quiet --out warm"], work / "line-one-cache", cwd=clone,
                         shell=True)
            print(f"full reproduce, compiled (the same again into a new directory): {warm:.0f} s "
                  f"(load average {load:.1f} before)", flush=True)


if __name__ == "__main__":
    run(main)
