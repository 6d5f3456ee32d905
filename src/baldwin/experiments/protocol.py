"""The test protocol of 4.2.1: the best individual of the first and of the last generation of every
trial, each run on test seeds that training never used (1000-1029 by default).

Results go into the run's store (one transaction per trial and cohort, so an interrupted run
resumes) and into DIR/tests.csv.
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

import numpy as np

from baldwin.backends import Backend
from baldwin.errors import BaldwinError, brief
from baldwin.evolve.campaign import Run, evaluate_pairs, lived_genomes, load_run
from baldwin.evolve.ga import ranking
from baldwin.experiments.seeds import PROTOCOL, span
from baldwin.store.database import seed_text
from baldwin.store.files import write_atomically
from baldwin.store.limits import require_memory
from baldwin.sim.registry import world
from baldwin.simulate import MAX_SEED, count_names, require_lifetimes

TEST_SEEDS = span(PROTOCOL)
"""The thesis's test seeds (4.2.1), never used in training or tuning: "1000-1029"."""

COHORTS = ("first", "last")  # generation 1, the last generation
TESTS_CSV = "tests.csv"
SEED_BYTES = 120
"""Memory of one parsed seed (a Python int in a set and a list)."""
_SEED_PART = re.compile(r"\s*([0-9]{1,40})\s*(?:-\s*([0-9]{1,40})\s*)?")


def parse_seeds(text: str, option: str = "--seeds", examples: tuple[str, str] = ("1000-1029", "1000,1005")) -> list[int]:
    """Parse a seed list as the command line writes it.

    Args:
        text: comma-separated parts, each a seed or a closed range: '1000-1029',
            '1000,1003,1010', or both ('1000-1009,2000').
        option: the option named in a refusal.
        examples: a range and a list the refusal suggests.

    Returns:
        The distinct seeds, sorted.

    Raises:
        BaldwinError: a malformed part, a downward range, a seed out of range, or more seeds than
            memory allows (checked before a seed is listed).
    """
    ranges, shown = [], brief(repr(text), 40)
    for part in text.split(","):
        match = _SEED_PART.fullmatch(part)
        if match is None:
            raise BaldwinError(f"{option} {shown}: use a range such as {examples[0]} or a list such as {examples[1]}")
        first, last = int(match[1]), int(match[2] or match[1])
        if first > last:
            raise BaldwinError(f"{option} {shown}: the range {first}-{last} runs downwards; write it {last}-{first}")
        if last > MAX_SEED:
            raise BaldwinError(f"{option} {shown}: seeds must be integers in [0, {MAX_SEED}]")
        ranges.append((first, last))
    count = sum(last - first + 1 for first, last in ranges)
    require_memory(f"{option} {shown} ({count:,} seeds)", count * SEED_BYTES, "give fewer seeds")
    return sorted({seed for first, last in ranges for seed in range(first, last + 1)})


def elite(run: Run, trial: int, cohort: str) -> tuple[int, np.ndarray]:
    """(generation, genome) of the best individual of the cohort's generation."""
    generation = 0 if cohort == "first" else run.campaign.generations - 1
    genomes, result = run.generation(trial, generation)
    return generation, genomes[ranking(result.fitness)[0]]


def run_tests(directory: Path, seeds: list[int], backend: Backend) -> Run:
    """The test protocol of 4.2.1 (`baldwin test`): every trial's first- and last-generation elite,
    one lifetime on each of `seeds`; writes tests.csv.

    Lifetimes the store already holds are not run again, so a killed test resumes.

    Args:
        directory: a run directory whose evolution is complete.
        seeds: the test seeds (the protocol's are 1000-1029; `parse_seeds`).
        backend: where lifetimes run.

    Returns:
        The run with its store open (the caller closes it).

    Raises:
        BaldwinError: an unfinished evolution, other seeds than the run was first tested on, or a
            directory another process owns.
    """
    run = load_run(directory, command="test")
    try:
        if not run.complete():
            raise BaldwinError(f"{directory}: evolution is not complete; finish it with the same `baldwin evolve` command first")
        require_lifetimes(run.scenario, len(seeds), f"testing on {len(seeds):,} seeds", "test on fewer seeds")
        seeds = run.store.test_seeds(seeds)
        for (trial, cohort), todo in untested(run, seeds).items():
            generation, genome = elite(run, trial, cohort)
            rows = np.repeat(lived_genomes(run.ga, genome[None, :]), len(todo), axis=0)  # learning off: rates at 0
            result = evaluate_pairs(run.scenario, rows, np.array(todo), backend)
            run.store.commit_tests(trial, cohort, generation, genome, todo, result)
        write_tests_csv(run)
    except BaseException:
        run.store.close()
        raise
    return run


