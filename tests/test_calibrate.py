"""`baldwin calibrate`: the distance to the thesis, the search space, resume, constraints, the CLI contract."""

from __future__ import annotations

import json
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import optuna
import pytest

from baldwin.experiments.zones import beta_zone_shares
from baldwin.experiments.calibration import TARGETS, Budget, calibrate, distances, generation_stats, parse_fixes, residuals, resolve_space
from baldwin.experiments.calibration.space import SPACES, thesis_stated_keys
from baldwin.experiments.calibration.study import STUDY_FILE, STUDY_NAME
from baldwin.experiments.calibration.summary import non_dominated
from baldwin.config import load_scenario
from baldwin.errors import BaldwinError, ConfigError

TINY = Budget(trials=3, campaign_trials=1, generations=2, population=8, noise_repeats=0)
TINY_ARGS = ["--campaign-trials", "1", "--generations", "2", "--population", "8", "--noise-repeats", "1"]


def thesis_stats(scenario: str) -> dict[str, float]:
    return {t.name: t.thesis for t in TARGETS[scenario]}


# --- the objective -------------------------------------------------------------------------------


def test_distance_is_the_sum_of_squared_tolerances():
    stats = thesis_stats("a")
    assert distances(stats, TARGETS["a"]) == {"gen1": pytest.approx(0), "last": pytest.approx(0),
                                              "behaviour": pytest.approx(0), "total": pytest.approx(0)}
    stats.update(gen1_max=1.6637 + 0.15, last_success=62.4 - 16.0, last_mean=1.2059 + 0.05)
    d = distances(stats, TARGETS["a"])
    assert d["gen1"] == pytest.approx(1.0) and d["last"] == pytest.approx(4.0 + 0.25) and d["total"] == pytest.approx(5.25)
    rows = {r["name"]: r for r in residuals(stats, TARGETS["a"])}
    assert rows["last_success"]["residual"] == pytest.approx(-16.0)
    assert rows["last_success"]["residual_tolerances"] == pytest.approx(-2.0) and not rows["last_success"]["within"]
    assert rows["gen1_max"]["within"] and rows["last_mean"]["within"]
    assert not rows["gen1_min"]["tolerance_stated"] and rows["gen1_mean"]["tolerance_stated"]


def test_a_behaviour_target_counts_factors_in_log_ratios():
    """Table 4.11's medians: a median off by the agreement factor (2 for WAIT, 3 for SEARCH and
    CAPTURE) costs one unit, measured on (median + 1) so that a median of 0 has a finite distance."""
    from baldwin.experiments.calibration.targets import behaviour_stats

    targets = {t.name: t for t in TARGETS["a"] if t.group == "behaviour"}
    assert len(targets) == 12 and not any(t.group == "behaviour" for t in TARGETS["b"])
    wait, search = targets["behaviour_p1_wait"], targets["behaviour_p2_search"]
    assert (wait.thesis, wait.tolerance, search.thesis, search.tolerance) == (872.5, 2.0, 90.0, 3.0)
    assert wait.tolerances(2 * 872.5 + 1) == pytest.approx(1.0) and search.tolerances((91.0 / 3) - 1) == pytest.approx(-1.0)
    assert wait.within(436.25) and wait.within(1745.0) and not wait.within(436.0) and not search.within(271.0)
    stats = {**thesis_stats("a"), "behaviour_p1_wait": 2 * 872.5 + 1}
    assert distances(stats, TARGETS["a"])["behaviour"] == pytest.approx(1.0)
    per_phase = {a: np.array([[1, 2, 3, 4], [3, 4, 5, 6], [5, 6, 7, 8]]) * k for k, a in enumerate(("WAIT", "SEARCH", "CAPTURE"), 1)}
    got = behaviour_stats(per_phase)
    assert got["behaviour_p1_wait"] == 3 and got["behaviour_p4_capture"] == 18 and len(got) == 12


