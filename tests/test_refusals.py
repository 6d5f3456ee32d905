"""Reproduced faults, each held to the contract (tests/contract.py): refused with one clear
line and exit 2, nothing created or changed; the Gymnasium envs raise clear errors."""

from __future__ import annotations

import json
import os

import gymnasium as gym
import numpy as np
import pytest

from baldwin.errors import BaldwinError
from baldwin.experiments.protocol import parse_seeds
from contract import check_contract, fresh_copy, run_cli, save_arrays, snapshot, trace_arrays, with_meta

POPULATION_0 = ["evolve", "tiny.toml", "--out", "p0", "--trials", "1", "--generations", "1", "--population", "0"]


def refused(sandbox, args, expect):
    before = snapshot(sandbox)
    outcome = run_cli(args, sandbox)
    check_contract(outcome, before, snapshot(sandbox))
    assert outcome.code == 2, f"{args} was not refused: {outcome.stderr}"
    assert expect in outcome.stderr, outcome.stderr
    return outcome


@pytest.fixture
def sandbox(pristine, tmp_path):
    return fresh_copy(pristine, tmp_path / "sandbox")


@pytest.mark.parametrize("section, line, expect", [
    ("battery", "capacity_units = inf", "battery.capacity_units = inf: must be a number in (0, 1000000000]"),
    ("envs.ENV1", "movement_cost_per_m = inf", "envs.ENV1.movement_cost_per_m = inf"),
    ("arena", "width_m = inf", "arena.width_m = inf: must be a number in [0.1, 1000]"),
    ("packs", 'layout = [{ env = "ENV1", x_m = nan, y_m = 0.0 }]', "packs.layout[0].x_m = nan"),
    ("battery", "capacity_units = true", "battery.capacity_units = True: must be a number"),
    ("time", "ticks_per_second = 2.0", "time.ticks_per_second = 2.0: must be an integer in [1, 100]"),
    ("time", 'lifetime_ticks = 1000000000000\nphase_ticks = 1000000000000\nphases = ["ENV1"]',
     "time.lifetime_ticks = 1000000000000: must be an integer in [1, 1000000]"),
])
def test_scenario_values_are_checked(sandbox, section, line, expect):
    (sandbox / "bad.toml").write_text(f'extends = "a"\n[{section}]\n{line}\n')
    refused(sandbox, ["simulate", "bad.toml", "--seed", "1", "--json"], expect)
    outcome = refused(sandbox, ["evolve", "bad.toml", "--out", "made", "--trials", "1", "--generations", "1",
                                "--population", "5", "--quiet"], expect)
    assert not (sandbox / "made").exists(), outcome.stderr


def test_unbounded_requests_are_refused_with_the_estimate(sandbox):
    refused(sandbox, ["test", "run", "--seeds", "0-9223372036854775807"], "of memory, more than the limit of")
    refused(sandbox, ["evolve", "a", "--out", "hp", "--trials", "1", "--generations", "1", "--population", "100000000",
                      "--quiet"], "--population 100,000,000 x --training-seeds 1 needs about")
    refused(sandbox, ["bench", "--population", "1000000000"], "more than the limit of")
    refused(sandbox, ["evolve", "a", "--out", "hp", "--generations", str(10**30), "--quiet"], "--generations must be")


def corrupt(path, offset_fraction=0.5, n=600):
    size = os.path.getsize(path)
    with open(path, "r+b") as handle:
        handle.seek(int(size * offset_fraction))
        handle.write(np.random.default_rng(7).bytes(n))


def test_a_corrupt_store_is_refused_and_left_as_found(sandbox):
    corrupt(sandbox / "run" / "store.sqlite")
    for args in (["evolve", "tiny.toml", "--out", "run", "--trials", "1", "--generations", "2", "--population", "5",
                  "--quiet"], ["export-genome", "run", "--out", "e.json"], ["test", "run", "--seeds", "1000-1001"],
                 ["replay", "run", "--out", "r.html"], ["report", "run"]):
        refused(sandbox, args, "run/store.sqlite")


