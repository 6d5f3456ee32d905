"""User-facing errors: the CLI prints their one-line message and exits with code 2."""

from __future__ import annotations

import os


class BaldwinError(Exception):
    """A problem with the user's input (config, genome file, seed, run directory) or with the machine
    (disk full, read-only media, a corrupt store), not a bug."""


class ConfigError(BaldwinError, ValueError):
    """A scenario or run configuration is malformed or out of range."""


def brief(text: str, limit: int = 60) -> str:
    """A value's text as shown in a one-line message: cut short when long."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def is_a_directory(path: os.PathLike | str) -> BaldwinError:
    """A directory where a file is expected: said as such, not as the OS fault it causes."""
    return BaldwinError(f"{os.fspath(path)} is a directory; give a file path")


def os_problem(action: str, path: os.PathLike | str, err: OSError) -> BaldwinError:
    """`cannot <action> <path>: <the OS reason>` as one user-facing error (a directory where a file
    is expected, `is_a_directory`)."""
    if isinstance(err, IsADirectoryError):
        return is_a_directory(path)
    reason = err.strerror or str(err) or type(err).__name__
    return BaldwinError(f"cannot {action} {os.fspath(path)}: {reason}")
