"""The `baldwin` command as a user runs it: JSON contracts, determinism, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from baldwin.evolve.genome import LAYOUT_A


def baldwin(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "baldwin", *args], capture_output=True, text=True, timeout=600)


def test_simulate_json_contract_and_determinism():
    first = baldwin("simulate", "a", "--seed", "1000", "--json")
    assert first.returncode == 0, first.stderr
    record = json.loads(first.stdout)
    assert {"scenario", "seed", "ticks", "survived", "fitness", "mean_energy", "actions", "captures"} <= record.keys()
    assert record["scenario"] == "a" and record["seed"] == 1000
    assert set(record["actions"]) == {"SEARCH", "WAIT", "CAPTURE"}
    assert all(len(v) == 4 for v in record["actions"].values()) and len(record["captures"]) == 4
    assert (1.0 <= record["fitness"] <= 2.0) if record["survived"] else (0.0 <= record["fitness"] <= 0.99)
    assert baldwin("simulate", "a", "--seed", "1000", "--json").stdout == first.stdout


def test_simulate_human_summary():
    run = baldwin("simulate", "a", "--seed", "3", "--genome-seed", "4")
    assert run.returncode == 0 and "Scenario a, seed 3" in run.stdout and "ENV2" in run.stdout
    assert "The columns count decisions (SEARCH, WAIT, CAPTURE: each in the phase it began; penalties: " in run.stdout


def test_genome_file_replays_the_same_lifetime(tmp_path):
    path = tmp_path / "g.json"
    path.write_text(LAYOUT_A.to_json(LAYOUT_A.random(77, 1)[0]))
    a = baldwin("simulate", "a", "--seed", "5", "--genome", str(path), "--json")
    b = baldwin("simulate", "a", "--seed", "5", "--genome", str(path), "--json")
    assert a.returncode == 0 and a.stdout == b.stdout and json.loads(a.stdout)["genome"] == str(path)


def bad_genome(tmp_path, name, edit):
    data = LAYOUT_A.to_dict(LAYOUT_A.random(1, 1)[0])
    edit(data["genes"])
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(data))
    return str(path)


@pytest.mark.parametrize("args, expect", [
    (["simulate", "zz", "--seed", "1"], "unknown scenario"),
    (["simulate", "a", "--seed", "-1"], "--seed"),
    (["simulate", "a", "--genome-seed", "-4"], "--genome-seed"),
    (["simulate", "a", "--genome", "missing.json"], "does not exist"),
    (["bench", "--scenario", "zz"], "unknown scenario"),
])
def test_bad_input_is_one_line_exit_2(args, expect):
    run = baldwin(*args)
    assert run.returncode == 2
    assert expect in run.stderr and "Traceback" not in run.stderr and len(run.stderr.strip().splitlines()) == 1


def test_bad_toml_and_genome_files(tmp_path):
    toml = tmp_path / "bad.toml"
    toml.write_text('extends = "a"\n[packs]\ncapture_radius_m = -1\n')
    shape = bad_genome(tmp_path, "shape", lambda genes: genes.__setitem__("actor_w2", [[0.1]]))
    bound = bad_genome(tmp_path, "bound", lambda genes: genes.__setitem__("beta3", 99.0))
    for args, expect in [
        (["simulate", str(toml)], "packs.capture_radius_m"),
        (["simulate", "a", "--genome", shape], "actor_w2"),
        (["simulate", "a", "--genome", bound], "beta3 = 99.0 must be a number in [1.0, 15.0]"),
    ]:
        run = baldwin(*args)
        assert run.returncode == 2 and expect in run.stderr and "Traceback" not in run.stderr, run.stderr


def test_bench_json_contract():
    run = baldwin("bench", "--scenario", "a", "--population", "4", "--reference-ticks", "200", "--json")
    assert run.returncode == 0, run.stderr
    record = json.loads(run.stdout)
    keys = {"scenario", "kernel_ticks_per_s", "kernel_1thread_ticks_per_s", "reference_ticks_per_s", "speedup_vs_reference", "threads"}
    assert keys <= record.keys()
    assert record["kernel_ticks_per_s"] > record["reference_ticks_per_s"] > 0
    assert record["speedup_vs_reference"] == pytest.approx(record["kernel_ticks_per_s"] / record["reference_ticks_per_s"])


def test_simulate_b_json_contract():
    run = baldwin("simulate", "b", "--seed", "1000", "--json")
    assert run.returncode == 0, run.stderr
    record = json.loads(run.stdout)
    assert {"scenario", "seed", "ticks", "survived", "fitness", "mean_energy", "actions", "captures"} <= record.keys()
    assert record["scenario"] == "b" and set(record["actions"]) == {"SEARCH", "CAPTURE"}
    assert set(record["captures"]) == {"YELLOW", "RED", "GREEN", "correct", "wrong"}
    assert all(len(v) == 3 for v in record["captures"].values())
    assert (2.9 <= record["fitness"] <= 5.0) if record["survived"] else (0.0 <= record["fitness"] <= 3.0)
    assert baldwin("simulate", "b", "--seed", "1000", "--json").stdout == run.stdout


def test_bench_b_json_contract():
    run = baldwin("bench", "--scenario", "b", "--population", "20", "--reference-ticks", "200", "--json")
    assert run.returncode == 0, run.stderr
    record = json.loads(run.stdout)
    assert record["scenario"] == "b" and record["kernel_ticks_per_s"] > record["reference_ticks_per_s"] > 0