def test_b_generation1_success_is_a_band_not_the_thesis_point():
    stats = thesis_stats("b")  # 0.7 %: inside [0.2, 2], yet 0.4 / 0.9 tolerances from the band's centre
    assert distances(stats, TARGETS["b"])["gen1"] == pytest.approx((0.4 / 0.9) ** 2)
    target = next(t for t in TARGETS["b"] if t.name == "gen1_success")
    assert target.within(0.2) and target.within(2.0) and not target.within(0.19) and not target.within(2.01)
    row = next(r for r in residuals({**stats, "gen1_success": 2.0}, TARGETS["b"]) if r["name"] == "gen1_success")
    assert row["residual"] == pytest.approx(1.3) and row["residual_tolerances"] == pytest.approx(1.0)


def test_generation_stats_average_over_trials_and_take_the_last_generation():
    rows = [(0, 0, 1.0, 0.5, 0.1, 0.2), (1, 0, 2.0, 0.7, 0.3, 0.4),
            (0, 1, 9.0, 9.0, 9.0, 0.9), (1, 1, 9.0, 9.0, 9.0, 0.9),
            (0, 2, 3.0, 1.0, 0.0, 0.5), (1, 2, 5.0, 2.0, 0.2, 1.0)]
    stats = generation_stats(rows, last_generation=2)
    assert stats == pytest.approx({"gen1_max": 1.5, "gen1_mean": 0.6, "gen1_min": 0.2, "gen1_success": 30.0,
                                   "last_max": 4.0, "last_mean": 1.5, "last_min": 0.1, "last_success": 75.0})
    with pytest.raises(ValueError, match="generation 4"):
        generation_stats(rows, last_generation=3)


def test_pareto_front_keeps_only_non_dominated_points():
    points = [(1.0, 5.0), (2.0, 2.0), (5.0, 1.0), (3.0, 3.0), (2.0, 2.0), (1.0, 6.0)]
    assert non_dominated(points) == [0, 1, 2, 4]


def test_beta_zone_shares_count_every_lifetime_and_phase():
    names = ["SEARCH", "BETA_BELOW_EN1", "BETA_EN1_EN2", "BETA_ABOVE_EN2"]
    counts = np.zeros((2, 3, 4), dtype=np.int64)
    counts[0, 0] = [50, 1, 2, 3]
    counts[1, 2] = [7, 3, 0, 1]
    shares = beta_zone_shares(SimpleNamespace(count_names=names, counts=counts))
    assert shares == pytest.approx({"below_en1": 0.4, "en1_en2": 0.2, "above_en2": 0.4})
    with pytest.raises(ValueError, match="BETA_BELOW_EN1"):
        beta_zone_shares(SimpleNamespace(count_names=["SEARCH"], counts=counts[:, :, :1]))


# --- the search space ----------------------------------------------------------------------------


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_builtin_space_searches_no_thesis_value(scenario):
    stated = thesis_stated_keys(scenario)
    assert {"battery.capacity_units", "time.lifetime_ticks"} <= stated
    assert ("envs.ENV2.reactivation_ticks" in stated) if scenario == "a" else ({"captures.correct_units", "captures.wrong_units"} <= stated)
    assert not stated & set(SPACES[scenario])
    base = load_scenario(scenario).model_dump(mode="json")
    params, _ = resolve_space(scenario, base, {})
    assert {p.key for p in params} <= set(SPACES[scenario]) and len(params) >= 4


def test_space_skips_absent_keys_and_pinned_keys():
    base = load_scenario("a").model_dump(mode="json")
    del base["battery"]["initial_fraction"]
    params, notes = resolve_space("a", base, {"packs.capture_gain_units": 20.0})
    keys = {p.key for p in params}
    assert "battery.initial_fraction" not in keys and "packs.capture_gain_units" not in keys
    assert "reward.energy_scale_units" in keys
    assert any("battery.initial_fraction" in n and "no such key" in n for n in notes)
    assert any("packs.capture_gain_units" in n and "--fix" in n for n in notes)
    timeout = next(p for p in params if p.key == "actions.capture_timeout_ticks")
    assert timeout.integer and not next(p for p in params if p.key == "reward.energy_scale_units").integer