def test_damage_inside_stored_values_breaks_the_seal(sandbox):
    """quick_check cannot see a changed genome blob; the seal of the finished store can."""
    import sqlite3

    db = sqlite3.connect(sandbox / "run" / "store.sqlite")
    db.execute("UPDATE individuals SET fitness = fitness + 1 WHERE idx = 0")
    db.commit()
    db.close()
    assert sqlite3.connect(sandbox / "run" / "store.sqlite").execute("PRAGMA quick_check").fetchone() == ("ok",)
    refused(sandbox, ["export-genome", "run", "--out", "e.json"], "does not match its seal")


def test_a_foreign_sqlite_file_is_refused_and_not_switched_to_wal(sandbox):
    import sqlite3

    (sandbox / "foreign").mkdir()
    db = sqlite3.connect(sandbox / "foreign" / "store.sqlite")
    db.execute("CREATE TABLE notes (x)")
    db.commit()
    db.close()
    header = (sandbox / "foreign" / "store.sqlite").read_bytes()[:100]
    for args in (["evolve", "a", "--out", "foreign", "--quiet"], ["export-genome", "foreign", "--out", "e.json"],
                 ["test", "foreign"]):
        refused(sandbox, args, "is not a baldwin store")
    assert (sandbox / "foreign" / "store.sqlite").read_bytes()[:100] == header  # byte 19 stays 1: no WAL


@pytest.mark.parametrize("args, expect", [
    (["evolve", "tiny.toml", "--out", "afile/sub", "--population", "5", "--quiet"], "cannot create directory afile/sub"),
    (["evolve", "tiny.toml", "--out", "/proc/baldwin/run", "--population", "5", "--quiet"], "/proc/baldwin/run"),
    (["replay", "tiny.toml", "--out", "no/such/dir/o.html"], "directory no/such/dir does not exist"),
    (["simulate", "tiny.toml", "--trace", "nodir/t.npz"], "cannot write nodir/t.npz"),
    (["export-genome", "run", "--out", "nodir/x/e.json"], "cannot write nodir/x/e.json"),
    (["export-genome", "run", "--out", "adir"], "adir is a directory; give a file path"),
    (["plot-lifetime", "t.npz", "--out", "adir"], "adir is a directory; give a file path"),
    (["simulate", "tiny.toml", "--trace", "adir"], "adir is a directory; give a file path"),
    (["simulate", "tiny.toml", "--genome", "adir"], "adir is a directory; give a file path"),
    (["replay", "adir/t.npz", "--out", "r.html"], "does not exist"),
    (["report", "afile"], "afile is a file"),
    (["report", "no_such_dir"], "no_such_dir does not exist"),
    (["evolve", "a", "--out", ""], "--out is empty"),
    (["evolve", "a", "--out="], "--out is empty"),
    (["test", "run", "--seeds", "1000-"], "--seeds '1000-': use a range"),
    (POPULATION_0, "--population must be an integer of at least 5, got 0"),
])
def test_os_errors_and_misreadings_are_one_line(sandbox, args, expect):
    refused(sandbox, args, expect)


def test_a_directory_where_sqlite_needs_a_file_is_named_not_taken_for_a_failing_disk(sandbox):
    (sandbox / "dirstore" / "store.sqlite").mkdir(parents=True)
    (sandbox / "cal" / "study.sqlite").mkdir(parents=True)
    (sandbox / "run" / "store.sqlite-journal").mkdir()
    for args, expect in [
        (["evolve", "tiny.toml", "--out", "dirstore", "--population", "5", "--quiet"],
         "dirstore/store.sqlite is a directory; give a file path"),
        (["calibrate", "tiny.toml", "--out", "cal", "--trials", "1", "--population", "5"], "cal/study.sqlite is a directory"),
        (["export-genome", "run", "--out", "e.json"], "run/store.sqlite-journal is a directory, where SQLite needs a file"),
    ]:
        outcome = refused(sandbox, args, expect)
        assert "disk" not in outcome.stderr, outcome.stderr


