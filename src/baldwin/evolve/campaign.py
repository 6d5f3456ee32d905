"""A campaign: independent GA trials of one scenario (2.3), evaluated by a backend, kept in a store.

Seeds are derived by hashing (campaign seed, scenario, trial, generation, role) — never from a
global RNG or from task order — so every backend gives the same results and a resumed run
continues exactly where the killed one stopped.
"""

from __future__ import annotations

import functools
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np

import baldwin
from baldwin import rng
from baldwin.backends import Backend
from baldwin.config import ScenarioConfig
from baldwin.errors import BaldwinError
from baldwin.config.evolution import LEARNING, MIN_POPULATION
from baldwin.config.genome import ALPHA1, P2
from baldwin.evolve.ga import GAConfig, ranking
from baldwin.evolve.optimizers import optimizer_for
from baldwin.sim.registry import world
from baldwin.simulate import MAX_SEED, PopulationResult, count_names, layout_for, require_lifetimes, run_population
from baldwin.store import Evaluated, Store

TRAINING_MODES = ("fixed", "per-generation", "fresh-actions")
MAX_TRIALS = 10_000
MAX_GENERATIONS = 1_000_000
CSV_EVERY_S = 2.0
"""generations.csv is rewritten after a trial's last generation and otherwise at most this often."""


@dataclass(frozen=True)
class CampaignConfig:
    """What a campaign runs: its trials, their length, its seed and its training regime (the GA's
    population is `GAConfig`)."""

    trials: int = 10
    """Independent GA runs (thesis: 10)."""
    generations: int = 50
    """Generations per trial (thesis: 50)."""
    seed: int = 0
    """Campaign seed: every other seed is derived from it."""
    training: str = "fixed"
    """'fixed': one training seed per trial for all generations (the thesis's set-up, see
    docs/assumptions.md [GA-training]; elites carried); 'per-generation': a new seed each generation
    (elites re-evaluated); 'fresh-actions': the fixed arena with a new action-sampling stream for
    every evaluation (elites re-evaluated)."""
    training_seeds: int = 1
    """Lifetimes per evaluation; fitness is their mean."""

    def check(self) -> None:
        for name, value, top in (("--trials", self.trials, MAX_TRIALS), ("--generations", self.generations, MAX_GENERATIONS),
                                 ("--training-seeds", self.training_seeds, MAX_TRIALS)):
            if not isinstance(value, int) or isinstance(value, bool) or not 1 <= value <= top:
                raise BaldwinError(f"{name} must be an integer in [1, {top:,}], got {value!r}")
        if not 0 <= self.seed <= MAX_SEED:
            raise BaldwinError(f"--seed must be an integer in [0, {MAX_SEED}], got {self.seed}")
        if self.training not in TRAINING_MODES:
            raise BaldwinError(f"--training must be one of {', '.join(TRAINING_MODES)}, got {self.training!r}")


def check_request(scenario: ScenarioConfig, campaign: CampaignConfig, ga: GAConfig) -> None:
    """Refuse a campaign that cannot run, or would not fit in memory, before anything is written."""
    campaign.check()
    if not isinstance(ga.population, int) or ga.population < MIN_POPULATION:
        raise BaldwinError(f"--population must be an integer of at least {MIN_POPULATION}, got {ga.population!r}")
    optimizer_for(layout_for(scenario), ga)  # refuses an unknown optimizer, or one the population cannot feed
    robots = scenario.robots
    if ga.learning not in LEARNING:
        raise BaldwinError(f"--learning must be one of {', '.join(LEARNING)}, got {ga.learning!r}")
    if ga.learning == "lamarckian":
        for refused, why in ((ga.optimizer != "ga", f"--optimizer {ga.optimizer}: the GA breeds from the written-back genomes"),
                             (campaign.training_seeds > 1, f"--training-seeds {campaign.training_seeds}: one training "
                                                           "lifetime writes its weights back"),
                             (robots is not None and robots.on, "[robots]: a lone learner's weights are written back")):
            if refused:
                raise BaldwinError(f"--learning lamarckian does not combine with {why}")
    if robots is not None and robots.companions == "population" and robots.count > ga.population:
        raise BaldwinError(f"robots.count = {robots.count} with companions drawn from the population needs "
                           f"--population {robots.count} or more, got {ga.population}")
    require_lifetimes(scenario, ga.population * campaign.training_seeds,
                      f"a generation of --population {ga.population:,} x --training-seeds {campaign.training_seeds}",
                      "choose a smaller --population")


