"""Fuzzing what users hand baldwin: scenario TOML documents, genome JSON, trace files, store bytes,
seed lists and the Gymnasium envs' arguments. Each generated input goes through the command that
reads it and is held to the contract of tests/contract.py."""

from __future__ import annotations

import json
import math
import os
import shutil
import tomllib
from importlib import resources

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import event, example, given, settings
from hypothesis import strategies as st

from baldwin.errors import BaldwinError
from baldwin.evolve.genome import LAYOUT_A
from baldwin.experiments.protocol import parse_seeds
from baldwin.replay.page import TEMPLATE
from baldwin.simulate import MAX_SEED
from contract import TINY_A, check_contract, no_nan, run_cli, save_arrays, snapshot, trace_arrays

SCALARS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-(2**70), 2**70), st.booleans(),
    st.text(max_size=12), st.sampled_from([0, -1, 1, 2.5, 1e308, 5e-324, 2**63, 43200, "ENV1", "YELLOW", "a", "b", ""]),
)
HOSTILE = st.one_of(SCALARS, st.lists(SCALARS, max_size=3), st.dictionaries(st.text(max_size=6), SCALARS, max_size=2))


def paths(node, prefix=()):
    """Every path into a nested structure of dicts and lists."""
    yield prefix
    children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in children:
        yield from paths(child, (*prefix, key))


@st.composite
def mutated(draw, document):
    """`document` after one to three edits: a value set to a hostile one, a key removed or added."""
    document = json.loads(json.dumps(document))
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(list(paths(document))))
        if not path:
            return draw(HOSTILE)
        *parent_path, key = path
        parent = document
        for step in parent_path:
            parent = parent[step]
        action = draw(st.sampled_from(["set", "set", "set", "delete", "add"]))
        if action == "set":
            parent[key] = draw(HOSTILE)
        elif action == "delete":
            del parent[key]
        elif isinstance(parent, dict):
            parent[draw(st.text(max_size=8))] = draw(HOSTILE)
        else:
            parent.append(draw(HOSTILE))
    return document


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if value != value else ("inf" if value > 0 else "-inf")
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k, ensure_ascii=False)} = {toml_value(v)}" for k, v in value.items()) + "}"


def toml_document(data) -> str:
    """Any value as TOML: a table as `key = inline table` lines (anything else is malformed TOML)."""
    if not isinstance(data, dict):
        return f"value = {toml_value(data)}\n[[[\n"
    return "".join(f"{json.dumps(k, ensure_ascii=False)} = {toml_value(v)}\n" for k, v in data.items())


BUILT_IN = {k: tomllib.loads(resources.files("baldwin.scenarios").joinpath(f"{k}.toml").read_text()) for k in "ab"}
SCENARIO_TEXT = st.one_of(
    st.sampled_from("ab").flatmap(lambda k: mutated(BUILT_IN[k])).map(toml_document),
    st.sampled_from(sorted(BUILT_IN["a"])).flatmap(
        lambda section: mutated({"extends": "a", section: BUILT_IN["a"][section]})).map(toml_document),
    st.text(max_size=200),
)


def case_dir(tmp_path_factory, files: dict) -> object:
    where = tmp_path_factory.mktemp("case")
    for name, content in files.items():
        (where / name).write_bytes(content if isinstance(content, bytes) else content.encode("utf-8", "surrogatepass"))
    return where


def contract(where, args):
    before = snapshot(where)
    outcome = run_cli(args, where)
    check_contract(outcome, before, snapshot(where))
    event(f"exit {outcome.code}")
    return outcome


@settings(max_examples=settings.default.max_examples * 2)
@given(text=SCENARIO_TEXT)
@example(text='extends = "a"\nbattery = {capacity_units = inf}\n')
@example(text='extends = "a"\nbattery = {capacity_units = true}\n')
@example(text='extends = "a"\ntime = {lifetime_ticks = 1000000000000, phase_ticks = 1000000000000, phases = ["ENV1"]}\n')
@example(text='scenario = [1]\n')
def test_scenario_documents(tmp_path_factory, text):
    where = case_dir(tmp_path_factory, {"s.toml": text})
    outcome = contract(where, ["simulate", "s.toml", "--seed", "1", "--json"])
    if outcome.code == 0:
        assert math.isfinite(no_nan(outcome.stdout)["fitness"])
    else:
        assert "s.toml" in outcome.stderr


@given(raw=st.binary(max_size=300))
@example(raw='extends = "a"\n# caf\xe9\n'.encode("latin-1"))
def test_scenario_bytes(tmp_path_factory, raw):
    where = case_dir(tmp_path_factory, {"s.toml": raw})
    assert contract(where, ["simulate", "s.toml", "--json"]).code == 2


GENOME = LAYOUT_A.to_dict(LAYOUT_A.random(5, 1)[0])


@given(document=mutated(GENOME))
@example(document=[1, 2, 3])
@example(document={**GENOME, "scenario": 5})
@example(document={**GENOME, "genes": {**GENOME["genes"], "actor_hidden": True}})
@example(document={**GENOME, "genes": {**GENOME["genes"], "actor_hidden": "3"}})
@example(document={**GENOME, "genes": {**GENOME["genes"], "beta3": 10**400}})
def test_genome_documents(tmp_path_factory, document):
    where = case_dir(tmp_path_factory, {"tiny.toml": TINY_A, "g.json": json.dumps(document)})
    outcome = contract(where, ["simulate", "tiny.toml", "--genome", "g.json", "--json"])
    if outcome.code == 0:
        LAYOUT_A.from_dict(document)


