"""`replay` and `plot-lifetime` take every scenario the other commands take: a shipped task's name
(found in the installed package, not in a checkout), a scenario TOML path, and show the same
lifetime as `replay a` does: simulation seed 1000, the random genome of `--genome-seed 0`."""

from __future__ import annotations

import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from baldwin.config import load_scenario, packaged_scenarios
from baldwin.replay.source import is_scenario, trace_from


def baldwin(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "baldwin", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


def test_shipped_task_names_replay_and_plot(tmp_path):
    """Run from a directory that is not the checkout: the names come from the package."""
    done = baldwin(tmp_path, "replay", "a_irregular", "--out", "r.html")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "r.html").read_text().lstrip().lower().startswith("<!doctype html>")
    done = baldwin(tmp_path, "plot-lifetime", "b_return", "--out", "p.png")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_name_and_its_toml_file_are_one_lifetime():
    """The name is the shipped file: the same scenario, seed and genome as given by its path."""
    shipped = resources.files("baldwin.scenarios").joinpath("a_irregular.toml")
    with resources.as_file(shipped) as path:
        by_path = trace_from(Path(path), 1000, 1, "last", 0)
    by_name = trace_from(Path("a_irregular"), 1000, 1, "last", 0)
    assert by_name.scenario == load_scenario("a_irregular") == by_path.scenario
    assert by_name.seed == 1000
    np.testing.assert_array_equal(by_name.genome, by_path.genome)
    np.testing.assert_array_equal(by_name.ticks["battery"], by_path.ticks["battery"])
    from baldwin.replay.source import chosen_genome
    from baldwin.simulate import layout_for, run_population

    cfg = load_scenario("a_irregular")  # the lifetime `baldwin simulate a_irregular --seed 1000` runs
    genome = chosen_genome(layout_for(cfg), "random", 0)
    np.testing.assert_array_equal(by_name.genome, genome)
    assert by_name.n_ticks == run_population(cfg, genome[None, :], 1000).ticks[0]
    phases = by_name.scenario.time.phase_ticks
    assert len(set(phases)) > 1, "a_irregular's phases are of unequal lengths"


def test_the_default_genome_is_the_one_replay_a_shows():
    """`--genome-seed 0` draws the same genome for every task of a world kind."""
    np.testing.assert_array_equal(trace_from(Path("b_return"), 1000, 1, "last", 0).genome,
                                  trace_from(Path("b"), 1000, 1, "last", 0).genome)


@pytest.mark.parametrize("name", packaged_scenarios())
def test_every_shipped_name_is_a_scenario(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert is_scenario(Path(name))
    (tmp_path / name).mkdir()  # a directory of that name that holds no run does not hide the scenario
    assert is_scenario(Path(name))
    (tmp_path / name / "store.sqlite").write_bytes(b"")  # one that holds a run is the run
    assert not is_scenario(Path(name))


def test_a_path_or_an_unknown_name_is_not_a_scenario(tmp_path):
    assert is_scenario(tmp_path / "task.toml")
    assert not is_scenario(Path("a_irregular_typo"))
    done = baldwin(tmp_path, "replay", "a_irregular_typo", "--out", "r.html")
    assert done.returncode == 2 and "Traceback" not in done.stderr