def run_config(scenario: ScenarioConfig, campaign: CampaignConfig, ga: GAConfig) -> dict:
    """Everything a run's results depend on (compared on resume)."""
    return {"scenario": scenario.model_dump(mode="json"), "campaign": asdict(campaign), "ga": ga.stored(),
            "code_version": baldwin.__version__}


def _seed(*parts) -> int:
    return rng.derive_key(*parts) & MAX_SEED


def training_seeds(campaign: CampaignConfig, scenario_id: str, trial: int, generation: int) -> np.ndarray:
    """The simulation seeds every individual of (trial, generation) is evaluated on."""
    when = generation if campaign.training == "per-generation" else 0
    return np.array([_seed(campaign.seed, scenario_id, trial, when, "training", k)
                     for k in range(campaign.training_seeds)], dtype=np.int64)


def policy_seeds(campaign: CampaignConfig, scenario_id: str, trial: int, generation: int, n: int) -> np.ndarray | None:
    """With 'fresh-actions', the (n, K) seeds of the action-sampling streams of every individual's K
    lifetimes of (trial, generation); otherwise None (each training seed's own stream)."""
    if campaign.training != "fresh-actions":
        return None
    return np.array([[_seed(campaign.seed, scenario_id, trial, generation, "policy", i, k)
                      for k in range(campaign.training_seeds)] for i in range(n)], dtype=np.int64)


def population_companions(campaign: CampaignConfig, scenario: ScenarioConfig, trial: int, generation: int,
                          population: np.ndarray, n_seeds: int) -> np.ndarray | None:
    """With [robots] companions = "population": the other learners of every (individual, seed)
    lifetime of (trial, generation), (n, seeds, count - 1, genes), each row count - 1 distinct
    members other than the individual, drawn uniformly. None with clones (or a lone learner)."""
    robots = scenario.robots
    if robots is None or not robots.on or robots.companions != "population":
        return None
    n, others = len(population), robots.count - 1
    u = rng.uniforms(rng.derive_key(campaign.seed, scenario.scenario, trial, generation, "companions"),
                     n * n_seeds * others).reshape(n, n_seeds, others)
    rows = np.empty((n, n_seeds, others), dtype=np.int64)
    for i in range(n):
        for k in range(n_seeds):
            pool = [m for m in range(n) if m != i]
            rows[i, k] = [pool.pop(int(u[i, k, c] * len(pool))) for c in range(others)]
    return population[rows]


def ga_key(campaign: CampaignConfig, scenario_id: str, trial: int, generation: int) -> int:
    return rng.derive_key(campaign.seed, scenario_id, trial, generation, "ga")


def initial_population(campaign: CampaignConfig, scenario: ScenarioConfig, ga: GAConfig, trial: int) -> np.ndarray:
    return layout_for(scenario).random(rng.derive_key(campaign.seed, scenario.scenario, trial, "initial"), ga.population)


def extra_width(scenario: ScenarioConfig) -> int:
    return world(scenario).extra.width(len(scenario.time.phases))


def extra_columns(result: PopulationResult) -> np.ndarray:
    """The world's per-lifetime extra floats kept in the store (sim/registry.py: ExtraColumns)."""
    return world(result.scenario).extra.pack(result.extra, len(result.fitness))


