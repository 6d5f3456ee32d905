"""The one way baldwin writes a file: a temporary file in the same directory, then a rename.

Readers never see half a file, and a full disk or a killed process leaves the previous version (or
nothing) in place. Every page, figure, table, trace, genome and CSV the project writes goes through
`write_atomically`; OS failures become one-line errors naming the path and the reason.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import BinaryIO, Callable, Union

from baldwin.errors import BaldwinError, is_a_directory, os_problem

Content = Union[str, bytes, Callable[[BinaryIO], None]]
"""Text (written as UTF-8), bytes, or a function that writes into a binary file object."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomically(target: Path | str, content: Content) -> Path:
    """Write `content` to `target` via a temporary file in its directory and a rename."""
    target = Path(target)
    if target.is_dir():
        raise is_a_directory(target)
    parent = target.parent
    if not parent.is_dir():
        reason = "is not a directory" if parent.exists() else "does not exist"
        raise BaldwinError(f"cannot write {target}: directory {parent} {reason}")
    try:
        handle, temporary = tempfile.mkstemp(dir=parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as err:
        raise os_problem("write", target, err) from None
    try:
        with os.fdopen(handle, "wb") as stream:
            if isinstance(content, str):
                stream.write(content.encode("utf-8"))
            elif isinstance(content, bytes):
                stream.write(content)
            else:
                content(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes 0600; a written file gets the usual mode
        os.replace(temporary, target)
    except BaseException as err:
        Path(temporary).unlink(missing_ok=True)
        if isinstance(err, OSError):
            raise os_problem("write", target, err) from None
        raise
    return target


def read_bounded(path: Path | str, limit: int, what: str, error: type[BaldwinError] = BaldwinError) -> bytes:
    """The bytes of a small input file (a scenario, a genome), refusing a larger one or an OS failure
    in one line."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            raw = handle.read(limit + 1)
    except FileNotFoundError:
        raise error(f"{what} {path} does not exist") from None
    except IsADirectoryError:
        raise error(str(is_a_directory(path))) from None
    except OSError as err:
        raise error(f"cannot read {what} {path}: {err.strerror}") from None
    if len(raw) > limit:
        raise error(f"{what} {path} is larger than {limit:,} bytes; is it the right file?")
    return raw


_made: list[Path] = []
"""The directories `make_directory` created in this process, in the order it created them."""


def make_directory(path: Path | str) -> Path:
    """Create a directory (and its parents) or raise one line naming it and the OS reason."""
    path = Path(path)
    missing = [p for p in (path, *path.parents) if not p.exists()]
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise os_problem("create directory", path, err) from None
    finally:
        _made.extend(p for p in reversed(missing) if p.is_dir())
    return path


def forget_made_directories() -> None:
    """Start a command: the directories made so far are not its own."""
    _made.clear()


def remove_made_directories(clear: Callable[[Path], None]) -> None:
    """After a refusal: remove, deepest first, the directories `make_directory` created that hold
    nothing once `clear(directory)` has removed what a refused command leaves without results (a
    run directory's lock file); a directory that holds anything else (a store a run began) stays."""
    while _made:
        directory = _made.pop()
        try:
            clear(directory)
            directory.rmdir()
        except OSError:
            pass
