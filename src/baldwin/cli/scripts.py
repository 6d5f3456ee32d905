"""What the documented scripts (scripts/*.py) share with the `baldwin` command: a refusal is one line
on stderr, exit code 2, no traceback and nothing written. What they read goes through the one
record reader (store/records.py) the commands use.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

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


def write_out(text: str) -> None:
    """Write a script's whole result to stdout at once, after every check has passed."""
    sys.stdout.write(text)