def hostile_array(draw, like: np.ndarray) -> np.ndarray:
    like = np.atleast_1d(like)
    kind = draw(st.sampled_from(["shorter", "longer", "2-D", "float", "nan", "huge", "text", "empty", "bool"]))
    if kind == "shorter":
        return like[: draw(st.integers(0, max(0, len(like) - 1)))]
    if kind == "longer":
        return np.concatenate([like, like[:3]])
    if kind == "2-D":
        return np.atleast_2d(like)
    if kind in ("float", "nan", "huge"):
        out = like.astype(float) if like.dtype.kind in "iufb" else np.zeros(len(like))
        if len(out):
            out[draw(st.integers(0, len(out) - 1))] = {"float": 0.5, "nan": math.nan, "huge": 1e300}[kind]
        return out
    if kind == "text":
        return np.array(["x"] * len(like))
    return np.zeros(0) if kind == "empty" else like.astype(bool)


TRACE_ARRAYS = ["genome", "probs", "tick_x", "tick_phase", "tick_battery", "tick_active", "decision_tick",
                "decision_beta", "target_x", "target_kind", "meta"]


@settings(max_examples=settings.default.max_examples * 2)
@given(data=st.data())
def test_trace_files(pristine, tmp_path_factory, data):
    """A trace with an array changed or dropped, its meta edited, or its bytes cut and padded."""
    arrays = trace_arrays(pristine / "t.npz")
    where = case_dir(tmp_path_factory, {})
    what = data.draw(st.sampled_from(["array", "array", "drop", "meta", "meta", "bytes"]), label="edit")
    if what == "bytes":
        raw = (pristine / "t.npz").read_bytes()
        cut, junk = data.draw(st.floats(0, 1)), data.draw(st.binary(max_size=64))
        (where / "bad.npz").write_bytes(raw[: int(cut * len(raw))] + junk)
    else:
        if what == "meta":
            arrays["meta"] = np.array(json.dumps(data.draw(mutated(json.loads(str(arrays["meta"]))))))
        else:
            name = data.draw(st.sampled_from(TRACE_ARRAYS), label="array")
            if what == "drop":
                arrays.pop(name)
            else:
                arrays[name] = hostile_array(data.draw, arrays[name])
        save_arrays(where / "bad.npz", arrays)
    outcome = contract(where, ["replay", "bad.npz", "--out", "r.html"])
    if outcome.code == 0:  # a whole page, and no data ended its script early
        page = (where / "r.html").read_text()
        assert page.endswith("</body></html>\n") and page.count("</script>") == TEMPLATE.count("</script>")


STORE_COMMANDS = [["export-genome", "run", "--out", "e.json"], ["test", "run", "--seeds", "1000-1001"],
                  ["evolve", "tiny.toml", "--out", "run", "--trials", "1", "--generations", "2", "--population", "5",
                   "--quiet"], ["replay", "run", "--out", "r.html"]]


@settings(max_examples=settings.default.max_examples * 2)
@given(offset=st.floats(0, 1), junk=st.binary(min_size=1, max_size=600), truncate=st.booleans(),
       sealed=st.booleans(), command=st.sampled_from(STORE_COMMANDS))
@example(offset=0.078125, junk=b"\x80", truncate=False, sealed=False, command=STORE_COMMANDS[0])  # not UTF-8
@example(offset=0.0, junk=b"\x00", truncate=True, sealed=True, command=STORE_COMMANDS[2])  # "empty": recreated
def test_store_bytes(pristine, tmp_path_factory, offset, junk, truncate, sealed, command):
    """Damage a finished store; without its seal only quick_check and the stored values' checks are left."""
    where = case_dir(tmp_path_factory, {"tiny.toml": TINY_A})
    shutil.copytree(pristine / "run", where / "run")
    store = where / "run" / "store.sqlite"
    if not sealed:
        (where / "run" / "store.sqlite.sha256").unlink()
    size = os.path.getsize(store)
    with open(store, "r+b") as handle:
        handle.seek(int(offset * size))
        handle.write(junk)
        if truncate:
            handle.truncate()
    outcome = contract(where, command)
    if outcome.code == 0 and command[0] == "export-genome":
        LAYOUT_A.from_dict(no_nan((where / "e.json").read_text()))
    if sealed and junk != (pristine / "run" / "store.sqlite").read_bytes()[int(offset * size):][:len(junk)]:
        assert outcome.code == 2 and "seal" in outcome.stderr, outcome.stderr  # a sealed store never lies


@given(text=st.text(max_size=30) | st.from_regex(r"\A[0-9 ,\-]{0,24}\Z"))
@example(text="1000-")
@example(text="0-9223372036854775807")
def test_seed_lists(text):
    try:
        seeds = parse_seeds(text)
    except BaldwinError as err:
        assert "\n" not in str(err) and "--seeds" in str(err)
        return
    assert seeds == sorted(set(seeds)) and seeds and 0 <= seeds[0] and seeds[-1] <= MAX_SEED


ENV_ARGUMENTS = st.one_of(HOSTILE, st.none(), st.sampled_from(["a", "b", "zz", "a.toml"]))


@pytest.mark.parametrize("env_id", ["baldwin/ForagingA-v0", "baldwin/ColorsB-v0"])
@given(scenario=ENV_ARGUMENTS, seed=ENV_ARGUMENTS, options=ENV_ARGUMENTS)
@example(scenario=5, seed=None, options=None)
@example(scenario="a", seed=None, options="junk")
def test_env_arguments(env_id, scenario, seed, options):
    """An env is made and reset, or refuses with a ValueError or TypeError (never another exception)."""
    try:
        env = gym.make(env_id, scenario=scenario)
    except (ValueError, TypeError):
        return
    try:
        obs, _ = env.reset(seed=seed, options=options)
    except (ValueError, TypeError):
        return
    assert env.observation_space.contains(obs)