def test_extends_and_a_scenario_of_another_kind_are_refused_as_a_conflict(sandbox):
    (sandbox / "mixed.toml").write_text('extends = "a"\nscenario = "b"\n')
    refused(sandbox, ["simulate", "mixed.toml"], "mixed.toml: extends = 'a' conflicts with scenario = 'b'")
    (sandbox / "same.toml").write_text('extends = "b"\nscenario = "b"\n[time]\nlifetime_ticks = 300\nphase_ticks = 100\n')
    assert run_cli(["simulate", "same.toml", "--json"], sandbox).code == 0


def test_a_non_utf8_scenario_is_one_line(sandbox):
    (sandbox / "latin.toml").write_bytes('extends = "a"\n# caf\xe9\n'.encode("latin-1"))
    refused(sandbox, ["simulate", "latin.toml"], "not UTF-8 text")


@pytest.mark.parametrize("document, expect", [
    ([1, 2, 3], "expected a JSON object"),
    ({"scenario": 5, "genes": {}}, "scenario = 5 must be one of a, b"),
    ("edit:actor_hidden=true", "gene actor_hidden = true must be numeric"),
    ('edit:actor_hidden="3"', 'gene actor_hidden = "3" must be numeric'),
    ("edit:beta3=NaN", "beta3 = nan must be a number in"),
])
def test_malformed_genomes_are_refused(sandbox, document, expect):
    if isinstance(document, str):
        name, value = document.removeprefix("edit:").split("=")
        data = json.loads((sandbox / "g.json").read_text())
        data["genes"][name] = json.loads(value)
        document = data
    (sandbox / "bad.json").write_text(json.dumps(document))
    refused(sandbox, ["replay", "bad.json", "--out", "r.html"], expect)
    if not isinstance(document, list) and document.get("scenario") != 5:
        refused(sandbox, ["simulate", "tiny.toml", "--genome", "bad.json"], expect)


def _drop(arrays, name):
    return {k: v for k, v in arrays.items() if k != name}


@pytest.mark.parametrize("edit, expect", [
    (lambda a: _drop(a, "tick_x"), "lacks the arrays tick_x"),
    (lambda a: with_meta(a, lambda m: m.pop("format")), "does not state the format baldwin-trace-1"),
    (lambda a: {**a, "meta": np.array("[1, 2]")}, "does not state the format"),
    (lambda a: with_meta(a, lambda m: m.__setitem__("seed", -3)), "meta.seed must be an integer"),
    (lambda a: with_meta(a, lambda m: m["scenario"]["battery"].__setitem__("capacity_units", "x")),
     "battery.capacity_units = 'x'"),
    (lambda a: {**a, "tick_y": a["tick_y"][:-1]}, "the tick_* arrays differ in length"),
    (lambda a: {**a, "probs": a["probs"][:-1]}, "probs has shape"),
    (lambda a: {**a, "target_kind": a["target_kind"] + 50}, "out of range"),
    (lambda a: {**a, "genome": a["genome"][:5]}, "expected 74 genes"),
])
def test_malformed_traces_are_refused(sandbox, edit, expect):
    save_arrays(sandbox / "bad.npz", edit(trace_arrays(sandbox / "t.npz")))
    refused(sandbox, ["replay", "bad.npz", "--out", "r.html"], expect)


def test_a_trace_states_its_format(sandbox):
    assert json.loads(str(trace_arrays(sandbox / "t.npz")["meta"]))["format"] == "baldwin-trace-1"
    (sandbox / "junk.npz").write_bytes(b"PK\x03\x04 not really a zip")
    refused(sandbox, ["replay", "junk.npz", "--out", "r.html"], "is damaged or not a baldwin trace")


