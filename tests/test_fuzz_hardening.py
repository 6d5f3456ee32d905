"""Fuzzing each class of value check with inputs built to break it: traces whose fields no lifetime can
have, records and tables with one field broken, stores whose values were edited (their seal gone),
requests at and past their budgets and the memory this process may take, lengths
that are each in range but may not fit together, and statistics of samples without variance. Every
case is either refused in one line that names what is wrong, or accepted and works."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import sqlite3
import warnings

import numpy as np
import pytest
from hypothesis import assume, event, example, given
from hypothesis import strategies as st
from scipy import stats

from baldwin.analysis.baldwin_effect import ASSIMILATION_SCHEMA
from baldwin.analysis.calibration import POLICY_COLUMNS
from baldwin.analysis.tables import two_tests
from baldwin.argos.compare import OUTCOME_SCHEMA as ARGOS_OUTCOME
from baldwin.argos.lifetime import parsed as argos_parsed
from baldwin.config import load_scenario
from baldwin.errors import BaldwinError, ConfigError
from baldwin.evolve.campaign import MAX_GENERATIONS, MAX_TRIALS, MIN_POPULATION, CampaignConfig, check_request
from baldwin.evolve.ga import GAConfig
from baldwin.experiments.calibration import Budget, CalibrationStudy
from baldwin.experiments.baldwin_effect import RATES
from baldwin.experiments.baldwin_effect import STUDY_SCHEMA as BALDWIN_STUDY
from baldwin.experiments.protocol import SEED_BYTES, parse_seeds
from baldwin.experiments.study import STUDY_SCHEMA as GENERALISATION_STUDY
from baldwin.sim.registry import world
from baldwin.simulate import layout_for, lifetime_bytes, single_lifetime
from baldwin.store import records
from conftest import scenario_with
from contract import TINY_A, TINY_B, check_contract, run_cli, save_arrays, snapshot, trace_arrays

CFG_A = load_scenario("a")


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """Built once: a short trace of each scenario, and a small evolved and tested Scenario B run."""
    root = tmp_path_factory.mktemp("hardening")
    (root / "a.toml").write_text(TINY_A)
    (root / "b.toml").write_text(TINY_B)
    for args in (["simulate", "a.toml", "--seed", "1001", "--trace", "a.npz"],
                 ["simulate", "b.toml", "--seed", "1003", "--trace", "b.npz"],
                 ["evolve", "b.toml", "--out", "run", "--trials", "1", "--generations", "2", "--population", "5",
                  "--quiet"],
                 ["test", "run", "--seeds", "1000-1001"]):
        done = run_cli(args, root)
        assert done.code == 0, (args, done.stderr)
    (root / "run" / "store.sqlite.sha256").unlink()  # no seal: only the checks of the values read are left
    return root


def refused(where, args, expect: str) -> str:
    """`baldwin ARGS` in `where` is refused in one line holding `expect`, changing nothing."""
    before = snapshot(where)
    outcome = run_cli(args, where)
    check_contract(outcome, before, snapshot(where))
    assert outcome.code == 2 and expect in outcome.stderr, outcome.stderr
    return outcome.stderr


# --- traces: each field set to a value no lifetime of its scenario can have -----------------------

TRACE_EDITS = ["action", "target", "tick_action", "backwards", "repeated", "negative_tick", "past_the_end",
               "float_ticks", "battery", "probability", "summary_ticks", "died_with_charge", "cut_short", "disc"]


def broken_trace(draw, arrays: dict, cfg) -> tuple[dict, str]:
    """A copy of a trace's arrays with one field made impossible, and the words its refusal must hold."""
    arrays = {name: value.copy() for name, value in arrays.items()}
    meta = json.loads(str(arrays["meta"]))
    tick, n_decisions, n_ticks = arrays["decision_tick"], len(arrays["decision_tick"]), len(arrays["tick_x"]) - 1
    n_actions, n_heads = len(world(cfg).action_names), len(world(cfg).target_names)
    i = draw(st.integers(0, n_decisions - 2), label="decision")
    edit = draw(st.sampled_from(TRACE_EDITS), label="edit")
    event(f"{cfg.scenario}: {edit}")
    if edit == "action":
        arrays["decision_action"][i] = draw(st.integers(n_actions, 2**31 - 1) | st.integers(-(2**31), -1))
        return arrays, "action or target index is out of range"
    if edit == "target":
        arrays["decision_target"][i] = draw(st.integers(max(n_heads, 0), 2**31 - 1) | st.integers(-(2**31), -1)
                                            .filter(lambda v: n_heads or v != -1))
        return arrays, "action or target index is out of range"
    if edit == "disc":  # the geometry beside the lifetime: a moving disc with a coordinate or radius no world has
        frames, discs = draw(st.sampled_from([1, n_ticks + 1])), draw(st.integers(1, 3))
        scene = np.full((frames, discs, 3), 0.1, dtype=np.float32)
        column = draw(st.integers(0, 2), label="coordinate (2: the radius)")
        bad = st.sampled_from([math.nan, math.inf, -math.inf]) | (st.floats(-1e30, 0.0) if column == 2 else st.nothing())
        scene[draw(st.integers(0, frames - 1)), draw(st.integers(0, discs - 1)), column] = draw(bad)
        arrays["scene_discs"] = scene
        return arrays, "scene_discs"
    if edit == "tick_action":
        j = draw(st.integers(0, n_ticks))
        arrays["tick_" + draw(st.sampled_from(["action", "target"]))][j] = draw(st.integers(-128, -2))
        return arrays, "a tick's action or target index is out of range"
    if edit == "backwards":
        tick[i], tick[i + 1] = tick[i + 1], tick[i]
    elif edit == "repeated":
        tick[i + 1] = tick[i]
    elif edit == "negative_tick":
        tick[0] = draw(st.integers(-(2**31), -1))
    elif edit == "past_the_end":
        tick[-1] = draw(st.integers(n_ticks, 2**31 - 1))
    elif edit == "float_ticks":
        arrays["decision_tick"] = tick.astype(float) + draw(st.sampled_from([0.0, 0.5]))
        return arrays, "ticks, phases, actions and targets must be integers"
    if edit in ("backwards", "repeated", "negative_tick", "past_the_end"):
        return arrays, "decision ticks do not rise within the lifetime"
    if edit == "battery":
        capacity = cfg.battery.capacity_units
        arrays["tick_battery"][draw(st.integers(0, n_ticks))] = draw(
            st.floats(-1e30, -1e-3) | st.floats(capacity * 1.001, 1e30) | st.sampled_from([math.nan, math.inf]))
        return arrays, "battery"
    if edit == "probability":
        row, column = draw(st.integers(0, n_decisions - 1)), draw(st.integers(0, arrays["probs"].shape[1] - 1))
        arrays["probs"][row, column] = draw(st.floats(-1e30, -1e-9) | st.floats(1 + 1e-9, 1e30)
                                            | st.sampled_from([math.nan, -math.inf]))
        return arrays, "a probability is not a number in [0, 1]"
    if edit == "summary_ticks":
        meta["summary"]["ticks"] = draw(st.integers(0, 10**6).filter(lambda v: v != n_ticks))
        expect = "its summary says"
    elif edit == "died_with_charge":  # a death its battery contradicts
        assume(arrays["tick_battery"][-1] > 0)
        meta["summary"]["died"] = True
        expect = "its summary says the learner died, but its last battery level is not 0"
    else:  # "cut_short": the lifetime's last ticks and decisions gone, its summary kept in step
        end = draw(st.integers(1, n_ticks - 1))
        kept = int(np.sum(tick < end))
        assume(arrays["tick_battery"][end] > 0)
        for name in [n for n in arrays if n.startswith("tick_")]:
            arrays[name] = arrays[name][: end + 1]
        for name in [n for n in arrays if n.startswith("decision_")] + ["probs"]:
            arrays[name] = arrays[name][:kept]
        meta["summary"]["ticks"] = end
        expect = "before the lifetime's" if not meta["summary"]["died"] else "but its last battery level is not 0"
    arrays["meta"] = np.array(json.dumps(meta))
    return arrays, expect


