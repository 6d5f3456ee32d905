"""`baldwin study baldwin-effect` at the tiny scale: its outputs through the command line, a resume that
ends with an uninterrupted study's bytes, and its refusals (one line, exit 2, nothing written)."""

from __future__ import annotations

import csv
import subprocess
import sys

import pytest

from baldwin.analysis.baldwin_effect import write_outputs
from baldwin.backends.local import SerialBackend
from baldwin.config import scenario_from_dict
from baldwin.errors import BaldwinError
from baldwin.experiments import baldwin_effect as be
from baldwin.experiments.baldwin_effect import ARM_NAMES, BaldwinStudy, chosen_arms, run_baldwin_study

OUTPUTS = ("baldwin_effect.csv", "baldwin_effect.md", "last_elites.csv", "assimilation.csv",
           "assimilation_summary.csv", "assimilation_tests.csv", "assimilation_tests.md")


def study_command(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "baldwin", "study", "baldwin-effect", *args], capture_output=True,
                          text=True, timeout=900)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny study of A over campaign seeds 0-1, every arm, run once through the command line."""
    out = tmp_path_factory.mktemp("baldwin") / "study"
    run = study_command("--scenario", "a", "--scale", "tiny", "--campaign-seeds", "0-1", "--out", str(out), "--quiet")
    assert run.returncode == 0, run.stderr
    return out


def test_tiny_study_writes_every_arm_and_every_generation(tiny):
    rows = list(csv.DictReader((tiny / "baldwin_effect.csv").open()))
    assert {r["arm"] for r in rows} == set(ARM_NAMES)
    assert {r["measure"] for r in rows} == {"success", "fitness", "mean_energy"}
    against = [r for r in rows if r["arm"] != "hybrid"]
    assert all(float(r["vs hybrid ci95_low"]) <= float(r["vs hybrid"]) <= float(r["vs hybrid ci95_high"]) for r in against)
    assert all(float(r["mwu_p"]) <= float(r["holm_p"]) <= 1 for r in against)
    assimilation = list(csv.DictReader((tiny / "assimilation.csv").open()))
    size = be.STUDY_SCALES["tiny"]
    assert len(assimilation) == len(ARM_NAMES) * 2 * size.trials * size.generations * 2
    assert {r["learning"] for r in assimilation} == {"on", "off"}
    assert {int(r["generation"]) for r in assimilation} == set(range(1, size.generations + 1))
    assert {int(r["campaign_seed"]) for r in assimilation} == {0, 1}
    innate = [r for r in assimilation if r["arm"] == "innate" and r["learning"] == "off"]
    assert innate and all(0 <= float(r["success"]) <= 1 for r in innate)
    for name in (*OUTPUTS, "index.html", "assimilation_competence.png", "assimilation_benefit.png", "learning_rates.png"):
        assert (tiny / name).is_file(), name


def test_the_hybrid_arm_is_the_plain_reproduction(tiny):
    """The hybrid arm is the thesis's campaign: its run config has no optimizer or learning key."""
    import json
    import sqlite3

    db = sqlite3.connect(tiny / "seed-0" / "hybrid" / "store.sqlite")
    config = json.loads(db.execute("SELECT value FROM meta WHERE key = 'config'").fetchone()[0])
    db.close()
    assert "optimizer" not in config["ga"] and "learning" not in config["ga"]


class Interrupting(SerialBackend):
    """A backend that stops the study (as Ctrl-C would) at its n-th batch of lifetimes."""

    def __init__(self, n: int):
        self.left = n

    def map(self, fn, chunks):
        self.left -= 1
        if self.left < 0:
            raise KeyboardInterrupt
        return super().map(fn, chunks)


def test_an_interrupted_study_resumes_to_the_same_bytes(tiny, tmp_path):
    study = BaldwinStudy("a", "tiny", ARM_NAMES, (0, 1))
    for stop_at in (7, 23, 41):  # inside an evolution, inside another arm's, in an assimilation batch
        with pytest.raises(KeyboardInterrupt):
            run_baldwin_study(tmp_path / "s", study, Interrupting(stop_at), write=write_outputs)
    run_baldwin_study(tmp_path / "s", study, SerialBackend(), write=write_outputs)
    for name in OUTPUTS:
        assert (tmp_path / "s" / name).read_bytes() == (tiny / name).read_bytes(), name


@pytest.mark.parametrize("arms, message", [
    ("hybrid,bogus", "unknown arm 'bogus'"), ("hybrid,hybrid", "names hybrid twice"), ("innate", "must include hybrid"),
    (" , ", "--arms is empty")])
def test_bad_arms_are_refused(arms, message):
    with pytest.raises(BaldwinError, match=message):
        chosen_arms(arms)


def test_refusals_write_nothing(tmp_path):
    for args, message in ((["--arms", "hybrid,bogus"], "unknown arm"), (["--arms", "hybrid,hybrid"], "twice"),
                          (["--scenario-typo"], "No such option")):
        run = study_command("--scenario", "a", "--scale", "tiny", *args, "--out", str(tmp_path / "bad"))
        assert run.returncode == 2 and message in run.stderr and "Traceback" not in run.stderr, run.stderr
        assert not (tmp_path / "bad").exists()


def test_a_scenario_that_sets_what_the_arms_set_is_refused(tmp_path, monkeypatch):
    cfg = scenario_from_dict({"extends": "a", "evolution": {"optimizer": "cmaes"}})
    monkeypatch.setattr(BaldwinStudy, "scenario_config", lambda self: cfg)
    with pytest.raises(BaldwinError, match=r"\[evolution\] optimizer = 'cmaes', but the study's arms set"):
        BaldwinStudy("mine.toml", "tiny", ARM_NAMES, (0,)).check()


def test_another_study_in_the_same_directory_is_refused(tiny):
    with pytest.raises(BaldwinError, match="holds a study of"):
        run_baldwin_study(tiny, BaldwinStudy("a", "tiny", ("hybrid", "innate"), (0, 1)), SerialBackend())