def without_learning(genomes: np.ndarray) -> np.ndarray:
    """The genomes with their four learning rates at 0 (alpha1, alpha2, p1, p2): lifetimes in which the
    weights never change, so the evolved initial weights are the policy (the softmax and the beta
    schedule still act)."""
    frozen = np.array(genomes, dtype=np.float64, copy=True)
    frozen[..., ALPHA1 : P2 + 1] = 0.0
    return frozen


def lived_genomes(ga: GAConfig, genomes: np.ndarray) -> np.ndarray:
    """The genomes as a run's lifetimes live them: rates at 0 with learning off, else as they are."""
    return without_learning(genomes) if ga.learning == "off" else genomes


def evaluate_chunk(chunk: tuple, parallel: bool, learned: bool = False) -> PopulationResult:
    """One task: (scenario config, genome rows, simulation seeds, policy seeds or None, companions or
    None) -> their lifetimes (with `learned`, also the weights each ended with)."""
    scenario, genomes, seeds, policy, companions = chunk
    return run_population(scenario, genomes, seeds, parallel=parallel, policy_seeds=policy, companions=companions,
                          learned=learned)


def evaluate_pairs(scenario: ScenarioConfig, genomes: np.ndarray, seeds: np.ndarray, backend: Backend,
                   policy: np.ndarray | None = None, companions: np.ndarray | None = None,
                   learned: bool = False) -> Evaluated:
    """One lifetime per (genome row, seed) pair, through the backend; `policy`: per pair, the seed of
    the action-sampling stream (default: the seed's own); `companions`: per pair, the genomes of the
    other learners in its arena ([robots]; default: clones); `learned`: also each genome with the
    weights its lifetime ended with (a lone learner)."""
    part_of = lambda a, part: None if a is None else a[part]  # noqa: E731
    tasks = [(scenario, genomes[part], seeds[part], part_of(policy, part), part_of(companions, part))
             for part in backend.chunks(len(genomes))]
    parts = backend.map(functools.partial(evaluate_chunk, parallel=backend.kernel_parallel, learned=learned), tasks)
    cat = lambda name: np.concatenate([getattr(p, name) for p in parts])  # noqa: E731
    ticks = cat("ticks")
    return Evaluated(
        fitness=cat("fitness"),
        survived=cat("survived").astype(float),
        non_finite=cat("non_finite"),
        ticks=ticks.astype(float),
        mean_energy=cat("mean_energy"),
        counts=cat("counts"),
        extra=np.concatenate([extra_columns(p) for p in parts]),
        robot_ticks=int(ticks.sum()),
        learned=cat("learned") if learned else None,
    )


def evaluate(scenario: ScenarioConfig, genomes: np.ndarray, seeds: np.ndarray, backend: Backend,
             policy: np.ndarray | None = None, companions: np.ndarray | None = None, learned: bool = False) -> Evaluated:
    """Every genome on every seed; per genome, the means over its seeds (counts summed). `policy`:
    (genomes, seeds) seeds of the action-sampling streams (default: each seed's own); `companions`:
    (genomes, seeds, robots - 1, genes), the other learners of each lifetime's arena (default: clones);
    `learned`: also each genome with the weights its lifetime ended with (one seed only)."""
    n, k = len(genomes), len(seeds)
    each = evaluate_pairs(scenario, np.repeat(genomes, k, axis=0), np.tile(seeds, n), backend,
                          None if policy is None else policy.reshape(n * k),
                          None if companions is None else companions.reshape(n * k, *companions.shape[2:]), learned)
    per = lambda a: a.reshape(n, k, *a.shape[1:])  # noqa: E731
    return Evaluated(
        fitness=per(each.fitness).mean(axis=1),
        survived=per(each.survived).mean(axis=1),
        non_finite=per(each.non_finite).any(axis=1),
        ticks=per(each.ticks).mean(axis=1),
        mean_energy=per(each.mean_energy).mean(axis=1),
        counts=per(each.counts).sum(axis=1),
        extra=per(each.extra).mean(axis=1),
        robot_ticks=each.robot_ticks,
        learned=each.learned,
    )