@given(data=st.data(), scenario=st.sampled_from("ab"))
def test_a_trace_with_an_impossible_field_is_refused_naming_it(made, tmp_path_factory, data, scenario):
    cfg = load_scenario(str(made / f"{scenario}.toml"))
    arrays, expect = broken_trace(data.draw, trace_arrays(made / f"{scenario}.npz"), cfg)
    where = tmp_path_factory.mktemp("trace")
    save_arrays(where / "bad.npz", arrays)
    message = refused(where, ["replay", "bad.npz", "--out", "r.html"], "bad.npz is not a valid baldwin trace")
    assert expect in message and "pickle" not in message, message


@pytest.mark.parametrize("value, expect", [(-0.05, "has a radius that is not positive"), (0.0, "radius that is not positive"),
                                           (math.inf, "must be finite floats")])
def test_a_trace_whose_disc_no_world_has_is_refused(made, tmp_path, value, expect):
    arrays = trace_arrays(made / "a.npz")
    scene = np.full((len(arrays["tick_x"]), 2, 3), 0.1, dtype=np.float32)
    scene[-1, 1, 2 if value <= 0 else 1] = value
    save_arrays(tmp_path / "bad.npz", {**arrays, "scene_discs": scene})
    assert expect in refused(tmp_path, ["replay", "bad.npz", "--out", "r.html"], "scene_discs")


