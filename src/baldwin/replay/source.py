"""Which lifetime a command shows: a genome ('random' or a file), one stored individual of a run
(trial, generation, rank), or a trace from any source `replay` and `plot-lifetime` accept."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baldwin.errors import BaldwinError
from baldwin.simulate.trace import Trace


def chosen_genome(layout, genome: str, genome_seed: int) -> np.ndarray:
    """`--genome random` (drawn from `--genome-seed`) or a genome JSON file of `layout`'s scenario."""
    from baldwin import rng
    from baldwin.simulate import check_seed

    if genome == "random":
        check_seed(genome_seed, "--genome-seed")
        return layout.random(rng.derive_key("genome", genome_seed), 1)[0]
    return layout.load(Path(genome))


def _within(name: str, value: int, top: int, directory: Path) -> None:
    if not 1 <= value <= top:
        raise BaldwinError(f"{name} must be in [1, {top}] for {directory}, got {value}")


def stored_individual(directory: Path, trial: int, generation: int | None, rank: int):
    """(layout, genome, training fitness, generation) of the `rank`-th best individual (from 1) of a
    run's `generation` (from 1; None: the last) in `trial` (from 1), as the run lived it (a run with
    learning off: its learning rates at 0)."""
    from baldwin.evolve.campaign import lived_genomes, load_run
    from baldwin.evolve.ga import ranking

    run = load_run(directory)
    with run.store:
        generation = run.campaign.generations if generation is None else generation
        _within("--trial", trial, run.campaign.trials, directory)
        _within("--generation", generation, run.campaign.generations, directory)
        _within("--rank", rank, run.ga.population, directory)
        genomes, result = run.generation(trial - 1, generation - 1)
    index = ranking(result.fitness)[rank - 1]
    genome = run.layout.check(lived_genomes(run.ga, genomes[index]), f"{directory}: stored genome (a corrupt store?)")
    return run.layout, genome, float(result.fitness[index]), generation


def is_scenario(source: Path) -> bool:
    """Whether `replay` / `plot-lifetime` read `source` as a scenario: a scenario TOML path, or the
    name of a shipped scenario (`a`, `b`, `a_irregular`, `b_return`, ...; see
    `baldwin.config.packaged_scenarios`) unless a run directory of that name is at hand."""
    from baldwin.config import packaged_scenarios
    from baldwin.store.database import STORE_NAME

    text = str(source)
    if text.endswith(".toml"):
        return True
    return text in packaged_scenarios() and not (source / STORE_NAME).is_file()


def trace_from(source: Path, seed: int, trial: int, cohort: str, genome_seed: int) -> Trace:
    """The lifetime `replay` and `plot-lifetime` show, as a trace.

    Args:
        source: a trace (`.npz`, shown as recorded), a genome `.json`, a scenario (a shipped name
            such as `a`, `b`, `a_irregular`, `b_return`, or a scenario TOML path: a random genome),
            or an evolved run directory (the elite of `cohort` in `trial`). A run directory named
            like a shipped scenario is the run.
        seed: the simulation seed of the lifetime (ignored for a trace).
        trial: with a run directory, the trial (from 1).
        cohort: with a run directory, `first` or `last`: the elite of that generation.
        genome_seed: with a scenario, the seed of its random genome (drawn as `simulate` draws it).

    Returns:
        The recorded lifetime.

    Raises:
        BaldwinError: the source is none of these, or names a trial or cohort the run does not have.
    """
    from baldwin.config import load_scenario
    from baldwin.simulate import layout_for
    from baldwin.simulate.trace import record

    text = str(source)
    if not source.exists() and Path(text + ".npz").is_file():  # numpy added the suffix on save
        source, text = Path(text + ".npz"), text + ".npz"
    if text.endswith(".npz") or (source.is_file() and source.suffix not in (".json", ".toml")):
        return Trace.load(source)
    if is_scenario(source):
        cfg = load_scenario(text)
        return record(cfg, chosen_genome(layout_for(cfg), "random", genome_seed), seed)
    return record(*chosen_source_genome(source, trial, cohort), seed)


def chosen_source_genome(source: Path, trial: int, cohort: str):
    """(scenario config, genome) of a genome JSON file, or of a run directory's elite of the `cohort`
    (first or last) generation in `trial` (from 1)."""
    from baldwin.config import load_scenario
    from baldwin.config.genome import load_genome

    if str(source).endswith(".json"):
        scenario_id, genome = load_genome(source)
        return load_scenario(scenario_id), genome
    from baldwin.evolve.campaign import load_run
    from baldwin.experiments.protocol import COHORTS, elite

    run = load_run(source)
    with run.store:
        _within("--trial", trial, run.campaign.trials, source)
        if cohort not in COHORTS:
            raise BaldwinError(f"--cohort must be first or last, got {cohort!r}")
        _, genome = elite(run, trial - 1, cohort)
    return run.scenario, genome