@dataclass
class GenerationReport:
    trial: int
    generation: int
    max_fitness: float
    mean_fitness: float
    success_rate: float
    robot_ticks: int
    kernel_s: float
    wall_s: float


def run_campaign(scenario: ScenarioConfig, campaign: CampaignConfig, ga: GAConfig, directory: Path,
                 backend: Backend, on_generation: Callable[[GenerationReport], None] | None = None) -> Store:
    """Run (or resume) every trial of a campaign to its last generation (`baldwin evolve`).

    A stopped campaign resumes from its last completed generation, bit-identical to an
    uninterrupted one; a finished one does nothing.

    Args:
        scenario: the scenario evolved on.
        campaign: trials, generations, seed and training regime.
        ga: the population structure.
        directory: the run directory (new, empty, or one made with the same configuration).
        backend: where lifetimes run (`baldwin.evolve.runners.open_backend`: threads, serial, ray).
        on_generation: called after every stored generation (the progress display).

    Returns:
        The run's store, still open: the caller closes it.

    Raises:
        BaldwinError: a directory holding another configuration or owned by another process, or a
            request out of range.
    """
    check_request(scenario, campaign, ga)
    store = Store.open(directory, run_config(scenario, campaign, ga), baldwin.__version__)
    try:
        _run_trials(store, scenario, campaign, ga, directory, backend, on_generation)
    except BaseException:
        store.close()
        raise
    return store


def _run_trials(store, scenario, campaign, ga, directory, backend, on_generation) -> None:
    layout = layout_for(scenario)
    optimizer = optimizer_for(layout, ga)
    counts_shape = (len(scenario.time.phases), len(count_names(scenario)))
    stored = lambda trial, g: store.generation(trial, g, layout.size, counts_shape, extra_width(scenario))  # noqa: E731
    store.write_generations_csv(directory)
    csv_written = time.perf_counter()
    for trial in range(campaign.trials):
        generation, population = store.resume_point(trial, (ga.population, layout.size))
        previous = state = None
        if population is None and generation == 0:
            population = initial_population(campaign, scenario, ga, trial)
        elif generation < campaign.generations:
            if population is None:
                raise BaldwinError(f"{store.path}: trial {trial + 1} lacks its GA state (a corrupt store?)")
            _, previous = stored(trial, generation - 1)
            history = ((genomes, result.fitness) for genomes, result in (stored(trial, g) for g in range(generation)))
            keys = [ga_key(campaign, scenario.scenario, trial, g) for g in range(generation)]
            state = optimizer.restore(history, keys, population)
        while generation < campaign.generations:
            started = time.perf_counter()
            result = _evaluate_generation(scenario, campaign, ga, population, previous, trial, generation, backend)
            kernel_s = time.perf_counter() - started
            last = generation + 1 == campaign.generations
            state = optimizer.tell(state, inherited(layout, ga, population, result), result.fitness)
            following = None if last else optimizer.ask(state, ga_key(campaign, scenario.scenario, trial, generation))
            store.commit_generation(trial, generation, population, result, following)
            if last or time.perf_counter() - csv_written > CSV_EVERY_S:  # the store is the record; the
                store.write_generations_csv(directory)  # CSV view follows it at most every CSV_EVERY_S
                csv_written = time.perf_counter()
            if on_generation is not None:
                on_generation(GenerationReport(trial, generation, float(result.fitness.max()), float(result.fitness.mean()),
                                               float(result.survived.mean()), result.robot_ticks, kernel_s,
                                               time.perf_counter() - started))
            population, previous, generation = following, result, generation + 1


def inherited(layout, ga: GAConfig, population: np.ndarray, result: Evaluated) -> np.ndarray:
    """What selection and breeding see of an evaluated generation: the genomes themselves, or, with
    lamarckian learning, each with the weights its lifetime ended with, clamped to the gene ranges
    (kept as born where a weight went non-finite; docs/assumptions.md [learning-arms])."""
    if ga.learning != "lamarckian":
        return population
    learned = np.clip(result.learned, layout.low, layout.high)
    return np.where(np.isfinite(learned).all(axis=1, keepdims=True), learned, population)


