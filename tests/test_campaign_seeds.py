"""`--campaign-seeds` on `baldwin reproduce` and `baldwin study generalisation`: parsing, one-line
refusals that write nothing, and a tiny two-seed reproduction with its seed directories and summary."""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest

from baldwin.analysis.page_data import read_trials
from baldwin.analysis.replication import pooled_table
from baldwin.cli.app import main
from baldwin.errors import BaldwinError
from baldwin.experiments.campaign_seeds import check_holder, parse_campaign_seeds

SHORT_TASK = 'extends = "a"\n\n[time]\nlifetime_ticks = 2000\nphase_ticks = 500\n'
"""Scenario A with 2,000-tick lifetimes: the quick scale of reproduce in seconds."""


def test_campaign_seeds_are_a_range_or_a_list():
    assert parse_campaign_seeds("0-2") == [0, 1, 2]
    assert parse_campaign_seeds("4, 0,1,1") == [0, 1, 4]
    assert parse_campaign_seeds("7") == [7]


@pytest.mark.parametrize("args, expect", [
    (["reproduce", "--campaign-seeds", "3-1"], "--campaign-seeds '3-1': the range 3-1 runs downwards; write it 1-3"),
    (["reproduce", "--campaign-seeds", "0-x"], "--campaign-seeds '0-x': use a range such as 0-2 or a list such as 0,1,4"),
    (["reproduce", "--campaign-seeds", "0-1", "--seed", "0"], "--campaign-seeds and --seed exclude each other"),
    (["study", "generalisation", "--scenario", "a", "--campaign-seeds", "2-0"], "the range 2-0 runs downwards"),
])
def test_bad_campaign_seeds_are_refused_in_one_line_before_anything_is_written(args, expect, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main([*args, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.count("\n") == 1 and expect in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_an_out_holding_other_results_is_refused(tmp_path):
    (tmp_path / "a").mkdir()
    with pytest.raises(BaldwinError, match="holds a, which is not a campaign seed's directory"):
        check_holder(tmp_path)
    check_holder(tmp_path / "new")


def test_two_seeds_reproduce_into_their_own_directories_and_are_summarised(tmp_path):
    (tmp_path / "short.toml").write_text(SHORT_TASK)

    def reproduce(*args: str) -> None:
        done = subprocess.run([sys.executable, "-W", "ignore", "-m", "baldwin", "reproduce", "--scenario", "short.toml",
                               "--scale", "quick", "--quiet", *args], cwd=tmp_path, capture_output=True, text=True,
                              timeout=600)
        assert done.returncode == 0, done.stderr

    reproduce("--campaign-seeds", "0,1", "--out", "two")
    reproduce("--campaign-seeds", "1", "--out", "one")  # one seed: --seed's layout, the same run
    assert not (tmp_path / "one" / "seed-1").exists() and (tmp_path / "one" / "report" / "index.html").is_file()
    assert (tmp_path / "one/short/store.sqlite").read_bytes() == (tmp_path / "two/seed-1/short/store.sqlite").read_bytes()
    last = []
    for seed in (0, 1):
        tables = tmp_path / "two" / f"seed-{seed}" / "report" / "tables"
        rows = {r["metric"]: r for r in csv.DictReader((tables / "a_test_trial_level.csv").open())}
        last.append(float(rows["fitness"]["last"]))
    summary = {r["measure"]: r for r in csv.DictReader((tmp_path / "two" / "campaign_seeds.csv").open())}
    assert set(summary) == {"last-elite test success", "last-elite test fitness", "trial-level success difference",
                            "trial-level fitness difference"}
    fitness = summary["last-elite test fitness"]
    assert (fitness["run"], fitness["campaign seeds"]) == ("short", "2") and last[0] != last[1]
    assert float(fitness["mean"]) == pytest.approx(np.mean(last)) and float(fitness["std"]) == pytest.approx(np.std(last, ddof=1))
    assert float(fitness["min"]) == min(last) and float(fitness["max"]) == max(last)
    assert "| short | last-elite test success | 2 |" in (tmp_path / "two" / "campaign_seeds.md").read_text()
    pooled = {r["measure"]: r for r in csv.DictReader((tmp_path / "two" / "campaign_seeds_pooled.csv").open())}
    assert pooled["fitness"]["trials"] == str(2 * 5) and float(pooled["fitness"]["last"]) == pytest.approx(np.mean(last))
    again = pooled_table(read_trials(tmp_path / "two" / "campaign_seeds_trials.csv"))  # the values it pooled, shipped
    assert again.write_csv(tmp_path).read_bytes() == (tmp_path / "two" / "campaign_seeds_pooled.csv").read_bytes()


def test_two_seeds_of_a_tiny_study_are_two_studies_and_a_summary(tmp_path):
    done = subprocess.run([sys.executable, "-W", "ignore", "-m", "baldwin", "study", "generalisation", "--scenario", "b",
                           "--scale", "tiny", "--regimes", "fixed", "--campaign-seeds", "0-1", "--out", "gen", "--quiet"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    for seed in (0, 1):
        assert f'"seed": {seed}' in (tmp_path / "gen" / f"seed-{seed}" / "study.json").read_text()
        assert (tmp_path / "gen" / f"seed-{seed}" / "b_generalisation.csv").is_file()
    rows = list(csv.DictReader((tmp_path / "gen" / "campaign_seeds.csv").open()))
    assert {r["run"] for r in rows} == {"jitter-fixed", "random-fixed"} and {r["campaign seeds"] for r in rows} == {"2"}
    pooled = list(csv.DictReader((tmp_path / "gen" / "campaign_seeds_pooled.csv").open()))
    assert {r["run"] for r in pooled} == {"jitter-fixed", "random-fixed"} and {r["base"] for r in pooled} == {""}
