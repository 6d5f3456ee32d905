"""What the documented scripts (scripts/*.py) share with the `baldwin` command: a refusal is one line
on stderr, exit code 2, no traceback and nothing written; and the CSV tables they read are checked
whole (every column they use present, at least one row, every row complete) before anything is
derived from them.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path
from typing import Callable, Iterable

from baldwin.errors import BaldwinError, os_problem


class Parser(argparse.ArgumentParser):
    """argparse, with its usage errors as one-line refusals (not a usage block)."""

    def error(self, message: str):
        raise BaldwinError(f"{self.prog}: {message} (see --help)")


def run(main: Callable[[], None]) -> None:
    """Run a script's `main` as `baldwin` runs a command: a user error or an OS fault is one line
    `error: ...` on stderr and exit code 2."""
    from baldwin.cli.app import _fail
    from baldwin.store.files import forget_made_directories

    forget_made_directories()
    try:
        main()
    except BaldwinError as err:
        _fail(str(err))
    except OSError as err:
        _fail(str(os_problem("use", err.filename or "a file", err)))


def directory(path: Path, what: str, fix: str) -> Path:
    """`path` if it is a directory; else a refusal naming `what` it should be and the `fix`."""
    path = Path(path)
    if not path.exists():
        raise BaldwinError(f"{path} does not exist: give {what}; {fix}")
    if not path.is_dir():
        raise BaldwinError(f"{path} is not a directory: give {what}; {fix}")
    return path


def read_table(path: Path, columns: Iterable[str], fix: str) -> list[dict[str, str]]:
    """The rows of the CSV table at `path`, checked whole: the file there, holding `columns` and at
    least one row, every row as long as its header; otherwise a refusal that ends with `fix`."""
    path = Path(path)
    if not path.is_file():
        raise BaldwinError(f"{path} is missing: {fix}")
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            rows = list(reader)
            header = reader.fieldnames or []
    except UnicodeDecodeError:
        raise BaldwinError(f"{path} is not a CSV table (not UTF-8 text): {fix}") from None
    except csv.Error as err:
        raise BaldwinError(f"{path} is not a CSV table ({err}): {fix}") from None
    lacking = [c for c in columns if c not in header]
    if lacking:
        raise BaldwinError(f"{path} lacks the column {lacking[0]!r}: {fix}")
    if not rows:
        raise BaldwinError(f"{path} holds no rows: {fix}")
    for i, row in enumerate(rows, start=2):
        if None in row or None in row.values():
            raise BaldwinError(f"{path} line {i} does not hold one value per column: {fix}")
    return rows


def finite(row: dict[str, str], column: str, path: Path, undefined: bool = False) -> float:
    """The number in `row[column]`, finite; NaN too where `undefined` allows it (a p-value the data
    leave undefined); otherwise a refusal naming the file, column and value."""
    try:
        value = float(row[column])
    except ValueError:
        value = None
    if value is None or math.isinf(value) or (math.isnan(value) and not undefined):
        raise BaldwinError(f"{path}: {column} = {row[column]!r} is not a finite number; regenerate the table")
    return value


def write_out(text: str) -> None:
    """Write a script's whole result to stdout at once, after every check has passed."""
    sys.stdout.write(text)
