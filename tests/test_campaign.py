"""Campaigns through the CLI: the store, generations.csv, resume after SIGKILL, backends, refusals."""

from __future__ import annotations

import csv
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pytest

from baldwin.config import load_scenario
from baldwin.evolve.campaign import CampaignConfig, training_seeds
from baldwin.evolve.genome import LAYOUT_A
from baldwin.simulate import count_names, run_population
from baldwin.store import STORE_NAME, Store


def evolve(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "baldwin", "evolve", *args, "--quiet"], capture_output=True,
                          text=True, timeout=600, **kw)


def dump(directory) -> dict:
    db = sqlite3.connect(directory / STORE_NAME)
    tables = {t: db.execute(f"SELECT * FROM {t} ORDER BY 1, 2").fetchall()
              for t in ("meta", "individuals", "generations", "ga_state")}
    db.close()
    return tables


SMALL = ["--trials", "2", "--generations", "4", "--population", "12", "--seed", "3"]


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_tiny_campaign_writes_store_and_csv(tmp_path, scenario):
    run = evolve(scenario, *SMALL, "--out", str(tmp_path / "run"))
    assert run.returncode == 0, run.stderr
    rows = list(csv.DictReader((tmp_path / "run" / "generations.csv").open()))
    assert list(rows[0]) == ["trial", "generation", "max_fitness", "mean_fitness", "min_fitness", "success_rate"]
    assert [(r["trial"], r["generation"]) for r in rows] == [(str(t), str(g)) for t in (1, 2) for g in (1, 2, 3, 4)]
    for r in rows:
        assert float(r["min_fitness"]) <= float(r["mean_fitness"]) <= float(r["max_fitness"])
        assert 0.0 <= float(r["success_rate"]) <= 1.0
    tables = dump(tmp_path / "run")
    assert len(tables["individuals"]) == 2 * 4 * 12
    # the best fitness never drops: elites are kept and, on the fixed training arena, score the same
    best = [float(r["max_fitness"]) for r in rows]
    assert best[:4] == sorted(best[:4]) and best[4:] == sorted(best[4:])


def test_threads_and_serial_give_identical_stores(tmp_path):
    a = evolve("a", *SMALL, "--out", str(tmp_path / "threads"), "--backend", "threads")
    b = evolve("a", *SMALL, "--out", str(tmp_path / "serial"), "--backend", "serial")
    assert a.returncode == b.returncode == 0
    assert dump(tmp_path / "threads") == dump(tmp_path / "serial")


def committed_generations(directory) -> int:
    if not (directory / STORE_NAME).exists():
        return 0
    db = sqlite3.connect(directory / STORE_NAME)
    try:
        return db.execute("SELECT COUNT(*) FROM generations").fetchone()[0]
    except sqlite3.OperationalError:  # killed before the schema was written
        return 0
    finally:
        db.close()


def test_resume_after_sigkill_is_bit_identical(tmp_path):
    """Kill a real run three times — each soon after it committed a new generation, so the kill
    lands inside the next one — resume it, and compare every stored value with an uninterrupted run."""
    args = ["a", "--trials", "2", "--generations", "8", "--population", "60", "--seed", "5"]
    assert evolve(*args, "--out", str(tmp_path / "ref")).returncode == 0
    killed = tmp_path / "killed"
    seen = []
    for extra_delay in (0.0, 0.15, 0.3):
        before = committed_generations(killed)
        proc = subprocess.Popen([sys.executable, "-m", "baldwin", "evolve", *args, "--quiet", "--out", str(killed)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = time.time() + 120
        while committed_generations(killed) <= before and proc.poll() is None and time.time() < deadline:
            time.sleep(0.02)
        time.sleep(extra_delay)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        seen.append(committed_generations(killed))
    assert all(0 < n < 16 for n in seen) and seen == sorted(seen), f"kills did not land mid-run: {seen}"
    done = evolve(*args, "--out", str(killed))
    assert done.returncode == 0, done.stderr
    assert dump(killed) == dump(tmp_path / "ref")
    assert (killed / "generations.csv").read_bytes() == (tmp_path / "ref" / "generations.csv").read_bytes()


def test_cmaes_resumes_after_sigkill_to_the_same_bytes(tmp_path):
    """CMA-ES's state is rebuilt from the stored generations on resume (evolve/optimizers.py): a run
    killed mid-generation and resumed ends with an uninterrupted run's store."""
    args = ["a", "--optimizer", "cmaes", "--trials", "2", "--generations", "6", "--population", "20", "--seed", "5"]
    assert evolve(*args, "--out", str(tmp_path / "ref")).returncode == 0
    killed = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "baldwin", "evolve", *args, "--quiet", "--out", str(killed)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while committed_generations(killed) < 3 and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 0 < committed_generations(killed) < 12
    done = evolve(*args, "--out", str(killed))
    assert done.returncode == 0, done.stderr
    assert dump(killed) == dump(tmp_path / "ref")
    assert json.loads(dict(dump(killed)["meta"])["config"])["ga"]["optimizer"] == "cmaes"


def test_rerun_of_a_finished_run_changes_nothing(tmp_path):
    assert evolve("a", *SMALL, "--out", str(tmp_path / "r")).returncode == 0
    before = dump(tmp_path / "r")
    assert evolve("a", *SMALL, "--out", str(tmp_path / "r")).returncode == 0
    assert dump(tmp_path / "r") == before


def test_refusals_are_one_line_exit_2(tmp_path):
    assert evolve("a", *SMALL, "--out", str(tmp_path / "r")).returncode == 0
    other = SMALL[:-1] + ["4"]
    run = evolve("a", *other, "--out", str(tmp_path / "r"))
    assert run.returncode == 2 and "campaign.seed (3 != 4)" in run.stderr and "Traceback" not in run.stderr
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "notes.txt").write_text("mine")
    run = evolve("a", *SMALL, "--out", str(tmp_path / "foreign"))
    assert run.returncode == 2 and "not empty" in run.stderr
    (tmp_path / "corrupt").mkdir()
    (tmp_path / "corrupt" / STORE_NAME).write_bytes(b"this is not sqlite" * 100)
    run = evolve("a", *SMALL, "--out", str(tmp_path / "corrupt"))
    assert run.returncode == 2 and "not a valid baldwin store" in run.stderr
    for bad, expect in [(["--population", "3"], "--population"), (["--trials", "0"], "--trials"),
                        (["--backend", "gpu"], "backend"), (["--training", "sometimes"], "--training")]:
        run = evolve("a", *SMALL, *bad, "--out", str(tmp_path / "x"))
        assert run.returncode == 2 and expect in run.stderr and len(run.stderr.strip().splitlines()) == 1, run.stderr


def test_reused_elite_results_equal_a_fresh_evaluation(tmp_path):
    """On the fixed training arena the stored results of every generation, elites included, are
    exactly what a fresh run of those genomes gives."""
    assert evolve("a", *SMALL, "--out", str(tmp_path / "r")).returncode == 0
    store = Store.read(tmp_path / "r")
    cfg = load_scenario("a")
    seeds = training_seeds(CampaignConfig(trials=2, generations=4, seed=3), "a", 1, 3)
    genomes, stored = store.generation(1, 3, LAYOUT_A.size, (4, len(count_names(cfg))), 0)
    fresh = run_population(cfg, genomes, seeds[0])
    assert np.array_equal(fresh.fitness, stored.fitness) and np.array_equal(fresh.ticks, stored.ticks)
