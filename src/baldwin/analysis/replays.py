"""The report's replay pages: each trial's last-generation elite living its lifetime on the run's
first test seed, one self-contained page each (replays/).

A replay is recorded by the plain-Python reference (simulate/trace.py), about 30,000 ticks a second
on one core: a thesis-length lifetime takes over a second, and the pages are most of a report's
time. So `Replays` records them in worker processes, started before the report makes its tables
and figures, and the report collects each run's pages when it reaches them. The pages are the same
bytes whichever process records them.
"""

from __future__ import annotations

import multiprocessing
import signal
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baldwin.backends.local import worker_threads
from baldwin.config import ScenarioConfig
from baldwin.store.files import make_directory

PARALLEL_FROM_TICKS = 150_000
"""Record in worker processes only when the pages hold at least this many lifetime ticks (about 5 s
of recording): below it, a worker's start (about 1 s of imports) costs more than it saves."""


@dataclass(frozen=True)
class Page:
    """One replay page to record: a lifetime and where its page goes."""

    scenario: ScenarioConfig
    genome: np.ndarray
    seed: int
    path: Path
    title: str


def run_pages(run, out: Path) -> list[Page] | str:
    """The replay pages of `run` (an evolved and tested run), or why it has none."""
    from baldwin.evolve.campaign import lived_genomes
    from baldwin.experiments.protocol import elite

    cfg = run.scenario
    if cfg.robots is not None and cfg.robots.on:
        return ("None: a replay shows one lone learner, and this run's learners share their arena "
                f"([robots] count = {cfg.robots.count}).")
    seed = run.store.test_seeds(None)[0]
    lived = lambda trial: lived_genomes(run.ga, elite(run, trial, "last")[1])  # noqa: E731 - as the tests lived it
    return [Page(cfg, lived(trial), seed, out / "replays" / f"{cfg.scenario}_trial{trial + 1}.html",
                 f"Scenario {cfg.scenario.upper()}, trial {trial + 1}: last-generation elite on test seed {seed}")
            for trial in range(run.campaign.trials)]


def record_page(page: Page) -> Path:
    from baldwin.replay.page import write_page
    from baldwin.simulate.trace import record

    return write_page(record(page.scenario, page.genome, page.seed), page.path, page.title)


def _ignore_interrupts() -> None:
    """A worker leaves Ctrl-C to the report, which stops it (no traceback from each worker)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class Replays:
    """Records pages in the background, on `worker_threads()` worker processes (or in this
    process when that is one, or when the pages are short); a context manager that stops its
    workers on the way out. A worker that dies (killed by the OS for memory, or by hand) loses no
    page: the pool reports it, and this process records what the workers did not."""

    def __init__(self, pages: list[Page]):
        self._pool = None
        self._pending = {}
        for directory in sorted({page.path.parent for page in pages}):  # made here: a failed command removes them
            make_directory(directory)
        ticks = sum(p.scenario.time.lifetime_ticks for p in pages)
        workers = min(worker_threads(), len(pages))
        if workers > 1 and ticks >= PARALLEL_FROM_TICKS:
            self._pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_ignore_interrupts)
            for page in pages:
                self._pending[page.path] = self._pool.submit(record_page, page)

    def wait(self, pages: list[Page]) -> None:
        """Block until `pages` are written (recording here those no worker took, or whose worker
        died); a worker's error is raised here."""
        for page in pages:
            result = self._pending.pop(page.path, None)
            if result is None:
                record_page(page)
                continue
            try:
                result.result()
            except BrokenProcessPool:  # a worker died: every page not yet written is recorded here
                record_page(page)
                self._pending.clear()

    def __enter__(self) -> Replays:
        return self

    def __exit__(self, kind, *_) -> None:
        if self._pool is not None:
            if kind is not None or self._pending:  # an error or an interrupt: what is still recording is not wanted
                for worker in list(getattr(self._pool, "_processes", {}).values()):
                    worker.terminate()
            self._pool.shutdown(wait=True, cancel_futures=True)
