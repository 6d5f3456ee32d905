"""Test protocol (4.2.1), statistics, tables, figures and the report, on tiny evolved runs."""

from __future__ import annotations

import csv
import html
import re
import shutil
import sqlite3
import subprocess
import sys
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from baldwin.analysis import tables
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import load_run
from baldwin.evolve.ga import ranking
from baldwin.experiments.protocol import parse_seeds
from baldwin.simulate import run_population


def baldwin(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "baldwin", *args], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Tiny evolved and tested runs of both scenarios, side by side as reproduce lays them out."""
    root = tmp_path_factory.mktemp("reproduction")
    for scenario in ("a", "b"):
        out = root / scenario
        run = baldwin("evolve", scenario, "--trials", "2", "--generations", "3", "--population", "10", "--seed", "2",
                      "--quiet", "--out", str(out))
        assert run.returncode == 0, run.stderr
        run = baldwin("test", str(out), "--seeds", "1000-1004")
        assert run.returncode == 0, run.stderr
    return root


def test_parse_seeds():
    assert parse_seeds("1000-1003") == [1000, 1001, 1002, 1003]
    assert parse_seeds("7, 3,3") == [3, 7]
    for bad in ("10-5", "x", "", "-4"):
        with pytest.raises(BaldwinError):
            parse_seeds(bad)


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_tests_csv_holds_both_elites_on_every_seed(runs, scenario):
    rows = list(csv.DictReader((runs / scenario / "tests.csv").open()))
    assert list(rows[0])[:8] == ["scenario", "trial", "cohort", "seed", "fitness", "survived", "ticks", "mean_energy"]
    assert {(r["trial"], r["cohort"], r["seed"]) for r in rows} == {
        (str(t), c, str(s)) for t in (1, 2) for c in ("first", "last") for s in range(1000, 1005)}
    assert {r["scenario"] for r in rows} == {scenario}
    if scenario == "b":
        assert {"captured_yellow_1", "correct_1", "wrong_3", "score"} <= set(rows[0])


def test_elites_are_the_generation_best_and_their_tests_replay(runs):
    run = load_run(runs / "a")
    genomes, result = run.generation(1, run.campaign.generations - 1)
    best = genomes[ranking(result.fitness)[0]]
    rows = [r for r in csv.DictReader((runs / "a" / "tests.csv").open()) if r["trial"] == "2" and r["cohort"] == "last"]
    again = run_population(run.scenario, np.repeat(best[None], 5, axis=0), [int(r["seed"]) for r in rows])
    assert [float(r["fitness"]) for r in rows] == again.fitness.tolist()


def test_test_command_resumes_and_refuses_other_seeds(runs):
    before = (runs / "a" / "tests.csv").read_text()
    assert baldwin("test", str(runs / "a"), "--seeds", "1000-1004").returncode == 0
    assert (runs / "a" / "tests.csv").read_text() == before
    run = baldwin("test", str(runs / "a"), "--seeds", "1000-1009")
    assert run.returncode == 2 and "tested on seeds 1000-1004" in run.stderr and "Traceback" not in run.stderr


def test_incomplete_or_missing_runs_are_refused(tmp_path):
    out = tmp_path / "partial"
    subprocess.run([sys.executable, "-m", "baldwin", "evolve", "a", "--trials", "1", "--generations", "2",
                    "--population", "10", "--quiet", "--out", str(out)], check=True, capture_output=True)
    run = baldwin("report", str(out))
    assert run.returncode == 2 and "no test results" in run.stderr
    run = baldwin("test", str(tmp_path / "nothing"))
    assert run.returncode == 2 and "holds no baldwin run" in run.stderr


@pytest.mark.parametrize("lost", ["trial = 1 AND cohort = 'last'",  # what a `baldwin test` killed part-way leaves
                                  "trial = 0 AND cohort = 'first' AND seed > 1002",  # rows deleted by hand
                                  "1"])  # seeds recorded, no lifetime committed yet
def test_a_partly_tested_run_is_refused_naming_the_command_that_finishes_it(runs, tmp_path, lost):
    out = tmp_path / "b"
    shutil.copytree(runs / "b", out, ignore=shutil.ignore_patterns("report", "*.sha256"))
    with sqlite3.connect(out / "store.sqlite") as db:
        kept = db.execute(f"SELECT COUNT(*) FROM tests WHERE NOT ({lost})").fetchone()[0]
        db.execute(f"DELETE FROM tests WHERE {lost}")
    db.close()
    run = baldwin("report", str(out))
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and "Traceback" not in run.stderr, run.stderr
    assert run.stderr == (f"error: {out}: the test protocol is incomplete ({kept} of 20 lifetimes): run "
                          f"`baldwin test {out} --seeds 1000-1004` to finish it\n")
    assert not (out / "report").exists()
    assert baldwin("test", str(out), "--seeds", "1000-1004").returncode == 0  # the command named finishes it
    assert (out / "tests.csv").read_bytes() == (runs / "b" / "tests.csv").read_bytes()
    assert baldwin("report", str(out)).returncode == 0


def test_comparison_statistics_are_scipy_on_the_test_lifetimes(runs):
    data = tables.load(load_run(runs / "a"))
    table = tables.test_comparison(data)
    fitness_row = table.rows[1]
    first, last = data.tests["first"].fitness, data.tests["last"].fitness
    assert fitness_row[1] == first.mean() and fitness_row[3] == last.mean()
    assert fitness_row[6] == stats.ttest_ind(last, first).statistic
    assert fitness_row[9] == stats.mannwhitneyu(last, first, alternative="two-sided").pvalue


def test_a_t_test_without_variance_is_undefined_and_no_statistic_warns():
    constant, varying = np.ones(5), np.array([0.0, 1.0, 1.0, 1.0, 1.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # scipy's precision notice, numpy's degrees of freedom: none reaches a user
        for a, b in [(constant, constant), (np.zeros(5), constant), (np.array([1.0]), np.array([0.5]))]:
            t, p, u, u_p = tables.two_tests(a, b)
            assert np.isnan(t) and np.isnan(p) and 0 <= u_p <= 1
        t, p, _, _ = tables.two_tests(constant, varying)  # one constant sample beside a varying one: tested
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            expected = stats.ttest_ind(varying, constant)
        assert (t, p) == (expected.statistic, expected.pvalue)
        assert tables.sample_std(np.array([0.7])) == 0.0 and tables.sample_std(varying) == varying.std(ddof=1)


def test_a_report_on_one_test_seed_shows_no_warning(pristine, tmp_path):
    from contract import fresh_copy, run_cli

    sandbox = fresh_copy(pristine, tmp_path / "sandbox")
    assert run_cli(["test", "fresh", "--seeds", "1000"], sandbox).code == 0  # one lifetime per elite: no spread
    done = run_cli(["report", "fresh"], sandbox)
    assert done.code == 0 and not done.warned, done.warned
    rows = list(csv.reader((sandbox / "fresh" / "report" / "tables" / "a_test_comparison.csv").open()))
    assert rows[2][:1] == ["fitness"] and rows[2][6:8] == ["nan", "nan"]  # two lifetimes: the t-test is undefined


@pytest.mark.parametrize("scenario", ["a", "b"])
def test_trial_level_table_pairs_the_elites_of_each_trial(runs, scenario):
    data = tables.load(load_run(runs / scenario))
    table = tables.test_trial_level(data)
    assert table.key == f"{scenario}_test_trial_level" and table.columns == tables.TRIAL_COLUMNS
    rows = {row[0]: dict(zip(table.columns, row)) for row in table.rows}
    assert list(rows) == ["success", "fitness"]
    for metric, row in rows.items():
        assert row["difference"] == row["last"] - row["first"]
        assert row["ci95_low"] <= row["difference"] <= row["ci95_high"]
        assert 0 <= row["paired_wilcoxon_p"] <= 1 and row["n_trials"] == 2
        first, last = (tables.per_elite_means(data, cohort, metric) for cohort in ("first", "last"))
        assert row["first"] == first.mean() and row["last"] == last.mean()
        assert first.tolist() != last.tolist() or row["paired_wilcoxon_p"] == 1.0
    success = [r for r in tables.test_per_trial(data).rows if r[1] == "last"]
    assert tables.per_elite_means(data, "last", "success").tolist() == [r[4] for r in success]
    assert tables.test_trial_level(data).rows == table.rows, "the bootstrap draws the same resamples every time"


def test_evolution_table_matches_generations_csv(runs):
    data = tables.load(load_run(runs / "b"))
    table = tables.evolution_overall(data)
    rows = list(csv.DictReader((runs / "b" / "generations.csv").open()))
    first = [r for r in rows if r["generation"] == "1"]
    assert table.rows[0][2] == pytest.approx(np.mean([float(r["mean_fitness"]) for r in first]), abs=1e-15)
    assert table.rows[2][4] == pytest.approx(table.rows[1][4] - table.rows[0][4])


def test_report_has_every_table_and_figure(runs):
    run = baldwin("report", str(runs))
    assert run.returncode == 0, run.stderr
    page = (runs / "report" / "index.html").read_text()
    assert len(re.findall(r"<img ", page)) == 8 + 9  # with the baselines figure
    for needle in ("Scenario A", "Scenario B", "Mann–Whitney", "t-test p", "Tables 4.1 / 4.3", "Figures 4.17-4.19",
                   "median ratio",  # the column of Table 4.11 beside ours
                   "as the thesis computed them (lifetimes as independent samples)", "The trial is the unit"):
        assert needle in page
    trial_level = list(csv.DictReader((runs / "report" / "tables" / "b_test_trial_level.csv").open()))
    assert [r["metric"] for r in trial_level] == ["success", "fitness"] and list(trial_level[0]) == tables.TRIAL_COLUMNS
    assert all(float(r["difference"]) == float(r["last"]) - float(r["first"]) for r in trial_level)
    assert len(list((runs / "report" / "tables").glob("*.csv"))) == 14 + 13  # A's with Table 4.11 beside it
    assert len(list((runs / "report" / "figures").glob("*.png"))) == 17  # with the baselines figures
    assert not unexplained(page), "report captions missing from docs/reference/report.md"


EXPLAINED = Path(__file__).resolve().parents[1] / "docs" / "reference" / "report.md"


def unexplained(page: str) -> list[str]:
    """The report's section sentences, titles (without "Scenario A: ") and caption sentences that
    docs/reference/report.md does not show, any number standing for any number."""
    fold = lambda text: " ".join(html.unescape(text).split())  # noqa: E731
    explained = fold(EXPLAINED.read_text())
    shown = [re.sub(r"^Scenario [AB]: ", "", title) for title in re.findall(r"<h3>(.*?)</h3>", page)]
    for caption in re.findall(r"<p class='what'>(.*?)(?: <a href|</p>)", page) + re.findall(r"<p(?: id='[^']*')?>([^<]*)</p>", page):
        shown += re.split(r"(?<=\.) (?=[A-Z])", fold(caption))
    number = lambda text: re.sub(r"\d[\d,]*", r"\\d[\\d,]*", re.escape(fold(text)))  # noqa: E731
    return [text for text in shown if not re.search(number(text), explained)]


def test_export_genome_replays_the_stored_individual(runs, tmp_path):
    out = tmp_path / "elite.json"
    run = baldwin("export-genome", str(runs / "a"), "--trial", "2", "--out", str(out))
    assert run.returncode == 0, run.stderr
    stored = load_run(runs / "a")
    genomes, result = stored.generation(1, stored.campaign.generations - 1)
    assert np.array_equal(stored.layout.load(out), genomes[ranking(result.fitness)[0]])
    bad = baldwin("export-genome", str(runs / "a"), "--rank", "99", "--out", str(out))
    assert bad.returncode == 2 and "--rank must be in [1, 10]" in bad.stderr


def test_baselines_table_lists_learned_agents_with_both_tests(runs, tmp_path):
    from baldwin.analysis import calibration
    from baldwin.experiments.baselines import no_evolution
    from baldwin.envs.policies import write_policy_tests

    run = load_run(runs / "a")
    seeds = run.store.test_seeds(None)
    stored = no_evolution(run.scenario, seeds)  # stands in for a PPO agent's lifetimes
    write_policy_tests(run.scenario, {"ppo (64 decisions)": (seeds, stored)}, runs / "a" / calibration.POLICIES_CSV)
    try:
        data = tables.load(run)
        rows = {row[0]: row for row in calibration.baselines(data)[0].rows}
    finally:
        (runs / "a" / calibration.POLICIES_CSV).unlink()
        run.store.close()
    assert {"random", "no-evolution", "ppo (64 decisions)", "evolved first-generation elites", calibration.LAST} <= set(rows)
    assert rows["ppo (64 decisions)"][2] == pytest.approx(stored.fitness.mean())
    last = data.tests["last"].fitness
    assert rows["no-evolution"][7] == stats.mannwhitneyu(stored.fitness, last, alternative="two-sided").pvalue
    assert rows["no-evolution"][6] == stats.ttest_ind(stored.fitness, last).pvalue


def test_a_behaviour_stands_beside_table_4_11(runs):
    from baldwin.config import thesis

    data = tables.load(load_run(runs / "a"))
    beside = tables.behaviour_thesis(data)
    ours = {(r[0], r[2]): r[5] for r in tables.behaviour(data).rows}  # phase, action -> median
    assert len(beside.rows) == 12
    for phase, env, action, t_mean, t_median, t_max, mean, median, top, ratio, within, *_ in beside.rows:
        assert (t_mean, t_median, t_max) == tuple(thesis.BEHAVIOUR_A[phase][action][i] for i in (0, 2, 3))
        assert median == ours[(phase, action)] and ratio == pytest.approx(median / t_median)
        assert within == ("yes" if thesis.behaviour_agrees(phase, action, median) else "no")
    assert not tables.has_thesis_behaviour(tables.load(load_run(runs / "b")))


def test_replay_pages_are_the_same_from_worker_processes_and_from_this_one(runs, tmp_path, monkeypatch):
    from baldwin.analysis import replays
    from baldwin.analysis.report import write_report

    pages = {}
    for way, start_at in (("workers", 0), ("here", 10**12)):
        monkeypatch.setattr(replays, "PARALLEL_FROM_TICKS", start_at)
        monkeypatch.setattr(replays, "worker_threads", lambda: 2)
        started = []
        monkeypatch.setattr(replays.Replays, "__enter__", lambda self: started.append(self._pool is not None) or self)
        write_report(runs)
        assert started == [way == "workers"]
        pages[way] = {p.name: p.read_bytes() for p in sorted((runs / "report" / "replays").iterdir())}
    assert len(pages["here"]) == 4 and pages["workers"] == pages["here"]


def test_a_killed_replay_worker_loses_no_page(runs, monkeypatch):
    """A worker killed by the OS (for memory, say) while the report waits: the report records the
    pages it lost itself, the same bytes, instead of waiting for them forever."""
    import os
    import signal

    from baldwin.analysis import replays
    from baldwin.analysis.report import write_report

    def pages():
        return {p.name: p.read_bytes() for p in sorted((runs / "report" / "replays").iterdir())}

    monkeypatch.setattr(replays, "PARALLEL_FROM_TICKS", 10**12)
    write_report(runs)
    here = pages()
    monkeypatch.setattr(replays, "PARALLEL_FROM_TICKS", 0)
    monkeypatch.setattr(replays, "worker_threads", lambda: 2)
    start, killed = replays.Replays.__init__, []

    def start_and_kill_a_worker(self, chosen):
        start(self, chosen)
        worker = next(iter(self._pool._processes.values()))
        os.kill(worker.pid, signal.SIGKILL)
        killed.append(worker.pid)

    monkeypatch.setattr(replays.Replays, "__init__", start_and_kill_a_worker)
    for page in (runs / "report" / "replays").iterdir():
        page.unlink()
    report = threading.Thread(target=write_report, args=(runs,), daemon=True)
    report.start()
    report.join(600)
    assert not report.is_alive(), "the report still waits for the killed worker's pages"
    assert killed and pages() == here
