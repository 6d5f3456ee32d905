"""What the docs say is refused is refused. Every sentence of docs/ that says something is refused
(docs/guarantees.md aside: test_guarantees.py holds its named tests) is held by a case here: a
command run in a sandbox and refused as the sentence says, or a named test that refuses it. A new
sentence about a refusal needs its case (the last test finds any sentence without one), and a case
whose words left the docs fails too."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from contract import TINY_A, check_contract, fresh_copy, run_cli, snapshot

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
BEARING = 'extends = "a"\n[learner]\nmodel = "a_bearing"\n'
ROBOTS = TINY_A + '[robots]\ncount = 2\ncompanions = "clones"\n'

LIVE = [  # (doc, words of its sentence, files written first, the command, words of its one-line refusal)
    ("howto/new-learner.md", "`a_bearing` refuses `[noise]` and `[robots]`",
     {"x.toml": BEARING + "[noise]\ndistance_sd_m = 0.1\n"}, ["simulate", "x.toml", "--seed", "1", "--json"],
     "it does not combine with [noise]"),
    ("howto/new-learner.md", "`a_bearing` refuses `[noise]` and `[robots]`",
     {"x.toml": BEARING + '[robots]\ncount = 2\ncompanions = "clones"\n'}, ["simulate", "x.toml", "--seed", "1", "--json"],
     "it does not combine with [robots]"),
    ("howto/new-learner.md", "one whose world is the other kind, is refused",
     {"x.toml": 'extends = "b"\n[learner]\nmodel = "a_bearing"\n'}, ["simulate", "x.toml", "--seed", "1", "--json"],
     "learner.model = 'a_bearing'"),
    ("scenarios.md", "with\n`[robots]` they refuse, in one line", {"r.toml": ROBOTS}, ["replay", "r.toml", "--out", "r.html"],
     "a replay runs one lone learner"),
    ("scenarios.md", "with\n`[robots]` they refuse, in one line", {"r.toml": ROBOTS},
     ["simulate", "r.toml", "--seed", "1", "--trace", "t2.npz"], "runs one lone learner"),
    ("scenarios.md", "a population smaller\nthan `count`", {"r.toml": TINY_A + '[robots]\ncount = 8\ncompanions = "population"\n'},
     ["evolve", "r.toml", "--out", "rp", "--population", "5", "--trials", "1", "--generations", "1", "--quiet"],
     "needs --population 8 or more"),
    ("howto/runs.md", "`--campaign-seeds` beside `--seed`", {},
     ["reproduce", "--scale", "quick", "--seed", "1", "--campaign-seeds", "0-1", "--out", "cs"], "exclude each other"),
    ("howto/runs.md", "a malformed or downward range such as `3-1`", {},
     ["reproduce", "--scale", "quick", "--campaign-seeds", "3-1", "--out", "cs"], "runs downwards"),
    ("generalisation.md", "a rerun with others is\nrefused", {"st/study.json": '{"scenario": "b", "scale": "tiny", "seed": 0}'},
     ["study", "generalisation", "--scenario", "a", "--scale", "tiny", "--out", "st"], "holds a study of"),
]

HELD = {  # (doc, words of its sentence) -> the test that refuses what it says
    ("argos.md", "random positions), or with a body other than the foot-bot's,\nis refused in one line"):
        "test_argos.py::test_worlds_argos_does_not_model_are_refused_in_one_line",
    ("assumptions.md", "the config refuses only a spacing that"): "test_generalisation.py::test_infeasible_spacing_is_refused_in_one_line",
    ("assumptions.md", "a higher one only refuses finer grids"):
        "test_maze.py::test_passages_narrower_than_the_body_allows_are_refused_in_one_line",
    ("assumptions.md", "refuses a store whose"): "test_optimizers.py::test_cmaes_refuses_a_history_its_replay_does_not_give",
    ("optimizers.md", "a store whose samples the replay does not give is refused"):
        "test_optimizers.py::test_cmaes_refuses_a_history_its_replay_does_not_give",
    ("calibration.md", "is refused, in the built-in table and in a `--space` file alike"):
        "test_calibrate.py::test_space_file_replaces_the_table_and_is_checked",
    ("calibration.md", "a rerun with anything else\nis refused with one line naming the differences"):
        "test_calibrate.py::test_cli_runs_resumes_and_refuses",
    ("explanation/architecture.md", "a wrong value is refused in one line before anything runs"):
        "test_refusals.py::test_scenario_values_are_checked",
    ("explanation/architecture.md", "it also refuses any import cycle"): "test_import_graph.py::test_a_cycle_is_found",
    ("explanation/beyond.md", "Every input is validated and refused in one line"): "test_fuzz_cli.py",
    ("howto/runs.md", "a store changed behind baldwin's back is refused"):
        "test_refusals.py::test_damage_inside_stored_values_breaks_the_seal",
    ("howto/runs.md", "A different configuration is refused with the keys that differ"):
        "test_campaign.py::test_refusals_are_one_line_exit_2",
    ("howto/runs.md", "a second one is refused, naming the owner"):
        "test_guarantees.py::test_a_second_owner_is_refused_and_a_killed_owners_lock_is_taken_over",
    ("howto/runs.md", "is refused with the key that differs"): "test_campaign.py::test_refusals_are_one_line_exit_2",
    ("howto/runs.md", "An `--out`\nholding anything else (a single-seed run, say) is refused"):
        "test_campaign_seeds.py::test_an_out_holding_other_results_is_refused",
    ("reference/scenario-keys.md", "a wrong value is refused in one line naming the key"):
        "test_refusals.py::test_scenario_values_are_checked",
    ("rl.md", "It refuses what the env refuses"): "test_env_options.py::test_flattened_action_refuses_what_the_env_refuses",
    ("rl.md", "another wrapper is refused with a pointer to `vectorization_mode=\"sync\"`"):
        "test_vector_env.py::test_vector_env_calls_the_single_env_world_by_world_and_refuses_what_it_lacks",
    ("rl.md", "Gymnasium's `make_vec` refuses `vector_kwargs` and `wrappers` for every custom vector env"):
        "test_vector_env.py::test_gymnasiums_own_make_vec_refuses_what_baldwin_lets_it_take_for_its_ids",
    ("rl.md", "a config of the other world kind is refused with a `ValueError`"):
        "test_env_options.py::test_a_config_of_the_other_kind_is_named_whole",
    ("scenarios.md", "A bad file is refused with one line naming the field"): "test_refusals.py::test_scenario_values_are_checked",
    ("scenarios.md", "cycles refused"): "test_schedules.py::test_bad_schedules_are_named_in_one_line",
    ("scenarios.md", "the config refuses cells narrower than 3 body radii"):
        "test_maze.py::test_passages_narrower_than_the_body_allows_are_refused_in_one_line",
    ("scenarios.md", "The config refuses more learners\nthan a quarter packing of the arena holds"):
        "test_robots.py::test_an_arena_too_small_for_the_learners_is_refused",
    ("scenarios.md", "The config refuses a clearance that leaves no room, and a spacing that no placement could meet"):
        "test_generalisation.py::test_infeasible_spacing_is_refused_in_one_line",
    ("tutorials/own-task.md", "A mistake in the file is refused in one line that names the field"):
        "test_refusals.py::test_scenario_values_are_checked",
}


def _flat(text: str) -> str:
    return " ".join(text.split())


def _in_doc(doc: str, words: str) -> bool:
    return _flat(words) in _flat((DOCS / doc).read_text())


@pytest.mark.parametrize("doc, words, files, args, expect", LIVE, ids=[f"{c[0]}: {c[4]}" for c in LIVE])
def test_what_a_doc_says_is_refused_is_refused(pristine, tmp_path, doc, words, files, args, expect):
    assert _in_doc(doc, words), f"docs/{doc} no longer says {words!r}: update the case"
    sandbox = fresh_copy(pristine, tmp_path / "sandbox")
    for name, text in files.items():
        (sandbox / name).parent.mkdir(parents=True, exist_ok=True)
        (sandbox / name).write_text(text)
    before = snapshot(sandbox)
    outcome = run_cli(args, sandbox)
    check_contract(outcome, before, snapshot(sandbox))
    assert outcome.code == 2 and expect in outcome.stderr, outcome.stderr


def test_baselines_with_robots_play_alone_as_documented(pristine, tmp_path):
    """docs/scenarios.md: the scripted strategies are not refused with [robots]; they play alone."""
    assert _in_doc("scenarios.md", "`baldwin baselines` plays its scripted strategies alone (their\nrows are labelled `(alone)`)")
    sandbox = fresh_copy(pristine, tmp_path / "sandbox")
    (sandbox / "r.toml").write_text(ROBOTS)
    outcome = run_cli(["baselines", "r.toml", "--seeds", "1000"], sandbox)
    assert outcome.code == 0 and "(alone)" in outcome.stdout, outcome.stderr


@pytest.mark.parametrize("scenario, overrides, option", [
    ("a_noise", {}, "[noise]"), ("a_fault", {}, "[fault]"), ("b_moving", {}, "[wander]"), ("a_obstacles", {}, "[obstacles]"),
    ("a_robots", {}, "[robots]"), ("a", {"packs.random_positions.min_spacing_m": 0.4, "packs.random_positions.wall_clearance_m": 0.2,
            "packs.random_positions.max_attempts": 100}, "[packs.random_positions]")])
def test_argos_refuses_each_option_its_doc_lists(scenario, overrides, option):
    from baldwin.argos.experiment import check_supported
    from baldwin.config import load_scenario
    from baldwin.errors import BaldwinError
    from conftest import scenario_with

    assert _in_doc("argos.md", "(`[noise]`, `[fault]`,\n`[wander]`, `[obstacles]`, `[robots]`, random positions)")
    with pytest.raises(BaldwinError, match=re.escape(f"this scenario adds {option}")):
        check_supported(scenario_with(scenario, **overrides) if overrides else load_scenario(scenario))


@pytest.mark.parametrize("doc, words", sorted(HELD))
def test_each_refusal_held_by_a_test_names_one_that_exists(doc, words):
    assert _in_doc(doc, words), f"docs/{doc} no longer says {words!r}: update the case"
    file, _, name = HELD[doc, words].partition("::")
    source = (ROOT / "tests" / file).read_text()
    assert not name or re.search(rf"^def {name}\(", source, re.M), f"{HELD[doc, words]} does not exist"


def test_every_sentence_of_the_docs_about_a_refusal_has_its_case():
    covered = {(doc, _flat(words)) for doc, words, *_ in LIVE} | {(doc, _flat(words)) for doc, words in HELD}
    covered.add(("scenarios.md", _flat("`baldwin baselines` plays its scripted strategies alone")))
    lacking = []
    for path in sorted(DOCS.rglob("*.md")):
        doc = path.relative_to(DOCS).as_posix()
        if doc == "guarantees.md":
            continue
        for sentence in re.split(r"(?<=[.;:])\s", _flat(path.read_text())):
            if re.search(r"refus", sentence, re.I) and not any(d == doc and w in sentence or (d == doc and sentence in w)
                                                               for d, w in covered):
                lacking.append(f"docs/{doc}: {sentence[:120]}")
    assert not lacking, "sentences about a refusal without a case in tests/test_docs_refusals.py:\n" + "\n".join(lacking)
