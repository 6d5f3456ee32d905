"""The command-line contract every case is held to, and a sandbox of small runs to hold it against.

A command either succeeds (exit 0, its JSON parses and holds no NaN) or is refused: exit 2, exactly
one line on stderr ("error: ..."), nothing on stdout, no traceback, and no file in the sandbox
created or changed. Commands run in-process (`baldwin.cli.app.main` with its arguments), inside the
sandbox directory, so a case costs milliseconds rather than an interpreter start.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import shutil
import warnings
from dataclasses import dataclass
from pathlib import Path

from baldwin.cli.app import main

TINY_A = 'extends = "a"\n[time]\nlifetime_ticks = 400\nphase_ticks = 100\n'
TINY_B = 'extends = "b"\n[time]\nlifetime_ticks = 300\nphase_ticks = 100\n'
"""Short lifetimes (the phases stay the built-ins'), so a case that runs them is cheap."""


@dataclass
class Outcome:
    args: list[str]
    code: int
    stdout: str
    stderr: str
    warned: list[str]


def run_cli(args: list[str], cwd: Path) -> Outcome:
    """`baldwin ARGS` in-process with `cwd` as the working directory."""
    out, err = io.StringIO(), io.StringIO()
    previous = os.getcwd()
    os.chdir(cwd)
    try:
        with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stdout(out), \
                contextlib.redirect_stderr(err):
            warnings.simplefilter("always")
            try:
                main(list(args))
                code = 0
            except SystemExit as stop:
                code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 1)
    finally:
        os.chdir(previous)
    shown = [str(w.message) for w in caught if not issubclass(w.category, (ResourceWarning, DeprecationWarning))]
    return Outcome(list(args), code, out.getvalue(), err.getvalue(), shown)  # (warnings a user would see)


def snapshot(root: Path) -> dict[str, str]:
    """Every file and directory under `root`: relative path -> content digest ('dir' for a directory)."""
    state = {}
    for directory, names, files in os.walk(root):
        for name in names:
            state[os.path.relpath(os.path.join(directory, name), root)] = "dir"
        for name in files:
            path = os.path.join(directory, name)
            with open(path, "rb") as handle:
                state[os.path.relpath(path, root)] = hashlib.sha1(handle.read()).hexdigest()
    return state


def no_nan(text: str):
    """Parse JSON, refusing NaN and infinities (not JSON)."""
    def refuse(token):
        raise ValueError(f"{token} in JSON output")
    return json.loads(text, parse_constant=refuse)


def _case(outcome: Outcome) -> str:
    return f"baldwin {' '.join(repr(a) for a in outcome.args)}"


def check_one_line_failure(outcome: Outcome, after: dict) -> None:
    """A command that fails (a full disk mid-run, say): exit 2, one 'error:' line, no traceback, no
    temporary file left behind."""
    case = _case(outcome)
    assert "Traceback" not in outcome.stderr, f"{case}: traceback\n{outcome.stderr[-2000:]}"
    lines = outcome.stderr.splitlines()
    assert outcome.code == 2 and len(lines) == 1 and lines[0].startswith("error: "), f"{case}: {outcome.code} {lines}"
    assert not outcome.warned, f"{case}: failed with warnings {outcome.warned}"
    assert not [p for p in after if p.endswith(".tmp")], f"{case}: left temporary files"


def check_contract(outcome: Outcome, before: dict, after: dict) -> None:
    """Assert the contract; a failure message shows the case."""
    case = _case(outcome)
    assert outcome.code in (0, 2), f"{case}: exit {outcome.code}\n{outcome.stderr[-2000:]}"
    assert "Traceback" not in outcome.stderr, f"{case}: traceback\n{outcome.stderr[-2000:]}"
    temporary = [p for p in after if p.endswith(".tmp")]
    assert not temporary, f"{case}: left temporary files {temporary}"
    if outcome.code == 2:
        check_one_line_failure(outcome, after)
        assert len(outcome.stderr) > 10 and outcome.stdout == "", f"{case}: refused but printed {outcome.stdout[:200]!r}"
        changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
        assert not changed, f"{case}: refused but changed {changed[:5]}"
    elif "--json" in outcome.args and "--help" not in outcome.args:
        no_nan(outcome.stdout)


def build_sandbox(root: Path) -> Path:
    """Small inputs of every kind: scenarios, a tested run, an untested run, a trace, a genome,
    a file and a directory where a run or an output should be."""
    root.mkdir(parents=True, exist_ok=True)
    (root / "tiny.toml").write_text(TINY_A)
    (root / "tinyb.toml").write_text(TINY_B)
    (root / "afile").write_text("not a run\n")
    (root / "adir").mkdir()
    steps = [
        ["evolve", "tiny.toml", "--out", "fresh", "--trials", "1", "--generations", "2", "--population", "5", "--quiet"],
        ["simulate", "tiny.toml", "--seed", "3", "--trace", "t.npz"],
        ["export-genome", "fresh", "--out", "g.json"],
    ]
    for args in steps:
        done = run_cli(args, root)
        assert done.code == 0, (args, done.stderr)
    shutil.copytree(root / "fresh", root / "run")
    done = run_cli(["test", "run", "--seeds", "1000-1001"], root)
    assert done.code == 0, done.stderr
    return root


def fresh_copy(pristine: Path, into: Path) -> Path:
    """A private copy of the sandbox for one case (cases may write into it)."""
    if into.exists():
        shutil.rmtree(into)
    shutil.copytree(pristine, into, symlinks=True)
    return into


def trace_arrays(path: Path) -> dict:
    """The arrays of a saved trace, to edit and save again with `save_arrays`."""
    import numpy as np

    with np.load(path, allow_pickle=False) as data:
        return {name: data[name] for name in data.files}


def save_arrays(path: Path, arrays: dict) -> Path:
    import numpy as np

    with open(path, "wb") as handle:
        np.savez(handle, **arrays)
    return path


def with_meta(arrays: dict, edit) -> dict:
    """A copy of a trace's arrays whose meta JSON object went through `edit(meta)`."""
    import numpy as np

    meta = json.loads(str(arrays["meta"]))
    edit(meta)
    return {**arrays, "meta": np.array(json.dumps(meta))}