def test_the_unbroken_traces_load(made, tmp_path):
    for scenario in "ab":
        save_arrays(tmp_path / "t.npz", trace_arrays(made / f"{scenario}.npz"))
        assert run_cli(["replay", "t.npz", "--out", "r.html"], tmp_path).code == 0


# --- records: every JSON record and CSV table read back whole, one field or cell broken -------------


def argos_record(cfg) -> dict:
    """A lifetime result as ARGoS3's loop functions write it, of a learner that lives 100 ticks."""
    kind, phases = world(cfg), len(cfg.time.phases)
    return {"ticks": 100, "died": True, "non_finite": False, "battery_sum": 50.5, "battery": 0.0,
            "counts": [[1] * kind.n_counts for _ in range(phases)], "phase_battery": [0.5] * phases,
            "decisions": [[0, 0, 0 if kind.target_names else -1], [40, len(kind.action_names) - 1, -1 + bool(kind.target_names)]],
            "poses": [[0, 0.1, -0.2, 3.0], [100, 0.3, 0.2, -3.0]], "targets_moved_max_m": 0.0}


RECORDS = {  # name -> (a valid record, how it is read: text -> the checked record)
    "argos a": (argos_record(CFG_A), lambda text: argos_parsed(CFG_A, text, "result.json")),
    "argos b": (argos_record(load_scenario("b")), lambda text: argos_parsed(load_scenario("b"), text, "result.json")),
    "generalisation study.json": ({"scenario": "b", "scale": "tiny", "seed": 3},
                                  lambda text: records.parse(text, GENERALISATION_STUDY, "study.json", "fix")),
    "argos compare_last.json": ({"seeds": [1000, 1001], "occlusions": False, "fitness_mannwhitney_p": 0.5,
                                 "fitness_wilcoxon_p": 1.0, "identical_lifetimes": 2},
                                lambda text: records.parse(text, ARGOS_OUTCOME, "compare_last.json", "fix")),
    "baldwin-effect study.json": ({"scenario": "a", "scale": "quick", "arms": ["hybrid", "innate"], "campaign_seeds": [0, 2]},
                                  lambda text: records.parse(text, BALDWIN_STUDY, "study.json", "fix")),
}
WRONG = st.sampled_from([None, True, "3", [], {}, -1, 10**12, 0.5, "NaN", "Infinity", [[1, 2]], [None], ["x"]])


