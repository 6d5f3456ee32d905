"""The Ray backend on a real local Ray: same results as threads, lost workers retried, resume."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

ray = pytest.importorskip("ray")

from baldwin import rng  # noqa: E402
from baldwin.backends.local import ThreadsBackend  # noqa: E402
from baldwin.backends.ray_backend import RayBackend  # noqa: E402
from baldwin.config import load_scenario  # noqa: E402
from baldwin.evolve.campaign import evaluate_pairs  # noqa: E402
from baldwin.evolve.genome import LAYOUT_A  # noqa: E402
from baldwin.evolve.runners import warm_up_kernels  # noqa: E402
from baldwin.store import STORE_NAME  # noqa: E402


@pytest.fixture(scope="module")
def backend():
    os.environ.pop("RAY_ADDRESS", None)
    runner = RayBackend(warm_up=warm_up_kernels)
    yield runner
    runner.close()


def running_task_pids() -> list[int]:
    """Ray workers executing a task: Ray titles them 'ray::_run_task'."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if (entry / "cmdline").read_bytes().startswith(b"ray::_run_task"):
                    pids.append(int(entry.name))
            except OSError:
                pass
    return pids


def test_private_local_ray_has_no_dashboard_and_requires_its_token(backend):
    """Ray resolves a loopback node address to the host's reachable one by design, so its core
    servers cannot be confined to 127.0.0.1; no dashboard is started, and the private cluster
    accepts only callers holding its authentication token (docs/ray.md)."""
    from ray._private.authentication.authentication_utils import is_token_auth_enabled

    node = ray._private.worker.global_worker.node
    assert not node.address_info.get("webui_url")
    assert is_token_auth_enabled()


def test_chunks_hold_tens_of_genomes(backend):
    sizes = [s.stop - s.start for s in backend.chunks(100)]
    assert sum(sizes) == 100 and min(sizes) >= 10 and len(sizes) >= 2


def test_a_lost_worker_is_retried_and_the_result_is_identical(backend):
    cfg = load_scenario("a")
    genomes = LAYOUT_A.random(rng.derive_key("ray-test"), 1600)
    seeds = np.arange(1600) + 7
    expected = evaluate_pairs(cfg, genomes, seeds, ThreadsBackend())
    killed = []

    def kill_one_worker():
        deadline = time.time() + 60
        while time.time() < deadline and not killed:
            pids = running_task_pids()
            if pids:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])
            time.sleep(0.05)

    killer = threading.Thread(target=kill_one_worker)
    killer.start()
    got = evaluate_pairs(cfg, genomes, seeds, backend)
    killer.join()
    assert killed, "no Ray worker was seen running a task"
    assert np.array_equal(got.fitness, expected.fitness) and np.array_equal(got.counts, expected.counts)


def test_a_task_lost_past_its_retries_is_one_line():
    """When every retry's worker dies too, the generation ends in one line saying so (no traceback)."""
    from types import SimpleNamespace

    from baldwin.backends.ray_backend import RayBackend
    from baldwin.errors import BaldwinError

    def lost(refs):
        raise ray.exceptions.WorkerCrashedError()

    backend = RayBackend.__new__(RayBackend)  # no cluster: Ray's own retries are tested above
    backend.ray = SimpleNamespace(get=lost, exceptions=ray.exceptions)
    backend._remote = SimpleNamespace(remote=lambda fn, chunk: chunk)
    with pytest.raises(BaldwinError, match=r"^Ray lost a task: its worker or node died \(WorkerCrashedError.*rerun the command") as err:
        backend.map(len, [[1], [2]])
    assert "\n" not in str(err.value)


def dump(directory: Path) -> dict:
    db = sqlite3.connect(directory / STORE_NAME)
    tables = {t: db.execute(f"SELECT * FROM {t} ORDER BY 1, 2").fetchall() for t in ("individuals", "generations", "ga_state")}
    db.close()
    return tables


def test_ray_campaign_killed_and_resumed_equals_threads(tmp_path):
    args = ["a", "--trials", "2", "--generations", "4", "--population", "40", "--seed", "9", "--quiet"]
    env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}
    base = [sys.executable, "-m", "baldwin", "evolve", *args]
    subprocess.run([*base, "--out", str(tmp_path / "threads")], check=True, capture_output=True, env=env)
    ray_out = tmp_path / "ray"
    proc = subprocess.Popen([*base, "--backend", "ray", "--out", str(ray_out)], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    committed = 0
    while time.time() < deadline and proc.poll() is None:
        if (ray_out / STORE_NAME).exists():
            try:
                committed = sqlite3.connect(ray_out / STORE_NAME).execute("SELECT COUNT(*) FROM generations").fetchone()[0]
            except sqlite3.OperationalError:
                committed = 0
        if committed >= 1:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 1 <= committed < 8, f"the kill did not land mid-run ({committed} generations committed)"
    done = subprocess.run([*base, "--backend", "ray", "--out", str(ray_out)], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert dump(ray_out) == dump(tmp_path / "threads")
    assert (ray_out / "generations.csv").read_bytes() == (tmp_path / "threads" / "generations.csv").read_bytes()


def test_without_ray_the_backend_says_how_to_install(tmp_path):
    fake = tmp_path / "fake" / "ray"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("raise ImportError('no ray here')\n")
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "fake"))
    run = subprocess.run([sys.executable, "-m", "baldwin", "evolve", "a", "--backend", "ray", "--out", str(tmp_path / "x"),
                          "--trials", "1", "--generations", "1", "--population", "10"],
                         capture_output=True, text=True, env=env)
    assert run.returncode == 2 and 'pip install "baldwin-erl[ray]"' in run.stderr and "Traceback" not in run.stderr
