"""Traces, the replay page (in a real headless Chromium) and the lifetime plot."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from baldwin.config import load_scenario
from baldwin.errors import BaldwinError
from baldwin.evolve.genome import LAYOUTS
from baldwin.replay.page import write_page
from baldwin.simulate.trace import Trace, record
from baldwin.simulate import decision_log, run_population
from conftest import chromium, needs_browser, scenario_with


def baldwin(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "baldwin", *args], capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_trace_is_the_kernels_lifetime(scenario, tmp_path):
    cfg = load_scenario(scenario)
    genome = LAYOUTS[scenario].random(21, 1)[0]
    trace = record(cfg, genome, 1000)
    kernel = decision_log(cfg, genome, 1000)
    assert trace.n_ticks == kernel["ticks"]
    assert trace.decisions["tick"].tolist() == kernel["decisions"][:, 0].tolist()
    assert trace.decisions["action"].tolist() == kernel["decisions"][:, 1].tolist()
    assert len(trace.ticks["x"]) == kernel["ticks"] + 1
    # the recorded battery averages to the kernel's mean energy
    result = run_population(cfg, genome[None], 1000)
    assert trace.ticks["battery"][1:].astype(float).mean() / cfg.battery.capacity_units == pytest.approx(
        result.mean_energy[0], rel=1e-5)
    np.testing.assert_allclose(trace.probs.sum(axis=1), 1.0 if scenario == "a" else 2.0, atol=1e-9)
    assert np.isfinite(trace.decisions["delta"][:-1]).all()
    loaded = Trace.load(trace.save(tmp_path / "t.npz"))
    assert loaded.n_ticks == trace.n_ticks and np.array_equal(loaded.ticks["active"], trace.ticks["active"])
    assert np.array_equal(np.load(tmp_path / "t.npz")["tick_x"], trace.ticks["x"])  # plain numpy can read it


SHORT_A = {"time.lifetime_ticks": 400, "time.phase_ticks": 100}
MAZE = {"obstacles.maze": {"cells_x": 4, "cells_y": 5, "extra_openings_fraction": 0.2}}
DISCS = {"obstacles.discs": [{"x_m": 0.0, "y_m": 0.5, "radius_m": 0.15, "speed_cm_s": 4.0, "turn_deg_s": 30.0},
                             {"x_m": 0.6, "y_m": -1.0, "radius_m": 0.2}]}


def test_a_trace_holds_the_worlds_geometry(tmp_path):
    genome = LAYOUTS["a"].random(21, 1)[0]
    assert record(scenario_with(**SHORT_A), genome, 7).scene == {}  # the plain world has none
    maze = record(scenario_with(**SHORT_A, **MAZE), genome, 7)
    walls = maze.scene["scene_walls"]
    assert walls.ndim == 2 and walls.shape[1] == 4 and 0 < len(walls) <= 31 - 19  # of 31 sides, a perfect maze opens 19
    discs = record(scenario_with(**SHORT_A, **DISCS), genome, 7).scene["scene_discs"]
    assert discs.shape == (401, 2, 3) and np.all(discs[:, :, 2] == np.float32([0.15, 0.2]))
    assert np.any(discs[-1, 0, :2] != discs[0, 0, :2]) and np.all(discs[:, 1] == discs[0, 1])  # only the moving one moves
    wander = record(scenario_with("b", **{"time.lifetime_ticks": 300, "time.phase_ticks": 100, "wander.speed_cm_s": 3.0}),
                    LAYOUTS["b"].random(21, 1)[0], 7)
    track = wander.scene["scene_targets"]
    assert track.shape == (301, 12, 2) and np.array_equal(track[0, :, 0], wander.targets["x"].astype(np.float32))
    assert np.any(track[-1] != track[0])
    loaded = Trace.load(wander.save(tmp_path / "w.npz"))
    assert np.array_equal(loaded.scene["scene_targets"], track)
    page = write_page(loaded, tmp_path / "w.html").read_text()
    assert '"targetTrack": "' in page and '"walls": []' in page
    arrays = dict(np.load(tmp_path / "w.npz"))
    np.savez(tmp_path / "bad.npz", **{**arrays, "scene_targets": track[:5]})
    with pytest.raises(BaldwinError, match="scene_targets must hold"):
        Trace.load(tmp_path / "bad.npz")


def test_cli_trace_replay_and_plot(tmp_path):
    assert baldwin("simulate", "b", "--seed", "3", "--trace", str(tmp_path / "b.npz")).returncode == 0
    assert baldwin("replay", str(tmp_path / "b.npz"), "--out", str(tmp_path / "b.html")).returncode == 0
    page = (tmp_path / "b.html").read_text()
    assert "<script" in page and "http" not in re.sub(r"<!doctype html>", "", page, flags=re.I).split("<script>")[0]
    genome = tmp_path / "g.json"
    genome.write_text(LAYOUTS["a"].to_json(LAYOUTS["a"].random(4, 1)[0]))
    assert baldwin("replay", str(genome), "--seed", "1001", "--out", str(tmp_path / "a.html")).returncode == 0
    assert baldwin("plot-lifetime", str(genome), "--out", str(tmp_path / "a.png")).returncode == 0
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = baldwin("replay", str(tmp_path / "missing-dir"))
    assert bad.returncode == 2 and "Traceback" not in bad.stderr


def page_status(run: subprocess.CompletedProcess) -> dict:
    match = re.search(r'<pre id="test-status">([^<]*)</pre>', run.stdout)
    assert match, "the page never published its status"
    return json.loads(match.group(1).replace("&quot;", '"'))


@pytest.fixture(scope="module")
def replay_page(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay")  # a maze and a moving disc, so that the page draws them too
    cfg = scenario_with(**{"time.lifetime_ticks": 6000, "time.phase_ticks": 1500,
                           "obstacles.maze": {"cells_x": 2, "cells_y": 3}}, **DISCS)
    trace = record(cfg, LAYOUTS["a"].random(8, 1)[0], 1000)
    return write_page(trace, out / "replay.html"), out


@needs_browser
def test_replay_plays_in_a_real_browser(replay_page):
    page, out = replay_page
    run = chromium(page.as_uri() + "?autoplay=1", out / "profile", "--virtual-time-budget=4000", "--dump-dom")
    status = page_status(run)
    assert status["errors"] == [] and "Uncaught" not in run.stderr
    assert status["frame"] > 0, "playback did not advance"
    assert status["robotMovedM"] > 0.05, "the robot did not move"
    assert status["cursorX"] > status["startCursorX"], "the timeline cursor did not advance"
    shot = out / "replay.png"
    chromium(page.as_uri() + "?autoplay=1", out / "profile", "--virtual-time-budget=2000",
             "--window-size=1200,1150", f"--screenshot={shot}")
    assert shot.stat().st_size > 10_000


@needs_browser
def test_the_browser_harness_catches_javascript_errors(replay_page):
    page, out = replay_page
    broken = out / "broken.html"
    broken.write_text(page.read_text().replace("drawStatic();\nrender();", "drawStatic();\nundefinedFunction();\nrender();"))
    status = page_status(chromium(broken.as_uri() + "?autoplay=1", out / "profile", "--virtual-time-budget=1000", "--dump-dom"))
    assert status["errors"] and "undefinedFunction" in status["errors"][0]