@pytest.mark.parametrize("damage, expect", [
    ("probs", "array probs holds Python objects"),  # NumPy would suggest loading it with pickle
    ("bytes", "not an npz archive"),  # so would NumPy of a file that is no npy or npz at all
    ("npy", "a single array, not an npz archive"),
])
def test_a_damaged_trace_is_said_to_be_damaged_never_to_need_pickle(sandbox, damage, expect):
    if damage == "bytes":
        (sandbox / "bad.npz").write_bytes(b"\x80\x04 not a trace" * 20)
    elif damage == "npy":
        np.save(sandbox / "bad.npz", np.arange(3))
        (sandbox / "bad.npz.npy").rename(sandbox / "bad.npz")
    else:
        save_arrays(sandbox / "bad.npz", {**trace_arrays(sandbox / "t.npz"), damage: np.array([{"x": 1}], dtype=object)})
    for args in (["replay", "bad.npz", "--out", "r.html"], ["plot-lifetime", "bad.npz", "--out", "p.png"]):
        outcome = refused(sandbox, args, f"bad.npz is damaged or not a baldwin trace ({expect}")
        assert "pickle" not in outcome.stderr, outcome.stderr


@pytest.mark.parametrize("study, record, expect", [
    ("generalisation", {"scenario": "a", "scale": {}, "seed": 0}, "study.json: scale = {} must be one of"),
    ("generalisation", {"scenario": "a", "scale": "tiny"}, "study.json lacks the field 'seed'"),
    ("baldwin-effect", {"scenario": "a", "scale": "tiny", "arms": "hybrid", "campaign_seeds": [0]},
     'study.json: arms = "hybrid" must be a list'),
    ("baldwin-effect", {"scenario": "a", "scale": "tiny", "arms": ["hybrid"], "campaign_seeds": [True]},
     "campaign_seeds = [true] must be an integer")])
def test_a_study_json_is_read_whole(sandbox, study, record, expect):
    (sandbox / "st").mkdir()
    (sandbox / "st" / "study.json").write_text(json.dumps(record))
    refused(sandbox, ["study", study, "--scenario", "a", "--scale", "tiny", "--out", "st"], expect)


def test_population_0_prints_nothing_but_its_error_even_with_progress(sandbox):
    refused(sandbox, POPULATION_0, "--population")  # (no --quiet: the display would start first)


def test_a_busy_run_directory_is_refused_in_process(sandbox):
    from baldwin.store.lock import RunLock

    lock = RunLock(sandbox / "run", "test").acquire()
    try:
        outcome = refused(sandbox, ["test", "run", "--seeds", "1000-1001"], "run is in use by pid")
        assert f"pid {os.getpid()}" in outcome.stderr and "`baldwin test`" in outcome.stderr
    finally:
        lock.release()
    assert run_cli(["test", "run", "--seeds", "1000-1001"], sandbox).code == 0


def test_seed_lists_are_parsed_strictly():
    assert parse_seeds(" 7, 3-4 ,3") == [3, 4, 7]
    for bad in ("1000-", "-4", "", "1_000", "1e3", "٣", "1-2-3", "5-4", "9" * 50, "9223372036854775808"):
        with pytest.raises(BaldwinError):
            parse_seeds(bad)


@pytest.mark.parametrize("env_id", ["baldwin/ForagingA-v0", "baldwin/ColorsB-v0"])
def test_envs_raise_clear_errors(env_id):
    with pytest.raises(ValueError, match="scenario must be"):
        gym.make(env_id, scenario=5)
    with pytest.raises(ValueError, match="scenario must be"):
        gym.make(env_id, scenario="b" if env_id.endswith("A-v0") else "a")
    env = gym.make(env_id)
    with pytest.raises(TypeError, match="options must be None or a dict"):
        env.reset(options="junk")
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"speed": 2})
    with pytest.raises(ValueError, match="seed must be"):
        env.reset(seed=-1)
    obs, _ = env.reset(seed=np.int64(3), options={})
    assert env.observation_space.contains(obs)
