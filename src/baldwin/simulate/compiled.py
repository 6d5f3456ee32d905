"""Whether a kernel runs without compiling first: compiled in this process, held in numba's on-disk
cache, or being compiled by a helper process (simulate/ahead.py) whose result this one should wait for
and load from the cache instead of compiling it a second time."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable


def kernel_ready(kernel) -> bool:
    """Whether a numba kernel runs without compiling first: compiled in this process already, or
    held in numba's on-disk cache for the current sources (a compile takes tens of seconds)."""
    if kernel.overloads:
        return True
    try:
        return bool(kernel._cache._cache_file._load_index())  # {} when absent or stale
    except Exception:  # numba's internals moved: compile as before
        return True


def kernel_name(kernel: Callable) -> str:
    """A kernel's name, the same in every process."""
    return f"{kernel.py_func.__module__}.{kernel.py_func.__qualname__}"


@dataclass
class Helper:
    """A process compiling kernels into the cache; it sends each one's name when it is there."""

    reports: object
    """The receiving end of the helper's pipe."""
    pending: set[str] = field(default_factory=set)
    """The kernels it was asked for and has not reported yet."""


_helpers: list[Helper] = []


def expect(helper: Helper) -> None:
    """From now on, `wait` for the kernels `helper` compiles."""
    _helpers.append(helper)


def pending(kernel: Callable) -> bool:
    """Whether a helper asked for `kernel` has not reported it yet (without waiting for it)."""
    name = kernel_name(kernel)
    for helper in _helpers:
        while name in helper.pending and helper.reports.poll():
            _receive(helper)
        if name in helper.pending:
            return True
    return False


def _receive(helper: Helper) -> None:
    try:
        helper.pending.discard(helper.reports.recv())
    except (EOFError, OSError):  # the helper stopped: whatever it has not compiled, compile here
        helper.pending.clear()


def wait(kernel: Callable) -> None:
    """Block until a helper that was asked for `kernel` has compiled it (or has stopped)."""
    name = kernel_name(kernel)
    for helper in _helpers:
        while name in helper.pending:
            _receive(helper)