@given(name=st.sampled_from(sorted(RECORDS)), data=st.data())
@example(name="argos a", data=None)  # (None: the record whole, accepted)
def test_a_record_with_one_field_missing_or_wrong_is_refused_naming_it(name, data):
    record, read = RECORDS[name]
    if data is None:
        assert read(json.dumps(record)).keys() == record.keys()
        return
    field = data.draw(st.sampled_from(sorted(record)), label="field")
    broken = dict(record)
    if data.draw(st.booleans(), label="missing"):
        del broken[field]
        expect = f"lacks the field {field!r}"
    else:
        broken[field] = data.draw(WRONG, label="value")
        expect = f"{field} = "
    text = json.dumps(broken).replace('"NaN"', "NaN").replace('"Infinity"', "Infinity")  # JSON's non-finite tokens
    try:
        got = read(text)
    except BaldwinError as err:
        assert "\n" not in str(err) and expect in str(err), err
        event(f"{name}: refused")
        return
    # accepted: only where the value is one the field may hold (no field is null, an object or
    # non-finite), and read as written, never coerced
    event(f"{name}: {field} = {broken[field]!r} accepted")
    assert field in broken and broken[field] not in (None, {}, [None], ["x"]), (field, broken[field])
    assert not isinstance(broken[field], float) or math.isfinite(broken[field])
    assert np.array_equal(np.asarray(got[field], dtype=object), np.asarray(broken[field], dtype=object)) \
        or (isinstance(got[field], np.ndarray) and got[field].size == 0 == len(broken[field])), (got[field], broken[field])


TABLES = {  # name -> (schema, a valid row): the CSV tables baldwin reads back
    "policies.csv": (POLICY_COLUMNS, {"cohort": "ppo-20000", "survived": "1", "fitness": "1.25", "mean_energy": "0.5"}),
    "assimilation": (ASSIMILATION_SCHEMA, {"arm": "hybrid", "campaign_seed": "0", "trial": "1", "generation": "2", "learning": "on",
                                           "success": "0.5", "fitness": "1.5", "mean_energy": "0.25",
                                           **{rate: "0.01" for rate in RATES}}),
}


@given(name=st.sampled_from(sorted(TABLES)), data=st.data())
def test_a_table_with_one_cell_wrong_is_refused_naming_its_line_and_column(name, data, tmp_path_factory):
    schema, row = TABLES[name]
    column = data.draw(st.sampled_from(sorted(c for c in schema if schema[c] is not None)), label="column")
    text = data.draw(st.sampled_from(["", "x", "nan", "inf", "-inf", "1e400", "-1", "2", "0.5", "True", " 1"]), label="cell")
    path = tmp_path_factory.mktemp("table") / "t.csv"
    path.write_text(",".join(row) + "\n" + ",".join(row.values()) + "\n" + ",".join({**row, column: text}.values()) + "\n")
    try:
        found = records.read_table(path, schema, "fix")
    except BaldwinError as err:
        assert f"line 3: {column} = " in str(err) and "\n" not in str(err), err
        event("refused")
        return
    value = found[1][column]  # accepted: a finite number of the column's kind
    event("accepted")
    assert isinstance(value, (int, float)) and math.isfinite(value) and text not in ("", "x", "nan", "inf", "True"), (column, text)


@pytest.mark.parametrize("edit, expect", [
    (lambda r: r.update(ticks=10), "hold a tick past the lifetime's 10"),
    (lambda r: r.update(decisions=[[0, 7, -1]]), "decisions = [[0, 7, -1]] must be integers"),
    (lambda r: r.update(counts=[[1]]), "counts = [[1]] must be integers of shape"),
    (lambda r: r.update(battery_sum=float("nan")), "battery_sum = NaN must be a finite number")])