def _evaluate_generation(scenario, campaign, ga, population, previous, trial, generation, backend) -> Evaluated:
    """With a fixed training arena an elite's lifetime repeats exactly: reuse it instead of rerunning
    (every optimizer puts the previous generation's elites, best first, in its first rows). A
    lamarckian elite is not the genome it was (its weights were written back), so it is rerun."""
    seeds = training_seeds(campaign, scenario.scenario, trial, generation)
    companions = population_companions(campaign, scenario, trial, generation, population, len(seeds))
    lived = lived_genomes(ga, population)
    learned = ga.learning == "lamarckian"
    reuse = (campaign.training == "fixed" and previous is not None and ga.n_elite > 0 and companions is None
             and not learned)
    if not reuse:
        policy = policy_seeds(campaign, scenario.scenario, trial, generation, len(population))
        return evaluate(scenario, lived, seeds, backend, policy, companions, learned)
    elite_results = previous.rows(ranking(previous.fitness)[: ga.n_elite])
    fresh = evaluate(scenario, lived[ga.n_elite :], seeds, backend)
    joined = [np.concatenate([getattr(elite_results, f), getattr(fresh, f)])
              for f in ("fitness", "survived", "non_finite", "ticks", "mean_energy", "counts", "extra")]
    return Evaluated(*joined, robot_ticks=fresh.robot_ticks)


@dataclass
class Run:
    """An evolved run directory, reopened: its store and the configuration it was made with."""

    directory: Path
    """The run directory."""
    store: Store
    """Its open store (close it, or use `with run.store:`)."""
    scenario: ScenarioConfig
    """The scenario it was evolved on, as stored."""
    campaign: CampaignConfig
    """Its campaign configuration."""
    ga: GAConfig
    """Its population structure."""

    @property
    def layout(self):
        return layout_for(self.scenario)

    @property
    def counts_shape(self) -> tuple[int, int]:
        return (len(self.scenario.time.phases), len(count_names(self.scenario)))

    @property
    def extra_width(self) -> int:
        return extra_width(self.scenario)

    def generation(self, trial: int, generation: int) -> tuple[np.ndarray, Evaluated]:
        """One stored generation.

        Args:
            trial: the trial, from 0.
            generation: the generation, from 0.

        Returns:
            (genomes, results): the population as an (n, size) array and its evaluation, in
            individual order.
        """
        return self.store.generation(trial, generation, self.layout.size, self.counts_shape, self.extra_width)

    def complete(self) -> bool:
        return all(self.store.completed_generations(t) == self.campaign.generations for t in range(self.campaign.trials))


def load_run(directory: Path, command: str | None = None) -> Run:
    """Reopen an evolved run directory.

    Args:
        directory: a directory `baldwin evolve` (or `reproduce`) wrote.
        command: None to read it (read-only, also on read-only media), or the name of the command
            that will write it (e.g. "test"), which then holds the directory's lock.

    Returns:
        The run: its open store (the caller closes it) and its stored configuration.

    Raises:
        BaldwinError: no store in the directory, a damaged or foreign one, or (with `command`) a
            directory another process owns.
    """
    from baldwin.config import scenario_from_dict

    store = Store.read(directory, command)
    try:
        config = store.run_config
        scenario = scenario_from_dict(config.get("scenario"), f"{directory} (stored config)")
        try:
            campaign, ga = CampaignConfig(**config["campaign"]), GAConfig(**config["ga"])
        except (KeyError, TypeError):
            raise BaldwinError(f"{store.path}: the stored run configuration is unreadable (a corrupt store?)") from None
        campaign.check()
    except BaseException:
        store.close()
        raise
    return Run(Path(directory), store, scenario, campaign, ga)
