"""The guarantees of docs/guarantees.md under real faults: two processes on one run directory, a
killed owner, read-only media and a full disk (small tmpfs mounts where the machine allows them)."""

from __future__ import annotations

import contextlib
import csv
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from baldwin.store.lock import OWNER_NAME
from baldwin.store import STORE_NAME
from contract import TINY_A, check_one_line_failure, fresh_copy, run_cli, snapshot

LONG = ["a", "--trials", "3", "--generations", "400", "--population", "60", "--quiet"]
"""A campaign of minutes: it is still running whenever a test needs it to be."""


def baldwin(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "baldwin", *args], capture_output=True, text=True, timeout=600, **kw)


def one_line_refusal(run: subprocess.CompletedProcess) -> str:
    lines = run.stderr.splitlines()
    assert run.returncode == 2 and len(lines) == 1 and "Traceback" not in run.stderr, run.stderr
    return lines[0]


def wait_for(condition, seconds: float = 120.0) -> None:
    deadline = time.time() + seconds
    while not condition():
        assert time.time() < deadline, "timed out"
        time.sleep(0.05)


def stored(store: Path, query: str):
    """The one value a query gives, read without writing."""
    db = sqlite3.connect(f"file:{store}?mode=ro", uri=True)
    try:
        return db.execute(query).fetchone()[0]
    finally:
        db.close()


def quick_check(store: Path) -> str:
    return stored(store, "PRAGMA quick_check")


