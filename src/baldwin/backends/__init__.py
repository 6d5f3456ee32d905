"""Where lifetimes run: one `map(fn, chunks)` interface, the same compiled kernel behind each.

`serial` runs the population kernel on one thread, `threads` (the default) spreads its lifetimes over
the machine's cores on threads (simulate.run_rows), `ray` sends chunks of genomes to a Ray cluster (local or
remote). Every backend returns the same results bit for bit: a lifetime is a pure function of
(config, genome, simulation seed).
"""

from __future__ import annotations

from typing import Callable, Protocol, Sequence

from baldwin.errors import BaldwinError


class Backend(Protocol):
    name: str
    kernel_parallel: bool
    """Whether each chunk spreads its lifetimes over numba's thread count (else runs them on one thread)."""

    def chunks(self, n: int) -> list[slice]:
        """How to split n genomes into tasks."""

    def map(self, fn: Callable, chunks: Sequence) -> list:
        """fn applied to every chunk, results in chunk order."""

    def close(self) -> None: ...


BACKENDS = ("threads", "serial", "ray")


def get_backend(name: str, workers: int | None = None, ray_address: str | None = None,
                warm_up: Callable[[], None] | None = None) -> Backend:
    """The backend called `name`. `warm_up` runs once on every worker of a Ray cluster before any task
    (the campaign layer passes one that loads the compiled kernels); the local backends need none."""
    from baldwin.backends.local import SerialBackend, ThreadsBackend

    if ray_address is not None and name != "ray":
        raise BaldwinError("--ray-address needs --backend ray")
    if name == "threads":
        return ThreadsBackend(workers)
    if name == "serial":
        return SerialBackend()
    if name == "ray":
        from baldwin.backends.ray_backend import RayBackend

        return RayBackend(ray_address, warm_up)
    raise BaldwinError(f"unknown backend {name!r}: use one of {', '.join(BACKENDS)}")