def test_an_argos_result_out_of_its_worlds_range_is_refused(edit, expect):
    record = argos_record(CFG_A)
    edit(record)
    with pytest.raises(BaldwinError, match=re.escape(expect)):
        argos_parsed(CFG_A, json.dumps(record), "result.json")


@pytest.mark.parametrize("edit, expect", [
    (None, None), (lambda csv, js: (csv.replace("0.95", "nan"), js), "line 2: baldwin = 'nan' must be a finite number"),
    (lambda csv, js: (csv.replace(",0.01\n", "\n"), js), "line 2 does not hold one value per column"),
    (lambda csv, js: (csv, js.replace('"occlusions": false, ', "")), "lacks the field 'occlusions'")])
def test_the_report_reads_an_argos_comparison_whole(tmp_path, edit, expect):
    from baldwin.analysis.report import argos_tables

    table = "metric,baldwin,argos,difference\nsurvival,0.95,0.96,0.01\n"
    summary = json.dumps({"seeds": [1000], "occlusions": False, "fitness_mannwhitney_p": 0.5, "fitness_wilcoxon_p": 1.0,
                          "identical_lifetimes": 1})
    if edit is not None:
        table, summary = edit(table, summary)
    (tmp_path / "argos").mkdir()
    (tmp_path / "argos" / "compare_last.csv").write_text(table)
    (tmp_path / "argos" / "compare_last.json").write_text(summary)
    if expect is None:
        found = argos_tables(tmp_path, "a", tmp_path)
        assert [t.rows for t in found] == [[["survival", 0.95, 0.96, 0.01]]] and "occlusions off" in found[0].sentence
    else:
        with pytest.raises(BaldwinError, match=re.escape(expect)):
            argos_tables(tmp_path, "a", tmp_path)


# --- stores: one value edited by another tool, the seal gone ---------------------------------------

SCALARS = {  # column -> values outside what a lifetime can have (SQLite keeps no NaN in a REAL: as text)
    "fitness": st.sampled_from([math.inf, -math.inf, 1e301, -1e301, "nan", "inf"]),
    "survived": st.floats(-1e300, -1e-300) | st.floats(1 + 1e-12, 1e300) | st.sampled_from([math.inf, "nan"]),
    "ticks": st.floats(-1e300, -1e-300) | st.sampled_from([math.inf, "-inf", "nan"]),
    "mean_energy": st.floats(-1e300, -1e-300) | st.floats(1.001, 1e300) | st.sampled_from([math.inf, "nan"]),
}
BLOBS = {"genome": "<f8", "counts": "<i8", "extra": "<f8"}


def where_of(table: str, key: tuple) -> str:
    """The row as a refusal names it."""
    if table == "tests":
        trial, cohort, seed = key
        return f"trial {trial + 1}, {cohort} elite, seed {seed}"
    trial, generation, idx = key
    return f"trial {trial + 1}, generation {generation + 1}, individual {idx + 1}"


@given(table=st.sampled_from(["individuals", "tests"]), data=st.data())
def test_a_store_value_no_lifetime_has_is_refused_naming_table_and_row(made, tmp_path_factory, table, data):
    where = tmp_path_factory.mktemp("store")
    shutil.copytree(made / "run", where / "run", ignore=shutil.ignore_patterns("report"))
    store = where / "run" / "store.sqlite"
    columns = "trial, cohort, seed" if table == "tests" else "trial, generation, idx"
    db = sqlite3.connect(store)
    try:
        rows = db.execute(f"SELECT rowid, {columns} FROM {table} ORDER BY rowid").fetchall()
        draw = data.draw
        rowid, *key = rows[draw(st.integers(0, len(rows) - 1), label="row")]
        column = draw(st.sampled_from([*SCALARS, *BLOBS]), label="column")
        event(f"{table}.{column}")
        if column in SCALARS:
            value = draw(SCALARS[column], label="value")
        else:
            array = np.frombuffer(db.execute(f"SELECT {column} FROM {table} WHERE rowid = ?", (rowid,)).fetchone()[0],
                                  dtype=BLOBS[column]).copy()
            assume(len(array))
            if draw(st.booleans(), label="cut"):
                value = array[: draw(st.integers(0, len(array) - 1))].tobytes()  # a blob of the wrong size
            else:
                array[draw(st.integers(0, len(array) - 1))] = (draw(st.integers(-(2**63), -1)) if column == "counts"
                                                               else draw(st.sampled_from([math.nan, math.inf, -math.inf])))
                value = array.tobytes()
        db.execute(f"UPDATE {table} SET {column} = ? WHERE rowid = ?", (value, rowid))
        db.commit()
    finally:
        db.close()
    message = refused(where, ["report", "run"], f"table {table}, {where_of(table, tuple(key))}: ")
    assert "store edited by another tool" in message, message