def untested(run: Run, seeds: list[int]) -> dict[tuple[int, str], list[int]]:
    """Per trial and cohort, the seeds the store holds no test lifetime of (all of them for a trial
    and cohort not begun; a lifetime is a pure function of its genome and seed, so testing only
    these completes the protocol as an uninterrupted run would). Refuses stored lifetimes the
    protocol never runs."""
    stored = run.store.tested()
    wanted = {(trial, cohort, seed) for trial in range(run.campaign.trials) for cohort in COHORTS for seed in seeds}
    if extra := len(stored - wanted):
        raise BaldwinError(f"{run.store.path}: table tests holds {extra} test lifetime{'s' * (extra > 1)} outside the "
                           f"protocol ({run.campaign.trials} trials, cohorts first and last, seeds {seed_text(seeds)}; "
                           "a store edited by another tool?): evolve and test into a new --out")
    missing = {}
    for trial in range(run.campaign.trials):
        for cohort in COHORTS:
            todo = [seed for seed in seeds if (trial, cohort, seed) not in stored]
            if todo:
                missing[trial, cohort] = todo
    return missing


def require_tested(run: Run) -> None:
    """Refuse a run whose test protocol has not run to its end (`baldwin test` not run, or killed
    part-way), naming the command that completes it."""
    command = f"baldwin test {run.directory}"
    try:
        seeds = run.store.test_seeds(None)
    except BaldwinError:
        raise BaldwinError(f"{run.directory}: no test results; run `{command}` first") from None
    if seeds != list(PROTOCOL):
        command += f" --seeds {seed_text(seeds)}"
    missing = sum(len(todo) for todo in untested(run, seeds).values())
    if missing:
        needed = 2 * run.campaign.trials * len(seeds)
        raise BaldwinError(f"{run.directory}: the test protocol is incomplete ({needed - missing} of {needed} "
                           f"lifetimes): run `{command}` to finish it")


def is_tested(run: Run) -> bool:
    """Whether the run's test protocol has run to its end."""
    try:
        require_tested(run)
    except BaldwinError:
        return False
    return True


def csv_columns(cfg) -> list[str]:
    """tests.csv columns: the contract's first eight, then per-phase counts (phase numbered from 1)."""
    phases = range(1, len(cfg.time.phases) + 1)
    names = count_names(cfg)
    columns = ["scenario", "trial", "cohort", "seed", "fitness", "survived", "ticks", "mean_energy"]
    columns += [f"{name.lower()}_{p}" for name in names for p in phases]
    return columns + world(cfg).extra.csv_columns(len(phases))


def tests_csv_text(cfg, keys, result) -> str:
    """tests.csv of `result`'s rows; `keys[i]` is (trial from 0, cohort, seed) of row i."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(csv_columns(cfg))
    columns = world(cfg).extra
    extra = columns.split(result.extra, len(cfg.time.phases))
    for i, (trial, cohort, seed) in enumerate(keys):
        row = [cfg.scenario, trial + 1, cohort, seed, repr(float(result.fitness[i])),
               int(result.survived[i]), int(result.ticks[i]), repr(float(result.mean_energy[i]))]
        row += [int(v) for v in result.counts[i].T.ravel()]
        row += columns.csv_values(extra, i)
        writer.writerow(row)
    return buffer.getvalue()


def write_tests_csv(run: Run) -> Path:
    keys, _, result = run.store.tests(run.layout.size, run.counts_shape, run.extra_width)
    text = tests_csv_text(run.scenario, [(trial, cohort, seed) for trial, cohort, seed, _ in keys], result)
    return write_atomically(run.directory / TESTS_CSV, text)