def test_a_second_owner_is_refused_and_a_killed_owners_lock_is_taken_over(tmp_path):
    run_dir = tmp_path / "busy"
    first = subprocess.Popen([sys.executable, "-m", "baldwin", "evolve", *LONG, "--out", str(run_dir)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        wait_for(lambda: (run_dir / OWNER_NAME).exists() or first.poll() is not None)
        for args in (["evolve", *LONG, "--out", str(run_dir)], ["test", str(run_dir)]):
            line = one_line_refusal(baldwin(*args))
            assert f"is in use by pid {first.pid} on {socket.gethostname()}" in line and "started" in line, line
        assert first.poll() is None, "the first evolve stopped while a second one was refused"
    finally:
        os.killpg(first.pid, signal.SIGKILL)  # the lock dies with its holder; its owner record stays behind
        first.wait()
    assert (run_dir / OWNER_NAME).exists()
    # the next command takes the directory over at once: `test` now says what is wrong with the run itself
    line = one_line_refusal(baldwin("test", str(run_dir)))
    assert "evolution is not complete" in line, line
    assert not (run_dir / OWNER_NAME).exists() and quick_check(run_dir / STORE_NAME) == "ok"


@contextlib.contextmanager
def mount(*args: str):
    """`mount ARGS`, unmounted afterwards; skips the test (with the reason) where mounting is not allowed."""
    target = args[-1]
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs or a read-only view needs root and mount(8)")
    done = subprocess.run(["mount", *args], capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"this machine does not allow mounts: {done.stderr.strip()}")
    try:
        yield Path(target)
    finally:
        subprocess.run(["umount", "-l", target], check=False)


@contextlib.contextmanager
def read_only_view(source: Path, view: Path):
    """`view` shows `source` read-only: a read-only bind mount as root (chmod does not stop root),
    plain permissions otherwise."""
    view.mkdir()
    if os.geteuid() != 0:
        shutil.rmtree(view)
        shutil.copytree(source, view)
        for path in [view, *view.rglob("*")]:
            path.chmod(path.stat().st_mode & ~0o222)
        try:
            yield view
        finally:
            for path in [view, *view.rglob("*")]:
                path.chmod(path.stat().st_mode | 0o200)
        return
    with mount("--bind", str(source), str(view)):
        remount = subprocess.run(["mount", "-o", "remount,bind,ro", str(view)], capture_output=True, text=True)
        if remount.returncode != 0:
            pytest.skip(f"this machine does not allow a read-only remount: {remount.stderr.strip()}")
        yield view


def test_a_run_on_read_only_media_is_readable_and_writers_say_they_must_write(pristine, tmp_path):
    source = fresh_copy(pristine, tmp_path / "source")
    with read_only_view(source, tmp_path / "ro") as ro:
        out = tmp_path / "outputs"
        out.mkdir()
        before = snapshot(source)
        for args in (["export-genome", str(ro / "run"), "--out", str(out / "e.json")],
                     ["replay", str(ro / "run"), "--out", str(out / "r.html")],
                     ["simulate", str(ro / "tiny.toml"), "--genome", str(out / "e.json"), "--json"]):
            outcome = run_cli(args, out)
            assert outcome.code == 0, outcome.stderr
        for args, expect in ((["test", str(ro / "run"), "--seeds", "1000-1001"], "`baldwin test` writes into the run"),
                             (["evolve", str(ro / "tiny.toml"), "--out", str(ro / "run"), "--trials", "1",
                               "--generations", "2", "--population", "5", "--quiet"], "`baldwin evolve` writes"),
                             (["report", str(ro / "run")], "cannot create directory")):
            outcome = run_cli(args, out)
            check_one_line_failure(outcome, {})
            assert expect in outcome.stderr, outcome.stderr
        assert snapshot(source) == before


def test_a_store_left_in_wal_mode_is_readable_on_read_only_media(pristine, tmp_path):
    """A writer killed mid-run leaves its store in WAL mode, unsealed; read-only media cannot hold
    the -shm file a WAL reader needs, so the reader falls back to SQLite's immutable mode."""
    source = fresh_copy(pristine, tmp_path / "source")
    (source / "run" / (STORE_NAME + ".sha256")).unlink()
    db = sqlite3.connect(source / "run" / STORE_NAME)
    assert db.execute("PRAGMA journal_mode=WAL").fetchone()[0] == "wal"
    db.close()
    with read_only_view(source, tmp_path / "ro") as ro:
        outcome = run_cli(["export-genome", str(ro / "run"), "--out", str(tmp_path / "e.json")], tmp_path)
        assert outcome.code == 0, outcome.stderr


def test_a_full_disk_stops_evolve_with_one_line_and_the_run_resumes_exactly(tmp_path):
    args = ["evolve", "a", "--trials", "1", "--generations", "8", "--population", "60", "--seed", "4", "--quiet"]
    assert run_cli([*args, "--out", str(tmp_path / "reference")], tmp_path).code == 0
    (tmp_path / "disk").mkdir()
    # half of what the whole run writes, so that the disk fills between generations
    size_k = max(64, sum(f.stat().st_size for f in (tmp_path / "reference").iterdir()) // 2048)
    with mount("-t", "tmpfs", "-o", f"size={size_k}k", "tmpfs", str(tmp_path / "disk")) as disk:
        outcome = run_cli([*args, "--out", str(disk / "run")], tmp_path)
        check_one_line_failure(outcome, snapshot(disk))
        assert ("disk is full" in outcome.stderr or "No space left" in outcome.stderr), outcome.stderr
        store = disk / "run" / STORE_NAME
        assert quick_check(store) == "ok" and 0 < stored(store, "SELECT COUNT(*) FROM generations") < 8, "the full disk did not land mid-run"
        rows = list(csv.reader((disk / "run" / "generations.csv").open()))
        assert rows[0][0] == "trial" and all(len(r) == 6 for r in rows)  # whole, never half-written
        (tmp_path / "tiny.toml").write_text(TINY_A)
        page = run_cli(["replay", "tiny.toml", "--out", str(disk / "r.html")], tmp_path)
        check_one_line_failure(page, snapshot(disk))
        assert "No space left" in page.stderr and not (disk / "r.html").exists(), page.stderr
        subprocess.run(["mount", "-o", "remount,size=64m", str(disk)], check=True)
        resumed = run_cli([*args, "--out", str(disk / "run")], tmp_path)
        assert resumed.code == 0, resumed.stderr
        assert dump(disk / "run") == dump(tmp_path / "reference")
        assert (disk / "run" / "generations.csv").read_bytes() == (tmp_path / "reference" / "generations.csv").read_bytes()


def test_a_full_disk_stops_test_and_replay_with_nothing_half_written(pristine, tmp_path):
    (tmp_path / "disk").mkdir()
    with mount("-t", "tmpfs", "-o", "size=16m", "tmpfs", str(tmp_path / "disk")) as disk:
        sandbox = fresh_copy(pristine, disk / "sandbox")
        filler = disk / "filler"
        with filler.open("wb", buffering=0) as handle:  # fill the disk, then leave room for the owner record, no more
            with contextlib.suppress(OSError):
                while True:
                    handle.write(b"\0" * 4096)
        os.truncate(filler, filler.stat().st_size - 12 * 1024)
        before = snapshot(sandbox)
        for args in (["test", "fresh", "--seeds", "1000-1030"], ["replay", "t.npz", "--out", "r.html"],
                     ["plot-lifetime", "t.npz", "--out", "p.png"]):
            outcome = run_cli(args, sandbox)
            check_one_line_failure(outcome, snapshot(sandbox))
            assert "free some space" in outcome.stderr or "No space left on device" in outcome.stderr, outcome.stderr
        after = snapshot(sandbox)
        assert "r.html" not in after and "p.png" not in after
        assert "fresh/tests.csv" not in after and after["t.npz"] == before["t.npz"]
        filler.unlink()  # space freed: the store is sound, holds no half of a cohort, and the test resumes
        assert quick_check(sandbox / "fresh" / STORE_NAME) == "ok"
        assert stored(sandbox / "fresh" / STORE_NAME, "SELECT COUNT(*) FROM tests") == 0
        assert run_cli(["test", "fresh", "--seeds", "1000-1030"], sandbox).code == 0
        assert len((sandbox / "fresh" / "tests.csv").read_text().splitlines()) == 1 + 2 * 31


def test_a_command_refused_on_a_full_disk_leaves_no_directory_it_made(pristine, tmp_path):
    calibrate = ["calibrate", "tiny.toml", "--out", "cal", "--trials", "1", "--campaign-trials", "1", "--generations",
                 "2", "--population", "5", "--noise-repeats", "0"]
    (tmp_path / "disk").mkdir()
    with mount("-t", "tmpfs", "-o", "size=4m", "tmpfs", str(tmp_path / "disk")) as disk:
        shutil.copytree(pristine / "run", disk / "run")
        (disk / "tiny.toml").write_text(TINY_A)
        with (disk / "filler").open("wb", buffering=0) as handle, contextlib.suppress(OSError):
            while True:
                handle.write(b"\0" * 4096)
        before = snapshot(disk)
        for args in (["evolve", "tiny.toml", "--out", "new/run", "--population", "5", "--generations", "2", "--quiet"],
                     calibrate, ["report", "run"]):
            outcome = run_cli(args, disk)
            check_one_line_failure(outcome, snapshot(disk))
            assert "No space left on device" in outcome.stderr or "disk is full" in outcome.stderr, outcome.stderr
            assert snapshot(disk) == before, f"{args} left {sorted(set(snapshot(disk)) - set(before))}"
        os.truncate(disk / "filler", (disk / "filler").stat().st_size - 48 * 1024)  # room for a study's first pages
        outcome = run_cli(calibrate, disk)  # Optuna's SQLite error is one line too, and the study resumes
        check_one_line_failure(outcome, snapshot(disk))
        assert "disk is full" in outcome.stderr or "No space left on device" in outcome.stderr, outcome.stderr
        (disk / "filler").unlink()
        assert run_cli(calibrate, disk).code == 0


def dump(directory: Path) -> dict:
    db = sqlite3.connect(directory / STORE_NAME)
    try:
        return {t: db.execute(f"SELECT * FROM {t} ORDER BY 1, 2").fetchall()
                for t in ("meta", "individuals", "generations", "ga_state")}
    finally:
        db.close()


@pytest.mark.parametrize("args", [["test", "run", "--seeds", "0-95000000"],
                                  ["reproduce", "--scale", "quick", "--campaign-seeds", "0-90000000", "--out", "huge"]])
def test_a_huge_seed_list_is_refused_under_an_address_space_limit(pristine, tmp_path, args):
    """Under `ulimit -v 2500000` a seed list that fits half the machine but not this process is refused
    from its range's ends, in one line, before one seed is listed or a file written."""
    import resource

    shutil.copytree(pristine / "run", tmp_path / "run")
    before = snapshot(tmp_path)
    limit = 2_500_000 * 1024
    done = baldwin(*args, cwd=tmp_path, preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit)))
    line = one_line_refusal(done)
    assert "seeds) needs about" in line and "give fewer seeds" in line, line
    assert snapshot(tmp_path) == before


def test_every_test_docs_guarantees_names_exists():
    """docs/guarantees.md names the tests that hold each guarantee (`file.py::test_name`): each exists."""
    import re

    root = Path(__file__).resolve().parent
    named = re.findall(r"`(test_[a-z0-9_]+\.py)::(test_[a-z0-9_]+)`", (root.parent / "docs" / "guarantees.md").read_text())
    assert len(named) >= 10
    for file, name in named:
        assert re.search(rf"^def {name}\(", (root / file).read_text(), re.M), f"{file}::{name} does not exist"