# --- budgets: at their limits accepted, past them refused, by evolve and calibrate alike -----------


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """A calibration study's checks of its campaigns (nothing opened: they run before any study is)."""
    return CalibrationStudy("a", tmp_path_factory.mktemp("cal") / "study", Budget(), constraints={})



def verdict(check) -> str | None:
    """None where `check()` accepts, else its one-line refusal."""
    try:
        check()
    except BaldwinError as err:
        message = str(err)
        assert "\n" not in message
        return message
    return None


COUNTS = {"trials": MAX_TRIALS, "generations": MAX_GENERATIONS, "training_seeds": MAX_TRIALS}


@given(name=st.sampled_from(sorted(COUNTS)), offset=st.integers(-2, 2), far=st.integers(-(2**70), 2**70),
       near=st.booleans())
@example(name="trials", offset=1, far=0, near=True)  # one past the limit
@example(name="generations", offset=0, far=0, near=True)  # at the limit
def test_counts_at_their_limit_are_accepted_and_past_it_refused(study, name, offset, far, near):
    top = COUNTS[name]
    value = top + offset if near else far
    message = verdict(CampaignConfig(**{name: value}).check)
    flag = "--" + name.replace("_", "-")
    assert (message is None) == (1 <= value <= top), message
    event("accepted" if message is None else "refused")
    if message is not None:
        assert message == f"{flag} must be an integer in [1, {top:,}], got {value!r}"
    if name != "training_seeds" and value >= 1:  # calibrate's campaigns: the same verdict, its own flag
        budget = Budget(campaign_trials=value if name == "trials" else 1, generations=value if name == "generations" else 1,
                        population=MIN_POPULATION)
        study.budget = budget
        theirs = verdict(lambda: study.check_campaigns(CFG_A))
        assert theirs == (None if message is None else message.replace("--trials", "--campaign-trials"))


@given(limit_mb=st.integers(1, 512), training_seeds=st.integers(1, 5), offset=st.integers(-3, 3))
@example(limit_mb=1, training_seeds=1, offset=0)
@example(limit_mb=1, training_seeds=1, offset=1)
def test_a_generation_at_the_memory_limit_is_accepted_and_one_past_it_refused(study, limit_mb, training_seeds, offset):
    cfg = CFG_A
    fits = limit_mb * 2**20 // (lifetime_bytes(cfg) * training_seeds)  # the largest population that fits
    population = fits + offset
    assume(population >= MIN_POPULATION)
    previous = os.environ.get("BALDWIN_MEMORY_LIMIT_MB")
    os.environ["BALDWIN_MEMORY_LIMIT_MB"] = str(limit_mb)
    try:
        message = verdict(lambda: check_request(cfg, CampaignConfig(training_seeds=training_seeds), GAConfig(population)))
        study.budget = Budget(campaign_trials=1, generations=1, population=population)
        theirs = verdict(lambda: study.check_campaigns(cfg)) if training_seeds == CampaignConfig.training_seeds else message
        seeds = verdict(lambda: parse_seeds(f"0-{population - 1}"))  # a seed list's own estimate
    finally:
        if previous is None:
            del os.environ["BALDWIN_MEMORY_LIMIT_MB"]
        else:
            os.environ["BALDWIN_MEMORY_LIMIT_MB"] = previous
    assert (message is None) == (offset <= 0), message
    event("accepted" if message is None else "refused")
    assert theirs == message
    if message is not None:
        assert f"--population {population:,}" in message and f"limit of {limit_mb:,}.0 MB" in message, message
    assert (seeds is None) == (population * SEED_BYTES <= limit_mb * 2**20), seeds


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    """A stand-in for the kernel files the memory limit reads (cgroup v2 and /proc)."""
    root = tmp_path_factory.mktemp("system")
    (root / "cgroup").mkdir()
    (root / "proc" / "self").mkdir(parents=True)
    return root


