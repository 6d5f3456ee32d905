"""The Ray backend: chunks of tens of genomes as Ray tasks, each run by the same compiled kernel.

The caller may hand it a warm-up function, run once on every worker before any task.
Without an address (and no RAY_ADDRESS) it starts a private local Ray with no dashboard, which
accepts only callers holding its authentication token (Ray's default since 2.5x; Ray maps a
loopback node address to the host's reachable one, so its core servers are not confined to
127.0.0.1); with an address (`--ray-address ADDR`, or `auto` inside a cluster) it joins that
cluster.
A task is a pure function of its chunk, so a task retried after a lost worker returns the same
result, and the campaign is bit-identical to the local backends.
"""

from __future__ import annotations

import math
import os
from typing import Callable, Sequence

from baldwin.errors import BaldwinError

MIN_CHUNK = 10
"""Genomes per task at least: Ray costs about 0.1 ms per task and a worker's set-up more."""
TASKS_PER_CPU = 2
"""Enough tasks to even out uneven lifetimes without making them tiny."""
TASK_RETRIES = 5
"""Ray reruns a task whose worker died this many times before failing the generation."""
LOST = ("WorkerCrashedError", "NodeDiedError", "ObjectLostError", "LocalRayletDiedError", "RaySystemError")
"""Ray's errors for work lost with a process or node (not an error the task itself raised)."""


def _import_ray():
    try:
        import ray
    except ImportError:
        raise BaldwinError('the Ray backend needs Ray: pip install "baldwin-erl[ray]"') from None
    return ray


class RayBackend:
    name = "ray"
    kernel_parallel = False  # one CPU per task: the cluster's parallelism is across tasks

    def __init__(self, address: str | None = None, warm_up: Callable[[], None] | None = None):
        ray = _import_ray()
        self.ray = ray
        address = address or os.environ.get("RAY_ADDRESS") or None
        self.owns_cluster = address is None and not ray.is_initialized()
        if not ray.is_initialized():
            options = dict(ignore_reinit_error=True, log_to_driver=False, configure_logging=False)
            try:
                if address is None:  # a private local Ray: no dashboard, token authentication
                    os.environ.setdefault("RAY_AUTH_MODE", "token")
                    ray.init(include_dashboard=False, **options)
                else:
                    ray.init(address=address, **options)
            except Exception as err:  # Ray raises many kinds: connection, version mismatch, ...
                where = f"at {address}" if address else "locally"
                raise BaldwinError(f"could not start or join Ray {where}: {str(err).splitlines()[0]}") from None
        self._remote = ray.remote(num_cpus=1, max_retries=TASK_RETRIES, retry_exceptions=False)(_run_task)
        if warm_up is not None:  # the caller's warm-up (loading the compiled kernels, say) on every
            warm = ray.remote(num_cpus=1)(warm_up)  # worker before the first generation, which then waits for none
            self._get([warm.remote() for _ in range(self.cpus)], "the workers' warm-up")

    @property
    def cpus(self) -> int:
        return max(1, int(self.ray.cluster_resources().get("CPU", 1)))

    def chunks(self, n: int) -> list[slice]:
        size = max(MIN_CHUNK, math.ceil(n / (TASKS_PER_CPU * self.cpus)))
        return [slice(start, min(start + size, n)) for start in range(0, n, size)]

    def map(self, fn: Callable, chunks: Sequence) -> list:
        refs = [self._remote.remote(fn, chunk) for chunk in chunks]
        return self._get(refs, "a task")

    def _get(self, refs: list, what: str) -> list:
        """The tasks' results; a worker or node that died more often than Ray retries is one line
        (nothing of the unfinished generation is stored, so rerunning the command resumes before it)."""
        lost = tuple(getattr(self.ray.exceptions, name) for name in LOST if hasattr(self.ray.exceptions, name))
        try:
            return self.ray.get(refs)
        except lost as err:
            reason = (str(err).strip().splitlines() or [""])[0][:200]
            raise BaldwinError(f"Ray lost {what}: its worker or node died ({type(err).__name__}"
                               f"{': ' + reason if reason else ''}), {TASK_RETRIES} retries included; rerun the command "
                               "to resume from the last stored generation") from None

    def close(self) -> None:
        if self.owns_cluster and self.ray.is_initialized():
            self.ray.shutdown()


def _run_task(fn: Callable, chunk):
    return fn(chunk)
