"""The ARGoS3 bridge: the experiment it writes, its refusals, the divergence measure, and (where an
ARGoS3 install is found) whole lifetimes in ARGoS3 against the project's kernels.

With range-and-bearing occlusions off, nothing in ARGoS3's A or B arena differs from the project's
rules except ARGoS3's own physics, so a learner's whole lifetime must take the same decisions in both
(the kinematics match ARGoS3's recorded traces; tests/test_golden_argos.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest

from baldwin import rng
from baldwin.argos.compare import first_divergence
from baldwin.argos.experiment import check_supported, experiment, start_state
from baldwin.config import load_scenario
from baldwin.config.genome import LAYOUTS
from baldwin.errors import BaldwinError
from baldwin.simulate import decision_log, run_population


def random_genome(scenario: str, index: int = 0) -> np.ndarray:
    return LAYOUTS[scenario].random(rng.derive_key("argos-test", index), 1)[0]


def test_first_divergence_is_the_first_differing_decision_tick():
    ours = np.array([[0, 1], [20, 2], [40, 0]])
    assert first_divergence(ours, np.array([[0, 1, -1], [20, 2, -1], [40, 0, -1]])) is None
    assert first_divergence(ours, np.array([[0, 1, -1], [20, 0, -1], [40, 0, -1]])) == 20
    assert first_divergence(ours, np.array([[0, 1, -1], [21, 2, -1]])) == 20  # the earlier of two start ticks
    assert first_divergence(ours, np.array([[0, 1, -1], [20, 2, -1]])) == 40  # one life went on longer


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_the_experiment_starts_where_the_project_world_starts(scenario, tmp_path):
    cfg, genome = load_scenario(scenario), random_genome(scenario)
    root = ElementTree.fromstring(experiment(cfg, genome, 1000, tmp_path / "lib.so", tmp_path / "out.json"))
    (x, y, heading), targets = start_state(cfg, 1000)
    learner = root.find("./arena/foot-bot[@id='learner']/body")
    assert [float(v) for v in learner.get("position").split(",")[:2]] == [x, y]
    assert np.isclose(np.radians(float(learner.get("orientation").split(",")[0])), heading, rtol=0, atol=1e-15)
    placed = root.findall("./loop_functions/target")
    assert [(float(t.get("x")), float(t.get("y"))) for t in placed] == [(tx, ty) for tx, ty, _, _ in targets]
    params = root.find("./controllers/baldwin_learner_controller/params")
    assert [float(g) for g in params.get("genome").split()] == genome.tolist()  # every gene exact
    medium = root.find("./media/range_and_bearing")
    assert medium.get("check_occlusions") == ("true" if scenario == "b" else "false")


def test_worlds_argos_does_not_model_are_refused_in_one_line():
    with pytest.raises(BaldwinError, match=r"ARGoS3 runs the thesis's worlds only; this scenario adds \[noise\]"):
        check_supported(load_scenario("a_noise"))
    wide = load_scenario("b").model_copy(update={"physics": load_scenario("b").physics.model_copy(update={"wheel_base_m": 0.2})})
    with pytest.raises(BaldwinError, match=r"physics.wheel_base_m = 0.2, but ARGoS3's foot-bot has 0.14"):
        check_supported(wide)


def test_without_argos_the_command_says_what_is_missing_and_how_to_get_it(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "ARGOS3_PREFIX"}
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), "/usr/bin", "/bin"])
    genome = tmp_path / "genome.json"
    genome.write_text(LAYOUTS["a"].to_json(random_genome("a")))
    done = subprocess.run([sys.executable, "-m", "baldwin", "argos", "run", str(genome)], capture_output=True,
                          text=True, env=env, timeout=300)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip().count("\n") == 0 and "ARGoS3 not found" in done.stderr and "build_argos3.sh" in done.stderr


@pytest.fixture(scope="module")
def argos():
    from baldwin.argos.install import build, find_prefix

    try:
        find_prefix()
    except BaldwinError as missing:
        print(f"ARGoS3 integration tests skipped: {missing}")
        pytest.skip(f"no ARGoS3 install: {missing}")
    return build()


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_a_lifetime_in_argos_takes_the_kernels_decisions(argos, scenario):
    from baldwin.argos.lifetime import as_population, raw_lifetime

    cfg = load_scenario(scenario)
    for index in range(3):
        genome, seed = random_genome(scenario, index), 1000 + index
        raw = raw_lifetime(argos, cfg, genome, seed, occlusions=False)
        ours = decision_log(cfg, genome, seed)
        np.testing.assert_array_equal(raw["decisions"][:, : ours["decisions"].shape[1]], ours["decisions"])
        theirs, kernel = as_population(cfg, [raw]).lifetime(0), run_population(cfg, genome[None], seed).lifetime(0)
        assert {k: v for k, v in theirs.items() if k not in ("fitness", "mean_energy", "phase_energy")} == \
               {k: v for k, v in kernel.items() if k not in ("fitness", "mean_energy", "phase_energy")}
        assert theirs["fitness"] == pytest.approx(kernel["fitness"], rel=1e-9, abs=1e-12)


def test_argos_run_prints_the_simulate_record(argos, tmp_path):
    genome = tmp_path / "genome.json"
    genome.write_text(LAYOUTS["b"].to_json(random_genome("b")))
    done = subprocess.run([sys.executable, "-m", "baldwin", "argos", "run", str(genome), "--seed", "1000",
                           "--argos", str(argos.prefix), "--json"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    simulate = subprocess.run([sys.executable, "-m", "baldwin", "simulate", "b", "--seed", "1000", "--genome",
                               str(genome), "--json"], capture_output=True, text=True, timeout=600)
    expected = json.loads(simulate.stdout)
    assert record["simulator"] == "argos3" and set(expected) - {"genome"} <= set(record)


def test_compare_writes_its_tables_resumes_and_the_report_shows_them(argos, tmp_path):
    def baldwin(*args):
        done = subprocess.run([sys.executable, "-m", "baldwin", *args], capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, done.stderr
        return done

    run = tmp_path / "b"
    baldwin("evolve", "b", "--trials", "2", "--generations", "2", "--population", "6", "--quiet", "--out", str(run))
    baldwin("test", str(run), "--seeds", "1000-1001")
    compare = ["argos", "compare", str(run), "--seeds", "1000-1001", "--argos", str(argos.prefix), "--json", "--quiet"]
    outcome = json.loads(baldwin(*compare).stdout)
    assert {"scenario", "cohort", "seeds", "baldwin", "argos", "fitness_mannwhitney_p", "fitness_wilcoxon_p",
            "first_divergence_tick_median"} <= set(outcome)
    assert outcome["seeds"] == [1000, 1001] and set(outcome["argos"]) == {"survival", "fitness", "mean_energy"}
    kept = sorted((run / "argos" / "lifetimes").glob("*.json"))
    assert len(kept) == 4  # 2 elites x 2 seeds
    stamps = [p.stat().st_mtime_ns for p in kept]
    assert json.loads(baldwin(*compare).stdout) == outcome  # the rerun reads the kept lifetimes
    assert [p.stat().st_mtime_ns for p in kept] == stamps
    kept[0].write_text("{")  # a kept lifetime cut short is run again
    assert json.loads(baldwin(*compare).stdout) == outcome
    assert json.loads(kept[0].read_text())["ticks"] > 0
    baldwin("report", str(run))
    assert (run / "report" / "tables" / "b_argos_last.csv").is_file()
    assert "in ARGoS3: the last elites" in (run / "report" / "index.html").read_text()


def test_an_argos3_killed_mid_lifetime_is_one_line_saying_so(monkeypatch, tmp_path):
    """A lifetime's argos3 killed (by the OS for memory, or by hand): the command ends saying what died."""
    from types import SimpleNamespace

    from baldwin.argos import lifetime

    argos = SimpleNamespace(executable=tmp_path / "argos3", library=tmp_path / "lib", environment=lambda: {})
    monkeypatch.setattr(lifetime.subprocess, "run", lambda command, **kw: subprocess.CompletedProcess(command, -9, "", ""))
    with pytest.raises(BaldwinError, match=r"^argos3 was killed by signal 9 on seed 3; rerun the command"):
        lifetime.raw_lifetime(argos, load_scenario("a"), random_genome("a"), 3, occlusions=False)