def test_space_file_replaces_the_table_and_is_checked(tmp_path):
    base = load_scenario("a").model_dump(mode="json")
    good = tmp_path / "space.toml"
    good.write_text('["battery.initial_fraction"]\nlow = 0.4\nhigh = 0.9\n')
    params, _ = resolve_space("a", base, {}, good)
    assert [(p.key, p.low, p.high) for p in params] == [("battery.initial_fraction", 0.4, 0.9)]
    for text, expect in [('["battery.capacity_units"]\nlow = 1.0\nhigh = 2.0\n', "stated by the thesis"),
                         ('["packs.nope"]\nlow = 1.0\nhigh = 2.0\n', "not a key"),
                         ('["battery.initial_fraction"]\nlow = 0.9\nhigh = 0.4\n', "low < high"),
                         ('["actions.capture_timeout_ticks"]\nlow = 40.5\nhigh = 90\n', "integer"),
                         ('["battery.initial_fraction"]\nhigh = 0.4\n', "low and high, or choices")]:
        bad = tmp_path / "bad.toml"
        bad.write_text(text)
        with pytest.raises(BaldwinError, match=expect):
            resolve_space("a", base, {}, bad)


def test_fix_values_are_typed_and_bad_keys_refused():
    base = load_scenario("b").model_dump(mode="json")
    fixed = parse_fixes(["actions.search_timeout_ticks=96", "reward.energy_scale_units=2.5",
                         "learner.beta_input=energy"], base)
    assert fixed == {"actions.search_timeout_ticks": 96, "reward.energy_scale_units": 2.5, "learner.beta_input": "energy"}
    assert isinstance(fixed["actions.search_timeout_ticks"], int)
    for item, expect in [("nosuch.key=1", "'nosuch.key' is not a key"), ("reward=1", "is a section"),
                         ("reward.energy_scale_units", "expected key=value")]:
        with pytest.raises(BaldwinError, match=expect):
            parse_fixes([item], base)
    with pytest.raises(ConfigError, match="reward.energy_scale_units"):
        parse_fixes(["reward.energy_scale_units=-1"], base)


# --- the study: constraints and resume (in process, no constraint providers) ---------------------


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    directory = tmp_path_factory.mktemp("calibrate") / "whole"
    return directory, calibrate("a", directory, TINY, constraints={})


def completed(directory) -> list:
    study = optuna.load_study(study_name=STUDY_NAME, storage=f"sqlite:///{directory / STUDY_FILE}")
    return [t for t in study.trials if t.state.name == "COMPLETE"]


def test_summary_and_files(uninterrupted):
    directory, summary = uninterrupted
    assert summary["budget"]["finished_trials"] == 3 and summary["shipped"]["trial"] == 1
    assert json.loads((directory / "calibration.json").read_text()) == json.loads(json.dumps(summary))
    assert not (directory / "campaigns").exists()
    best = load_scenario(str(directory / "best.toml"))  # the best setting as a scenario file
    for key, value in summary["best"]["setting"].items():
        section, name = key.split(".")
        assert getattr(getattr(best, section), name) == value
    trials = completed(directory)
    assert summary["best"]["distance"]["total"] == min(t.value for t in trials)


def test_killed_trial_is_rerun_as_an_uninterrupted_study_would(uninterrupted, tmp_path):
    whole, expected = uninterrupted
    directory = tmp_path / "killed"
    calibrate("a", directory, Budget(**{**vars(TINY), "trials": 2}), constraints={})
    study = optuna.load_study(study_name=STUDY_NAME, storage=f"sqlite:///{directory / STUDY_FILE}")
    study.ask()  # a trial left running, as by a kill
    summary = calibrate("a", directory, TINY, constraints={})
    states = [t.state.name for t in optuna.load_study(study_name=STUDY_NAME, storage=f"sqlite:///{directory / STUDY_FILE}").trials]
    assert states == ["COMPLETE", "COMPLETE", "FAIL", "COMPLETE"] and summary["budget"]["finished_trials"] == 3
    assert [(t.params, t.value) for t in completed(directory)] == [(t.params, t.value) for t in completed(whole)]
    files = lambda s: {k: v for k, v in json.loads(json.dumps(s)).items() if k != "files"}  # noqa: E731
    assert files(summary) == files(expected)  # trial numbers included: the killed trial takes none
    assert summary["best"]["trial"] == expected["best"]["trial"] and summary["shipped"]["trial"] == 1