@given(address_space=st.none() | st.integers(2**20, 2**42), mapped_pages=st.integers(0, 2**22),
       cgroup=st.none() | st.tuples(st.integers(2**20, 2**42), st.integers(0, 2**42)),
       available_kb=st.none() | st.integers(0, 2**32), configured_mb=st.none() | st.integers(1, 2**22),
       seeds=st.integers(1, 10**9))
@example(address_space=2500000 * 1024, mapped_pages=100_000, cgroup=None, available_kb=2**24, configured_mb=None,
         seeds=95_000_001)  # `ulimit -v 2500000` and 95 million seeds: refused, never listed
def test_the_memory_limit_is_the_least_this_process_may_really_take(system, address_space, mapped_pages, cgroup,
                                                                     available_kb, configured_mb, seeds):
    import resource

    from baldwin.store import limits

    page = os.sysconf("SC_PAGE_SIZE")
    (system / "proc" / "self" / "statm").write_text(f"{mapped_pages} 0 0 0 0 0 0\n")
    (system / "proc" / "meminfo").write_text("MemTotal: 1 kB\n" + ("" if available_kb is None else f"MemAvailable: {available_kb} kB\n"))
    (system / "cgroup" / "memory.max").write_text("max\n" if cgroup is None else f"{cgroup[0]}\n")
    (system / "cgroup" / "memory.current").write_text(f"{0 if cgroup is None else cgroup[1]}\n")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(limits, "CGROUP", system / "cgroup")
        patch.setattr(limits, "PROC", system / "proc")
        hard = resource.getrlimit(resource.RLIMIT_AS)[1]
        patch.setattr(resource, "getrlimit", lambda which: (resource.RLIM_INFINITY if address_space is None else address_space, hard))
        if configured_mb is None:
            patch.delenv("BALDWIN_MEMORY_LIMIT_MB", raising=False)
        else:
            patch.setenv("BALDWIN_MEMORY_LIMIT_MB", str(configured_mb))
        limit = limits.memory_limit_bytes()
        refusal = verdict(lambda: parse_seeds(f"0-{seeds - 1}")) if seeds * SEED_BYTES > limit else "fits"
    machine = os.sysconf("SC_PHYS_PAGES") * page
    stated = configured_mb * 2**20 if configured_mb else min(machine, cgroup[0] if cgroup else machine) // 2
    usable = [b for b in (None if address_space is None else max(address_space - mapped_pages * page, 0),
                          None if cgroup is None else max(cgroup[0] - cgroup[1], 0),
                          None if available_kb is None else available_kb * 1024) if b is not None]
    assert limit == min([stated, *usable])
    event("the system's bound" if limit < stated else "the stated limit")
    if refusal != "fits":  # refused from the range's ends, before one seed is listed
        assert refusal is not None and f"({seeds:,} seeds)" in refusal and "give fewer seeds" in refusal, refusal


# --- lengths: each in range, together refused naming both, or accepted and simulable ----------------

GEOMETRY = {  # what each scenario's lengths are set relative to: the half of the arena's shorter side
    "a": ("start.wall_margin_m", [(2.5, 3.5), (3.0, 3.0), (4.0, 3.2)]),
    "b": ("start.half_extent_m", [(4.0, 4.0), (3.6, 3.6), (3.6, 5.0)]),
    "b_moving": ("wander.wall_margin_m", [(4.0, 4.0), (3.6, 3.6), (5.0, 3.6)]),
}


