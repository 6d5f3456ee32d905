"""Generalisation: targets drawn afresh per seed, the fresh-actions training regime, and the tiny
study end to end through the CLI (docs/generalisation.md)."""

from __future__ import annotations

import csv
import itertools
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from baldwin.analysis.trials import holm
from baldwin.config import load_scenario
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import CampaignConfig, policy_seeds, training_seeds
from baldwin.reference import scenario_a as ref_a, scenario_b as ref_b
from baldwin.simulate import layout_for, run_population
from baldwin.experiments.study import RANDOM_POSITIONS, STUDY_FILE, Study, cells, chosen_regimes, randomised
from conftest import scenario_with


def baldwin(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-W", "ignore", "-m", "baldwin", *args], capture_output=True, text=True,
                          timeout=900)


def test_unset_random_positions_serialise_as_before():
    for name, section in (("a", "packs"), ("b", "bots")):
        cfg = load_scenario(name)
        assert cfg.model_dump()[section].get("random_positions", "absent") == "absent"
        assert "random_positions" in randomised(cfg).model_dump()[section]


@pytest.mark.parametrize("scenario, reference, targets", [("a", ref_a, "packs"), ("b", ref_b, "bots")])
def test_drawn_targets_keep_spacing_clearance_and_counts(scenario, reference, targets):
    cfg = randomised(load_scenario(scenario))
    rule = RANDOM_POSITIONS[scenario]
    half_w, half_l = cfg.arena.width_m / 2, cfg.arena.length_m / 2
    layouts = set()
    for seed in range(20):
        world = reference.World(cfg, seed)
        placed = world.packs if scenario == "a" else world.bots
        points = [(t.x, t.y) for t in placed] + [(world.robot.x, world.robot.y)]
        for (x1, y1), (x2, y2) in itertools.combinations(points, 2):
            assert math.hypot(x1 - x2, y1 - y2) >= rule["min_spacing_m"]
        for x, y in points[:-1]:
            assert abs(x) <= half_w - rule["wall_clearance_m"] and abs(y) <= half_l - rule["wall_clearance_m"]
        kinds = [t.envs for t in placed] if scenario == "a" else [t.colour for t in placed]
        expected = [s.envs for s in cfg.packs.layout] if scenario == "a" else [
            ["YELLOW", "RED", "GREEN"].index(s.colour) for s in cfg.bots.layout]
        assert kinds == expected, f"{targets} keep their environments / colours, in layout order"
        layouts.add(tuple(np.round(points[0], 6)))
    assert len(layouts) == 20, "every seed draws another arena"


def test_infeasible_spacing_is_refused_in_one_line():
    with pytest.raises(BaldwinError, match="cannot keep 2.0 m apart"):
        scenario_with(**{"packs.random_positions": {"min_spacing_m": 2.0, "wall_clearance_m": 0.2, "max_attempts": 10}})
    with pytest.raises(BaldwinError, match="leaves no room"):
        scenario_with("b", **{"bots.random_positions": {"min_spacing_m": 0.1, "wall_clearance_m": 2.0, "max_attempts": 10}})


def test_fresh_actions_fix_the_arena_and_renew_the_action_stream():
    campaign = CampaignConfig(trials=2, generations=3, training="fresh-actions", training_seeds=2)
    fixed = CampaignConfig(trials=2, generations=3, training="fixed", training_seeds=2)
    assert (training_seeds(campaign, "a", 0, 0) == training_seeds(campaign, "a", 0, 2)).all()
    assert (training_seeds(campaign, "a", 0, 0) == training_seeds(fixed, "a", 0, 0)).all()
    first, later = policy_seeds(campaign, "a", 0, 0, 4), policy_seeds(campaign, "a", 0, 1, 4)
    assert first.shape == (4, 2) and len(set(first.ravel()) | set(later.ravel())) == 16
    assert policy_seeds(fixed, "a", 0, 0, 4) is None
    cfg = scenario_with(**{"time.lifetime_ticks": 2000, "time.phase_ticks": 500})
    genome = np.tile(layout_for(cfg).random(5, 1), (3, 1))
    seed = int(training_seeds(campaign, "a", 0, 0)[0])
    own = run_population(cfg, genome, seed, parallel=False)
    same = run_population(cfg, genome, seed, parallel=False, policy_seeds=seed)
    other = run_population(cfg, genome, seed, parallel=False, policy_seeds=np.array([1, 2, 3]))
    assert (own.ticks == same.ticks).all() and (own.fitness == same.fitness).all()
    assert len({(t, f) for t, f in zip(other.counts.sum(axis=(1, 2)), other.fitness)}) > 1


def test_regimes_are_checked():
    assert chosen_regimes("fixed, k3") == ("fixed", "k3")
    with pytest.raises(BaldwinError, match="unknown regime 'k7'"):
        chosen_regimes("fixed,k7")
    assert [c.name for c in cells(("fixed",))] == ["jitter-fixed", "random-fixed"]