def test_infeasible_setting_is_not_chosen_as_best(uninterrupted, tmp_path):
    whole, summary = uninterrupted
    winner = min(completed(whole), key=lambda t: t.value)
    gain = winner.params["packs.capture_gain_units"]
    flag = lambda cfg: ["the free winner"] if cfg.packs.capture_gain_units == gain else []  # noqa: E731
    constrained = calibrate("a", tmp_path / "constrained", TINY, constraints={"no_winner": flag})
    trials = completed(tmp_path / "constrained")
    flagged = next(t for t in trials if t.params == winner.params)
    assert flagged.value == winner.value and flagged.user_attrs["violations"] == ["no_winner: the free winner"]
    assert constrained["best"]["trial"] != winner.number + 1 and constrained["best"]["feasible"]
    assert constrained["best"]["distance"]["total"] == min(t.value for t in trials if t.number != winner.number)
    assert constrained["constraints"] == ["no_winner"]


# --- the command ---------------------------------------------------------------------------------


def baldwin(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "baldwin", *args], capture_output=True, text=True, timeout=600)


def test_cli_runs_resumes_and_refuses(tmp_path):
    out = str(tmp_path / "study")
    first = baldwin("calibrate", "b", "--out", out, "--trials", "2", *TINY_ARGS, "--json")
    assert first.returncode == 0, first.stderr
    summary = json.loads(first.stdout)
    assert {"scenario", "objective", "budget", "space", "fixed", "constraints", "shipped", "best", "pareto_front",
            "sensitivity", "unreached", "notes"} <= summary.keys()
    assert summary["scenario"] == "b" and summary["budget"]["finished_trials"] == 2
    assert set(summary["constraints"]) == {"task_design", "learnability", "beta_zones"}
    best = summary["best"]
    assert len(best["targets"]) == 8 and best["noise"]["seeds"] == 2
    for row in best["targets"]:
        assert row["residual"] == pytest.approx(row["value"] - row["thesis"])
        assert row["residual_tolerances"] == pytest.approx((row["value"] - row["aim"]) / row["tolerance"])
        assert row["noise_sd"] is not None and row["noise_sd"] >= 0
    assert best["distance"]["total"] == pytest.approx(sum(r["residual_tolerances"] ** 2 for r in best["targets"]))
    assert {p["key"] for p in summary["sensitivity"]["params"]} == {p["key"] for p in summary["space"]}

    again = baldwin("calibrate", "b", "--out", out, "--trials", "3", *TINY_ARGS, "--json")
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["budget"]["finished_trials"] == 3
    evaluated = [line for line in again.stderr.splitlines() if "distance" in line and "noise" not in line]
    assert len(evaluated) == 1 and "trial 3 (3/3)" in evaluated[0]
    assert json.loads(again.stdout)["shipped"]["distance"] == summary["shipped"]["distance"]

    for args, expect in [(["--population", "9"], "budget.population (8 != 9)"),
                         (["--fix", "nosuch.key=1"], "nosuch.key"),
                         (["--fix", "battery.initial_fraction=2"], "battery.initial_fraction")]:
        refused = baldwin("calibrate", "b", "--out", out, "--trials", "3", *TINY_ARGS, *args)
        assert refused.returncode == 2 and refused.stderr.count("\n") == 1, refused.stderr
        assert refused.stderr.startswith("error: ") and expect in refused.stderr