@given(base=st.sampled_from(sorted(GEOMETRY)), data=st.data())
def test_lengths_that_cannot_fit_together_are_refused_naming_both(base, data):
    margin, arenas = GEOMETRY[base]
    width, length = data.draw(st.sampled_from(arenas), label="arena")
    radius = data.draw(st.floats(0.02, 0.2), label="body radius")
    half = min(width, length) / 2
    edge = half - (0 if margin.startswith("wander") else radius)  # where the lengths stop fitting
    least = 0.001 if margin.endswith("half_extent_m") else 0.0  # (an extent is positive, a margin may be 0)
    value = data.draw(st.sampled_from([edge, least]) | st.floats(least, 2 * half), label=margin)
    seed = data.draw(st.integers(0, 2**16), label="seed")
    overrides = {"arena.width_m": width, "arena.length_m": length, "physics.body_radius_m": radius, margin: value,
                 "time.lifetime_ticks": 400 if base == "a" else 300, "time.phase_ticks": 100}
    if base == "b_moving":
        overrides.update({"wander.speed_cm_s": 2.0, "wander.turn_deg_s": 30.0})
    too_long = {"a": value + radius >= half, "b": value + radius > half, "b_moving": value >= half}[base]  # as documented
    bodies_overlap = base != "a" and 0.25 <= 2 * radius  # ColorBots are bodies too: their capture radius must clear them
    try:
        cfg = scenario_with(base[0], **overrides)
    except ConfigError as err:
        message = str(err)
        named = ([margin, "physics.body_radius_m" if margin.startswith("start") else "arena.width_m"] if too_long
                 else ["bots.capture_radius_m", "physics.body_radius_m"])
        assert (too_long or bodies_overlap) and all(f"{field} = " in message for field in named), message
        event(f"{base}: refused, {named[0]}")
        return
    assert not (too_long or bodies_overlap)
    event(f"{base}: accepted and simulated")
    result = single_lifetime(cfg, layout_for(cfg).random(seed, 1)[0], seed).lifetime(0)
    assert 0 < result["ticks"] <= cfg.time.lifetime_ticks and math.isfinite(result["fitness"])


# --- statistics: samples without variance are a known case, never a third-party warning -------------

SAMPLES = st.lists(st.sampled_from([0.0, 1.0, 0.3, 1.7182818284590453]) | st.floats(-10, 10), min_size=1, max_size=12)


@given(a=SAMPLES | SAMPLES.map(lambda v: [v[0]] * len(v)), b=SAMPLES | SAMPLES.map(lambda v: [v[0]] * len(v)))
@example(a=[1.0] * 5, b=[1.0] * 5)
@example(a=[0.0] * 5, b=[1.0] * 5)
@example(a=[1.0] * 5, b=[0.0, 1.0, 1.0, 1.0, 1.0])
@example(a=[0.0, 4.959207074330454e-279], b=[0.0, 4.959207074330454e-279])  # variances that underflow to 0
def test_the_t_test_is_nan_exactly_where_undefined_and_nothing_warns(a, b):
    a, b = np.array(a), np.array(b)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t, p, u, u_p = two_tests(a, b)
    without_spread = lambda v: bool(np.all(v == v[0])) or float(np.mean((v - np.mean(v)) ** 2)) == 0.0  # noqa: E731
    undefined = len(a) + len(b) < 3 or (without_spread(a) and without_spread(b))
    event("t-test undefined" if undefined else "t-test")
    assert np.isnan(t) == np.isnan(p) == undefined
    assert 0 <= u_p <= 1 and u == stats.mannwhitneyu(b, a, alternative="two-sided").statistic
    if not undefined:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            expected = stats.ttest_ind(b, a)
        assert (t, p) == (float(expected.statistic), float(expected.pvalue)) or np.isnan(expected.pvalue)
