"""Inputs checked by value, not only by shape: a trace whose values no lifetime of its scenario can
have, a store value that is not a number, lengths that are each in range but impossible together,
and calibrate budgets past their bounds are refused in one line naming what is wrong, before
anything is drawn, derived or written."""

from __future__ import annotations

import sqlite3
import subprocess
import sys

import numpy as np
import pytest

from baldwin.config import load_scenario
from baldwin.config.genome import LAYOUTS
from baldwin.errors import BaldwinError
from baldwin.simulate.trace import Trace, record


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    path = tmp_path_factory.mktemp("trace") / "t.npz"
    cfg = load_scenario("b")
    record(cfg, LAYOUTS["b"].random(3, 1)[0], 1003).save(path)
    return dict(np.load(path))


def mutated(saved, tmp_path, **changes):
    arrays = {**saved}
    for name, change in changes.items():
        arrays[name] = change(arrays[name].copy())
    np.savez(tmp_path / "bad.npz", **arrays)
    return tmp_path / "bad.npz"


def set_at(i, value):
    def change(a):
        a[i] = value
        return a
    return change


@pytest.mark.parametrize("changes, message", [
    ({"decision_action": set_at(5, 7)}, "action or target index is out of range"),
    ({"decision_target": set_at(0, 3)}, "action or target index is out of range"),
    ({"decision_tick": lambda a: a[::-1].copy()}, "decision ticks do not rise"),
    ({"decision_tick": set_at(-1, 10**6)}, "decision ticks do not rise"),
    ({"tick_battery": set_at(3, -5.0)}, "battery level lies outside"),
    ({"probs": set_at(0, 2.0)}, "probability is not a number in"),
    ({"tick_action": set_at(2, 9)}, "tick's action or target index"),
])
def test_a_trace_with_impossible_values_is_refused(saved, tmp_path, changes, message):
    assert Trace.load(mutated(saved, tmp_path)).n_ticks > 0  # the unchanged trace loads
    with pytest.raises(BaldwinError, match=message):
        Trace.load(mutated(saved, tmp_path, **changes))


def test_a_store_value_that_is_not_a_number_reaches_no_table(tmp_path):
    def baldwin(*args):
        return subprocess.run([sys.executable, "-m", "baldwin", *args], capture_output=True, text=True, timeout=600)

    run = tmp_path / "run"
    assert baldwin("evolve", "b", "--out", str(run), "--trials", "1", "--generations", "2", "--population", "8",
                   "--quiet").returncode == 0
    assert baldwin("test", str(run), "--seeds", "1000-1002").returncode == 0
    for seal in run.glob("*.sha256"):
        seal.unlink()
    with sqlite3.connect(run / "store.sqlite") as db:
        db.execute("UPDATE tests SET fitness = ? WHERE rowid = (SELECT min(rowid) FROM tests)", (float("inf"),))
    done = baldwin("report", str(run))
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert "table tests, trial 1, first elite, seed 1000: fitness = inf is impossible" in done.stderr
    assert not (run / "report" / "index.html").exists()


@pytest.mark.parametrize("toml, message", [
    ('extends = "b"\n[wander]\nspeed_cm_s = 2.0\nturn_deg_s = 30.0\nwall_margin_m = 40.0\n',
     r"wander.wall_margin_m = 40.0 leaves the targets no room .*arena.width_m = 4.0"),
    ('extends = "a"\n[start]\nwall_margin_m = 1.2\n', r"start.wall_margin_m = 1.2 with physics.body_radius_m"),
    ('extends = "b"\n[start]\nhalf_extent_m = 1.95\n', r"start.half_extent_m = 1.95 .* reaches past the walls"),
])
def test_lengths_each_valid_but_impossible_together_are_refused(tmp_path, toml, message):
    path = tmp_path / "task.toml"
    path.write_text(toml)
    with pytest.raises(BaldwinError, match=message):
        load_scenario(str(path))


def test_lengths_at_their_bound_are_accepted_as_documented(tmp_path):
    path = tmp_path / "task.toml"  # the start's extent and the body reach the walls exactly: "at most" the half
    path.write_text('extends = "b"\n[start]\nhalf_extent_m = 1.915\n')
    assert load_scenario(str(path)).start.half_extent_m + 0.085 == 2.0
    path.write_text('extends = "b"\n[physics]\nbody_radius_m = 0.125\n')  # ColorBots' bodies: both fields named
    with pytest.raises(BaldwinError, match=r"bots.capture_radius_m = 0.25 must exceed two body radii "
                                           r"\(physics.body_radius_m = 0.125\)"):
        load_scenario(str(path))


@pytest.mark.parametrize("flags, named", [(["--population", "1000000000"], "--population"),
                                          (["--campaign-trials", "100000"], "--campaign-trials")])
def test_calibrate_checks_its_budget_before_opening_a_study(tmp_path, flags, named):
    done = subprocess.run([sys.executable, "-m", "baldwin", "calibrate", "a", "--out", str(tmp_path / "cal"),
                           "--trials", "1", *flags], capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and named in done.stderr
    assert not (tmp_path / "cal").exists()
