"""The local backends: one chunk per generation, evaluated in this process."""

from __future__ import annotations

from typing import Callable, Sequence

import numba

from baldwin.errors import BaldwinError


_worker_threads = numba.config.NUMBA_NUM_THREADS


def worker_threads() -> int:
    """The threads a parallel run spreads its lifetimes over (default: every core numba sees).

    Not `numba.get_num_threads()`: that call starts numba's threading layer, whose OpenMP runtime
    is torch's too, and would change the caller's `torch.get_num_threads()`. The kernels have no
    prange loop, so the layer is never needed.
    """
    return _worker_threads


def set_worker_threads(n: int) -> None:
    """`worker_threads()` from now on; `n` in [1, NUMBA_NUM_THREADS] (checked by the caller)."""
    global _worker_threads
    _worker_threads = n


class SerialBackend:
    """The population kernel on one thread."""

    name = "serial"
    kernel_parallel = False

    def chunks(self, n: int) -> list[slice]:
        return [slice(0, n)]

    def map(self, fn: Callable, chunks: Sequence) -> list:
        return [fn(chunk) for chunk in chunks]

    def close(self) -> None:
        pass


class ThreadsBackend(SerialBackend):
    """The population kernel's lifetimes spread over `workers` threads (default: every core)."""

    name = "threads"
    kernel_parallel = True

    def __init__(self, workers: int | None = None):
        if workers is not None:
            if not 1 <= workers <= numba.config.NUMBA_NUM_THREADS:
                raise BaldwinError(f"--workers must be in [1, {numba.config.NUMBA_NUM_THREADS}] on this machine, got {workers}")
            set_worker_threads(workers)