def test_tiny_study_runs_resumes_and_reports(tmp_path):
    out = tmp_path / "study"
    first = baldwin("study", "generalisation", "--scenario", "b", "--out", str(out), "--scale", "tiny",
                    "--regimes", "fixed,fresh-actions,k3-budget", "--quiet")
    assert first.returncode == 0, first.stderr
    assert json.loads((out / STUDY_FILE).read_text()) == {"scenario": "b", "scale": "tiny", "seed": 0}
    rows = list(csv.DictReader((out / "b_generalisation.csv").open()))
    assert [(r["layout"], r["regime"]) for r in rows] == [
        ("jitter", "fixed"), ("random", "fixed"), ("jitter", "fresh-actions"), ("random", "fresh-actions"),
        ("jitter", "k3-budget"), ("random", "k3-budget")]
    assert {r["lifetimes per trial"] for r in rows} == {"46", "50", "57"}
    for r in rows:
        assert 0 <= float(r["success t-test p"]) <= 1 or r["success t-test p"] == "nan"
        assert r["last elites under 20 % success"].endswith("of 2")
        for m in ("success", "fitness"):
            low, difference, high = (float(r[f"{m} trial {part}"]) for part in ("CI low", "difference", "CI high"))
            assert low <= difference <= high and 0 <= float(r[f"{m} Wilcoxon p"]) <= 1
            assert difference == pytest.approx(float(r[f"test {m} last"]) - float(r[f"test {m} first"]), abs=1e-12)
            against = [float(r[f"last {m} vs fixed{part}"]) for part in ("", " CI low", " CI high")]
            assert all(map(math.isnan, against)) if r["regime"] == "fixed" else against[1] <= against[0] <= against[2]
    for column in ("success Wilcoxon p", "fitness t-test p"):
        assert [float(r[column.removesuffix(" p") + " Holm p"]) for r in rows] == pytest.approx(
            holm([float(r[column]) for r in rows]).tolist(), nan_ok=True)
        assert all(float(r[column.removesuffix(" p") + " Holm p"]) >= float(r[column]) for r in rows if r[column] != "nan")
    text = (out / "b_generalisation.md").read_text()
    assert "At equal numbers of simulated lifetimes" in text and "Not finished yet: jitter-per-generation" in text
    assert "With the trial as the unit" in text and "last succ − fixed [95 % CI]" in text
    assert (out / "b_generalisation.png").read_bytes()[:4] == b"\x89PNG"
    stored = (out / "random-fixed" / "store.sqlite").read_bytes()
    again = baldwin("study", "generalisation", "--scenario", "b", "--out", str(out), "--scale", "tiny",
                    "--regimes", "fixed", "--quiet")
    assert again.returncode == 0, again.stderr
    assert (out / "random-fixed" / "store.sqlite").read_bytes() == stored, "a finished cell is not rerun"
    whole = baldwin("study", "generalisation", "--scenario", "b", "--out", str(out), "--scale", "tiny", "--quiet")
    assert whole.returncode == 0, whole.stderr  # the rest of the grid, the finished cells kept
    assert len(list(csv.DictReader((out / "b_generalisation.csv").open()))) == 14
    assert "Not finished" not in (out / "b_generalisation.md").read_text()
    assert (out / "random-fixed" / "store.sqlite").read_bytes() == stored
    other = baldwin("study", "generalisation", "--scenario", "a", "--out", str(out), "--scale", "tiny", "--quiet")
    assert other.returncode == 2 and other.stderr.count("\n") == 1 and "holds a study of" in other.stderr
    report = baldwin("report", str(out))
    assert report.returncode == 0, report.stderr
    assert "Generalisation study, scenario B" in (out / "report" / "index.html").read_text()


def test_study_refusals():
    with pytest.raises(BaldwinError, match="--scale must be one of"):
        Study("a", "huge").check()
    with pytest.raises(BaldwinError, match="--scenario must be one of"):
        Study("c", "tiny").check()


def test_fresh_actions_campaign_is_deterministic_across_backends(tmp_path):
    from test_campaign import SMALL, dump

    stores = []
    for backend in ("threads", "serial"):
        run = baldwin("evolve", "a", *SMALL, "--training", "fresh-actions", "--training-seeds", "2",
                      "--backend", backend, "--out", str(tmp_path / backend), "--quiet")
        assert run.returncode == 0, run.stderr
        stores.append(dump(tmp_path / backend))
    assert stores[0] == stores[1]
    fixed = baldwin("evolve", "a", *SMALL, "--out", str(tmp_path / "fixed"), "--quiet")
    assert fixed.returncode == 0 and dump(tmp_path / "fixed")["individuals"] != stores[0]["individuals"]
