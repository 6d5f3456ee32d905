"""The documented scripts (scripts/*.py) are as strict as the commands: a missing, empty, untested or
partial directory is refused in one line, exit code 2, with nothing written; what they read is
checked whole (no page or table of nan)."""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from baldwin.cli.scripts import run
from contract import snapshot

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
TRAINING = "thesis generation,statistic,thesis,this run,band low,band high,agrees\n1,max,1.6637,1.326,1.5137,1.8137,no\n"
COMPARISON = ("measure,first generation,first std,last generation,last std,t-test p,Mann–Whitney p\n"
              "success rate,1.0,0.0,1.0,0.0,nan,1.0\nfitness,1.32,0.003,1.33,0.004,0.63,0.67\n")


def script(name: str):
    spec = importlib.util.spec_from_file_location(f"script_{name}", SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def outcome(name: str, args: list[str], where: Path, capsys) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of `python scripts/NAME.py ARGS` run in-process in `where`."""
    main = script(name).main
    argv, cwd = sys.argv, Path.cwd()
    sys.argv = [name, *args]
    try:
        import os

        os.chdir(where)
        try:
            run(main)
            code = 0
        except SystemExit as stop:
            code = stop.code
    finally:
        sys.argv = argv
        os.chdir(cwd)
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def dirs(pristine, tmp_path_factory):
    """Directories of each kind a script may be given: a report's tables, whole and partial, and
    campaign-seed outs holding a tested run, an untested one or none."""
    root = tmp_path_factory.mktemp("scripts")
    (root / "afile").write_text("not a directory\n")
    (root / "empty").mkdir()
    shutil.copytree(pristine / "fresh", root / "untested")
    tables = root / "reported" / "report" / "tables"
    tables.mkdir(parents=True)
    (tables / "a_thesis_training.csv").write_text(TRAINING)
    (tables / "a_test_comparison.csv").write_text(COMPARISON)
    for name, edit in {"partial": lambda t: (t / "a_test_comparison.csv").unlink(),
                       "no_rows": lambda t: (t / "a_test_comparison.csv").write_text(COMPARISON.splitlines()[0] + "\n"),
                       "nan_mean": lambda t: (t / "a_test_comparison.csv").write_text(COMPARISON.replace("1.32", "nan")),
                       "short_row": lambda t: (t / "a_thesis_training.csv").write_text(TRAINING.rsplit(",", 2)[0] + "\n"),
                       "no_column": lambda t: (t / "a_thesis_training.csv").write_text(TRAINING.replace("band low", "low"))}.items():
        shutil.copytree(root / "reported", root / name)
        edit(root / name / "report" / "tables")
    shutil.copytree(root / "reported", root / "seeds_gone")
    (root / "seeds_gone" / "campaign_seeds.csv").write_text("run,measure,campaign seeds,mean,std,min,max\n")
    for out, run_dir, name in (("runs", "run", "x"), ("base", "run", "a"), ("untested_runs", "fresh", "x"),
                               ("base_b", "run", "b")):
        shutil.copytree(pristine / run_dir, root / out / "seed-0" / name)
    (root / "no_run" / "seed-0").mkdir(parents=True)
    return root


@pytest.mark.parametrize("given, expect", [
    ("missing", "does not exist"), ("afile", "is not a directory"), ("empty", "holds no report tables"),
    ("untested", "holds no report tables"), ("partial", "a_test_comparison.csv is missing"),
    ("no_rows", "holds no rows"), ("nan_mean", "line 3: first generation = 'nan' must be a finite number"),
    ("short_row", "line 2 does not hold one value per column"), ("no_column", "lacks the column 'band low'"),
    ("seeds_gone", "holds campaign_seeds.csv but no seed-N directory")])
def test_results_page_refuses_what_is_no_whole_report(dirs, capsys, given, expect):
    code, out, err = outcome("results_page", [given], dirs, capsys)
    assert code == 2 and out == "" and len(err.splitlines()) == 1 and expect in err, err


def test_results_page_writes_an_undefined_p_as_such(dirs, capsys):
    code, out, err = outcome("results_page", ["reported"], dirs, capsys)
    assert code == 0 and err == "", err
    assert "| success rate | 1.000 ± 0.000 | 1.000 ± 0.000 | undefined | 1 |" in out and "nan" not in out


@pytest.mark.parametrize("runs, base, expect", [
    ("missing", "base", "missing does not exist"), ("afile", "base", "afile is not a directory"),
    ("empty", "base", "empty holds no seed-N directory"), ("no_run", "base", "seed-0 holds no run"),
    ("untested_runs", "base", "seed-0/x is not evolved and tested yet"), ("runs", "base_b", "holds no base run 'a' for x")])
@pytest.mark.parametrize("name", ["replication_tables", "optimizer_comparison"])
def test_the_comparison_scripts_refuse_what_is_not_whole_and_write_nothing(dirs, capsys, name, runs, base, expect):
    before = snapshot(dirs)
    code, out, err = outcome(name, [runs, "--base", base, "--out", "made"], dirs, capsys)
    assert code == 2 and out == "" and len(err.splitlines()) == 1 and expect in err, err
    assert snapshot(dirs) == before


@pytest.mark.parametrize("args, expect", [
    (["--run-a", "untested", "--run-b", "runs/seed-0/x"], "--run-a untested is not an evolved and tested run"),
    (["--run-a", "runs/seed-0/x", "--run-b", "runs/seed-0/x"], "--run-b runs/seed-0/x is a run of Scenario A, not B"),
    (["--run-a", "runs/seed-0/x", "--run-b", "runs/seed-0/x", "--budgets", "100,"], "--budgets '100,': give training decisions")])
def test_rl_benchmark_refuses_its_runs_before_any_training(dirs, capsys, args, expect):
    before = snapshot(dirs)
    code, out, err = outcome("rl_benchmark", [*args, "--out", "rl.md"], dirs, capsys)
    assert code == 2 and out == "" and len(err.splitlines()) == 1 and expect in err, err
    assert snapshot(dirs) == before


def test_replication_tables_pools_whole_runs(dirs, capsys, tmp_path):
    code, out, err = outcome("replication_tables", ["runs", "--base", "base", "--out", str(tmp_path / "t.md")], dirs, capsys)
    assert code == 0, err
    table = (tmp_path / "t.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| x |")]
    assert len(rows) == 2 and rows[0].startswith("| x | success | 0 | 1 |") and not any("nan" in r for r in rows), table


def test_a_script_refusal_is_one_line_and_exit_2_from_the_shell(dirs):
    """As a user runs it: a real process, an empty directory and a usage error, no traceback."""
    for args in (["results_page.py", "empty"], ["replication_tables.py", "runs"]):
        done = subprocess.run([sys.executable, str(SCRIPTS / args[0]), *args[1:]], cwd=dirs, capture_output=True, text=True,
                              timeout=300)
        assert done.returncode == 2 and done.stdout == "" and len(done.stderr.splitlines()) == 1, (args, done.stderr)
        assert "Traceback" not in done.stderr and done.stderr.startswith("error: ")
