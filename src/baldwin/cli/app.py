"""The `baldwin` command: parses options, calls the package, prints. The rules live below it."""

from __future__ import annotations

import contextlib
import functools
import json
import sys
from pathlib import Path
from typing import Callable, Optional

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from baldwin.experiments.calibration.study import Budget
from baldwin.cli.options import (BackendOpt, CohortOpt, Command, GenomeSeedOpt, Group, JsonOpt, QuietOpt, RayAddressOpt,
                                 ReplayGenomeSeedOpt, ReplaySeedOpt, RunArg, ScenarioArg, SimulationSeedOpt, SourceArg,
                                 TrialOpt, WorkersOpt, choice, field_option, help_of, running_backend, shown)
from baldwin.errors import BaldwinError, os_problem
from baldwin.evolve.campaign import TRAINING_MODES, CampaignConfig
from baldwin.config.evolution import LEARNING, OPTIMIZERS
from baldwin.evolve.ga import GAConfig
from baldwin.evolve.display import CampaignDisplay
from baldwin.experiments.scales import SCALES
from baldwin.experiments.protocol import TEST_SEEDS
from baldwin.experiments.baldwin_effect import ARM_NAMES
from baldwin.experiments.study import REGIME_NAMES, STUDY_SCALES

try:  # typer vendors click from 0.2x on; older releases use click itself
    from typer._click.core import ParameterSource
    from typer._click.exceptions import ClickException, NoArgsIsHelpError
except ImportError:  # pragma: no cover
    from click.core import ParameterSource
    from click.exceptions import ClickException, NoArgsIsHelpError


app = typer.Typer(
    cls=Group,
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Evolutionary reinforcement learning in non-stationary robot worlds.",
)
command = functools.partial(app.command, cls=Command)
screen = Console()
"""Standard output; notes and progress go to standard error."""


def _verdict(result: dict) -> str:
    """How a lifetime ended, in words."""
    return "survived" if result["survived"] else ("weights went non-finite" if result["non_finite"] else "battery ran out")


def package_version() -> str:
    """The installed distribution's version (pyproject's `version`); the package's own `__version__`
    when it runs from a source tree that was never installed."""
    from importlib.metadata import PackageNotFoundError, version

    import baldwin

    try:
        return version("baldwin-erl")
    except PackageNotFoundError:
        return baldwin.__version__


def _print_version(value: bool) -> None:
    if value:
        print(f"baldwin {package_version()}")
        raise typer.Exit()


@app.callback()
def _options(
    show_version: bool = typer.Option(False, "--version", is_eager=True, callback=_print_version,
                                      help="Print the package version and exit."),
):
    pass


def _note(message: str) -> None:
    """A one-line note on stderr, printed literally (a path is not rich markup) and never wrapped."""
    Console(stderr=True, highlight=False, soft_wrap=True).print(message, markup=False)


@command()
def simulate(
    scenario: ScenarioArg,
    seed: SimulationSeedOpt = 1000,
    genome: str = typer.Option("random", "--genome", help="'random' or a genome JSON file."),
    genome_seed: GenomeSeedOpt = 0,
    as_json: JsonOpt = False,
    trace: Optional[Path] = typer.Option(None, "--trace", help="Also record the lifetime, tick by tick, to this .npz file."),
):
    """Run one lifetime and report ticks survived, fitness, energy, actions and captures per phase."""
    from baldwin.config import load_scenario
    from baldwin.replay.source import chosen_genome
    from baldwin.simulate import check_seed, layout_for, single_lifetime

    check_seed(seed, "--seed")
    cfg = load_scenario(scenario)
    genome_row = chosen_genome(layout_for(cfg), genome, genome_seed)
    result = single_lifetime(cfg, genome_row, seed).lifetime(0)
    if trace is not None:
        from baldwin.simulate.trace import record

        _note(f"trace: {record(cfg, genome_row, seed).save(trace)}")
    summary = {"scenario": cfg.scenario, "seed": seed, "genome": genome}
    if genome == "random":
        summary["genome_seed"] = genome_seed
    summary.update(result)
    if as_json:
        print(json.dumps(summary, allow_nan=False))
        return
    verdict = _verdict(result)
    screen.print(f"Scenario {cfg.scenario}, seed {seed}: {verdict} after {result['ticks']:,} ticks; "
                 f"fitness {result['fitness']:.4f}, mean energy {result['mean_energy']:.3f} of capacity")
    captures = result["captures"]
    if isinstance(captures, list):  # Scenario A: captures per phase
        captures = {"captures": captures}
    columns = {**result["actions"], **captures, "penalties": result["penalties"]}
    table = Table("phase", *columns)
    for i, phase in enumerate(result["phases"]):
        table.add_row(escape(f"{i + 1} {phase}"), *(str(v[i]) for v in columns.values()))
    screen.print(table)
    screen.print(f"The columns count decisions ({', '.join(result['actions'])}: each in the phase it began; penalties: "
                 f"CAPTURE decisions charged the capture penalty) and captures ({', '.join(captures)}).",
                 soft_wrap=True, highlight=False, markup=False)
    if "score" in result:
        screen.print(f"capture score S_total_norm {result['score']:+.3f}")


@command()
def baselines(
    scenario: ScenarioArg,
    seeds: str = typer.Option(TEST_SEEDS, "--seeds", help="Simulation seeds: a range or a list."),
    ppo_budget: Optional[int] = typer.Option(None, "--ppo-budget", min=1, help="Also train PPO (Stable-Baselines3, the [rl] extra) for this many decisions (training seeds 0-3 for its 4 envs' first lives, 1,000,000+ after), then test it on the seeds."),
    ppo_model: Optional[Path] = typer.Option(None, "--ppo-model", help="Also test this saved SB3 PPO model on the seeds."),
    ppo_gamma_per_s: Optional[float] = typer.Option(None, "--ppo-gamma-per-s", min=0.0, max=1.0, help="With --ppo-budget: discount by this gamma per second ** the decision's duration (eq. 1.4) instead of 0.99 per decision."),
    ppo_save: Optional[Path] = typer.Option(None, "--ppo-save", help="With --ppo-budget: save the trained model here."),
    tests_csv: Optional[Path] = typer.Option(None, "--tests-csv", help="Also write every policy's lifetimes in tests.csv format (the policy as the cohort); `baldwin report` reads RUN/policies.csv."),
    as_json: JsonOpt = False,
):
    """Scripted strategies, the no-evolution actor-critic and optionally PPO on the seeds: survival, fitness, mean energy."""
    from baldwin.experiments.baselines import baseline_results, summary
    from baldwin.config import load_scenario
    from baldwin.experiments.protocol import parse_seeds

    cfg = load_scenario(scenario)
    seed_list = parse_seeds(seeds)
    extras, results = baseline_results(cfg, seed_list)
    outcome = {"scenario": cfg.scenario, "seeds": seed_list}
    if ppo_budget is not None or ppo_model is not None or ppo_gamma_per_s is not None or ppo_save is not None:
        from baldwin.envs.policies import ppo_baseline

        name, outcome["ppo"], results[name] = ppo_baseline(cfg, seed_list, ppo_budget, ppo_model, ppo_gamma_per_s, ppo_save)
    outcome["policies"] = {key: summary(r) for key, r in results.items()}
    outcome.update(extras)
    if tests_csv is not None:
        from baldwin.envs.policies import write_policy_tests

        _note(f"tests.csv rows: {write_policy_tests(cfg, {key: (seed_list, r) for key, r in results.items()}, tests_csv)}")
    if as_json:
        print(json.dumps(outcome))
        return
    table = Table("strategy", "survival", "fitness", "mean energy",
                  title=f"Scenario {cfg.scenario}: baselines on {len(outcome['seeds'])} seeds")
    for name, row in outcome["policies"].items():
        table.add_row(name, f"{row['survival']:.0%}", f"{row['fitness']:.3f}", f"{row['mean_energy']:.3f}")
    screen.print(table)
    for env, scores in outcome.get("environments", {}).items():
        listed = ", ".join(f"{name} {value:.3f}" for name, value in scores.items())
        screen.print(f"{env} only: {listed}; phase-oracle plays {outcome['oracle'][env]} there")
    if "decisions" in outcome.get("ppo", {}):
        p = outcome["ppo"]
        screen.print(f"PPO budget: {p['decisions']:,} decisions, {p['wall_s']:.0f} s of training ({p['discount']}), "
                     f"training seeds {p['training_seeds']}")


@command()
def bench(
    scenario: str = typer.Option("a", "--scenario", help="Scenario: a, b, or a path to a scenario TOML file."),
    population: Optional[int] = typer.Option(None, "--population", min=2, help="Random genomes, one full lifetime each (default: 200 in A, 2,000 in B)."),
    reference_ticks: int = typer.Option(3000, "--reference-ticks", min=100, help="Length of each reference lifetime."),
    vector: bool = typer.Option(False, "--vector", help="Instead: decisions/s of the vector env (gym.make_vec) for 1, 64 and 1,024 worlds."),
    option: Optional[list[str]] = typer.Option(None, "--option", help="A task with an optional world feature (noise, fault, wander, obstacles, maze, robots; e.g. a_noise): its throughput beside --scenario's, timed in turn. Repeatable."),
    as_json: JsonOpt = False,
):
    """Kernel throughput (robot-ticks/s) on all cores and one thread, and the reference, in one run."""
    from baldwin.experiments.bench import bench_tables, run_bench, run_option_bench, run_vector_bench, vector_table
    from baldwin.config import load_scenario

    cfg = load_scenario(scenario)
    if vector:
        rows = run_vector_bench(cfg)
        if as_json:
            print(json.dumps(rows))
        else:
            screen.print(vector_table(cfg, rows))
        return
    options = {name: load_scenario(name) for name in option or []}
    with contextlib.nullcontext() if as_json else screen.status("benchmarking: compile, all cores, one thread, reference..."):
        result = run_bench(cfg, population=population, reference_ticks=reference_ticks)
        costs = run_option_bench(cfg, options, population=population) if options else []
    if as_json:
        print(json.dumps({**result.to_dict(), **({"options": [c.to_dict() for c in costs]} if costs else {})}))
        return
    for table in bench_tables(cfg, result, reference_ticks, costs):
        screen.print(table)


@command()
def evolve(
    scenario: ScenarioArg,
    out: Path = typer.Option(..., "--out", help="Run directory (SQLite store + generations.csv); rerun to resume."),
    trials: int = field_option(CampaignConfig, "trials"),
    generations: int = field_option(CampaignConfig, "generations"),
    population: Optional[int] = typer.Option(None, "--population", help=escape(
        f"{help_of(GAConfig, 'population')} Default: the scenario's [evolution] population (the thesis's 100).")),
    optimizer: Optional[choice(OPTIMIZERS)] = typer.Option(None, "--optimizer", metavar=shown(OPTIMIZERS), help=escape(
        f"{help_of(GAConfig, 'optimizer')} Default: the scenario's [evolution] optimizer (ga; docs/optimizers.md).")),
    learning: Optional[choice(LEARNING)] = typer.Option(None, "--learning", metavar=shown(LEARNING), help=escape(
        f"{help_of(GAConfig, 'learning')} Default: the scenario's [evolution] learning (on; docs/baldwin-effect.md).")),
    seed: int = field_option(CampaignConfig, "seed"),
    backend: BackendOpt = "threads",
    workers: WorkersOpt = None,
    ray_address: RayAddressOpt = None,
    training: choice(TRAINING_MODES) = field_option(CampaignConfig, "training", metavar=shown(TRAINING_MODES)),
    training_seeds: int = field_option(CampaignConfig, "training_seeds"),
    quiet: QuietOpt = False,
):
    """Evolve learners (the thesis's GA by default): independent trials, each a population over generations."""
    from baldwin.config import load_scenario
    from baldwin.evolve.campaign import check_request, run_campaign

    cfg = load_scenario(scenario)
    campaign = CampaignConfig(trials=trials, generations=generations, seed=seed, training=training,
                              training_seeds=training_seeds)
    ga = GAConfig.from_evolution(cfg.evolution, population, optimizer, learning)
    check_request(cfg, campaign, ga)  # before a backend (a Ray cluster, say) starts
    with running_backend(backend, workers, ray_address) as runner:
        display = CampaignDisplay(trials, generations, enabled=not quiet)
        with display:
            store = run_campaign(cfg, campaign, ga, out, runner, display.update)
    store.close()
    if not quiet:
        _note(display.summary(out))


@command("export-genome")
def export_genome(
    directory: RunArg,
    out: Path = typer.Option(..., "--out", help="The genome JSON file to write."),
    trial: int = typer.Option(1, "--trial", help="Trial, from 1."),
    generation: Optional[int] = typer.Option(None, "--generation", help="Generation, from 1 (default: the last)."),
    rank: int = typer.Option(1, "--rank", help="1 for the generation's best individual, 2 for the next, ..."),
):
    """Write one stored individual as genome JSON, for `simulate --genome` and `replay` (as its run lived it: with learning off, its rates at 0)."""
    from baldwin.store.files import write_atomically
    from baldwin.replay.source import stored_individual

    layout, genome, fitness, generation = stored_individual(directory, trial, generation, rank)
    write_atomically(out, layout.to_json(genome))
    _note(f"{out}: trial {trial}, generation {generation}, rank {rank} (training fitness {fitness:.4f})")


@command("test")
def test_command(
    directory: RunArg,
    seeds: str = typer.Option(TEST_SEEDS, "--seeds", help="Test seeds never used in training: a range or a list."),
    backend: BackendOpt = "threads",
    workers: WorkersOpt = None,
    ray_address: RayAddressOpt = None,
):
    """Test protocol (4.2.1): every trial's first- and last-generation elite on unseen seeds -> DIR/tests.csv."""
    from baldwin.experiments.protocol import parse_seeds, run_tests

    chosen = parse_seeds(seeds)
    with running_backend(backend, workers, ray_address) as runner:
        run = run_tests(directory, chosen, runner)
        run.store.close()
    _note(f"{directory}: {2 * run.campaign.trials * len(chosen)} test lifetimes in tests.csv")


@command()
def report(directory: Path = typer.Argument(..., help="A run directory, or a directory of them (as reproduce writes).")):
    """Tables, figures and an HTML report of evolved and tested runs -> DIR/report/index.html."""
    from baldwin.analysis.report import write_report

    _note(f"report: {write_report(directory)}")


@contextlib.contextmanager
def _holding(lock):
    lock.acquire()
    try:
        yield lock
    finally:
        lock.release()


CampaignSeedsOpt = typer.Option(
    None, "--campaign-seeds", help="Instead of --seed, several campaign seeds: a range (0-2) or a list (0,1,4). Each "
    "seed's run goes to OUT/seed-N (each resumable), then the headline numbers over the seeds to "
    "OUT/campaign_seeds.csv and .md; a single seed writes what --seed writes.")


def _campaign_seeds(ctx: typer.Context, seed: int, text: str | None) -> list[int]:
    """--seed's one seed, or the seeds of --campaign-seeds (not both)."""
    if text is None:
        return [seed]
    if ctx.get_parameter_source("seed") is not ParameterSource.DEFAULT:
        raise BaldwinError("--campaign-seeds and --seed exclude each other: give one of them")
    from baldwin.experiments.campaign_seeds import parse_campaign_seeds

    return parse_campaign_seeds(text)


def _check_out(out: Path, seeds: list[int]) -> None:
    """Refuse an --out that cannot take the seeds' runs, before any backend starts or anything is written."""
    from baldwin.experiments.campaign_seeds import check_holder

    if len(seeds) > 1:
        check_holder(out)
    elif out.exists() and not out.is_dir():
        raise BaldwinError(f"{out} is a file, not a directory: choose another --out")


def _over_seeds(out: Path, seeds: list[int], command: str, run_one: Callable[[Path, int], list[Path]],
                base_of: Callable[[str], str | None] | None = None) -> list[Path]:
    """`run_one(OUT/seed-N, N)` for every campaign seed, then the summary over them in OUT (each run
    against the run `base_of` names, if given)."""
    from baldwin.analysis.seed_summary import write_summary
    from baldwin.experiments.campaign_seeds import seed_directory
    from baldwin.store.files import make_directory
    from baldwin.store.lock import RunLock

    with _holding(RunLock(make_directory(out), command)):
        for seed in seeds:
            written = run_one(seed_directory(out, seed), seed)
            _note(f"campaign seed {seed}: {', '.join(map(str, written))}")
        return write_summary(out, {seed: seed_directory(out, seed) for seed in seeds}, base_of)


def _reproduce_into(out: Path, chosen, names, seed: int, runner, quiet: bool) -> list[Path]:
    """Evolve, test and report every chosen scenario with campaign seed `seed` in `out`; [the report]."""
    from baldwin.analysis.report import write_report
    from baldwin.evolve.campaign import run_campaign
    from baldwin.experiments.protocol import parse_seeds, run_tests
    from baldwin.simulate.ahead import compile_ahead, population_job, scripted_job
    from baldwin.store.files import make_directory
    from baldwin.store.lock import RunLock

    campaign = chosen.campaign(seed)
    with _holding(RunLock(make_directory(out), "reproduce")):
        # this process compiles the first scenario's kernels, a helper the later ones': the report's
        # scripted kernel of a world compiles in a third of the time where its learner's kernel did
        compile_ahead([job for _, cfg in names[1:] for job in (population_job(cfg), scripted_job(cfg))])
        for name, scenario_cfg in names:
            display = CampaignDisplay(chosen.trials, chosen.generations, enabled=not quiet, label=f"scenario {name}")
            with display:
                run_campaign(scenario_cfg, campaign, chosen.ga(scenario_cfg), out / name, runner, display.update).close()
            run_tests(out / name, parse_seeds(chosen.test_seeds), runner).store.close()
            _note(f"scenario {name}: evolved and tested in {out / name}")
        return [write_report(out)]


@command()
def reproduce(
    ctx: typer.Context,
    out: Path = typer.Option(Path("reproduction"), "--out", help="Directory of the reproduction (resumable)."),
    scale: choice(tuple(SCALES)) = typer.Option("full", "--scale", metavar=shown(SCALES),
                                                help="full: the thesis's 10 x 50 x 100 and 30 test seeds; quick: 5 x 20 x 40."),
    scenario: str = typer.Option("both", "--scenario", help="a, b, both, a shipped task (a_irregular, b_return) or a scenario TOML file."),
    seed: int = field_option(CampaignConfig, "seed"),
    campaign_seeds: Optional[str] = CampaignSeedsOpt,
    backend: BackendOpt = "threads",
    workers: WorkersOpt = None,
    ray_address: RayAddressOpt = None,
    quiet: QuietOpt = False,
):
    """The thesis end to end: evolve, test protocol and report, for one or both scenarios or a task file."""
    import time

    from baldwin.experiments.scales import reproduced_scenarios, scale_of

    seeds = _campaign_seeds(ctx, seed, campaign_seeds)
    chosen, names = scale_of(scale), reproduced_scenarios(scenario)
    for each in seeds:
        chosen.campaign(each).check()
    started = time.perf_counter()
    _check_out(out, seeds)
    with running_backend(backend, workers, ray_address) as runner:
        def run_one(directory: Path, each: int) -> list[Path]:
            return _reproduce_into(directory, chosen, names, each, runner, quiet)

        written = run_one(out, seeds[0]) if len(seeds) == 1 else _over_seeds(out, seeds, "reproduce", run_one)
    _note(f"{'report' if len(seeds) == 1 else 'over campaign seeds'}: {', '.join(map(str, written))} "
          f"({time.perf_counter() - started:.0f} s)")


study_app = typer.Typer(cls=Group, no_args_is_help=True, help="Studies made of many runs (resumable).")
app.add_typer(study_app, name="study")


@study_app.command("baldwin-effect", cls=Command)
def study_baldwin_effect(
    ctx: typer.Context,
    scenario: str = typer.Option(..., "--scenario", help="a, b, a shipped task's name or a scenario TOML file."),
    out: Path = typer.Option(..., "--out", help="Study directory: OUT/seed-N/ARM/ run directories; rerun to resume."),
    scale: choice(tuple(STUDY_SCALES)) = typer.Option("full", "--scale", metavar=shown(STUDY_SCALES),
                                                      help="full: 10 x 50 x 100 and 30 test seeds; quick: 5 x 20 x 40; tiny: 2 x 5 x 10, 5 test seeds."),
    arms: Optional[str] = typer.Option(None, "--arms", help=f"Only these arms, comma-separated, hybrid among them (default: all: {', '.join(ARM_NAMES)})."),
    seed: int = field_option(CampaignConfig, "seed"),
    campaign_seeds: Optional[str] = typer.Option(None, "--campaign-seeds", help="Instead of --seed, several campaign "
                                                 "seeds: a range (0-2) or a list (0,1,4); each seed's arms go to OUT/seed-N."),
    backend: BackendOpt = "threads",
    workers: WorkersOpt = None,
    ray_address: RayAddressOpt = None,
    quiet: QuietOpt = False,
):
    """Hybrid, innate, lamarckian and random-search arms, evolved and tested, and every generation's elites with learning on and off: tables, figures and a page."""
    from baldwin.analysis.baldwin_effect import write_outputs
    from baldwin.experiments.baldwin_effect import BaldwinStudy, chosen_arms, run_baldwin_study

    seeds = _campaign_seeds(ctx, seed, campaign_seeds)
    study = BaldwinStudy(scenario, scale, chosen_arms(arms), tuple(seeds))
    study.check()  # before a backend (a Ray cluster, say) starts or anything is written

    def display(each, arm, campaign):
        return CampaignDisplay(campaign.trials, campaign.generations, enabled=not quiet, label=f"seed {each} {arm}")

    with running_backend(backend, workers, ray_address) as runner:
        written = run_baldwin_study(out, study, runner, display=display, write=write_outputs,
                                    on_arm=lambda each, arm, s: _note(f"campaign seed {each}, {arm}: evolved and tested ({s:.0f} s)"))
    _note(f"study: {', '.join(str(p) for p in written[:1] + written[-1:])}")


@study_app.command("generalisation", cls=Command)
def study_generalisation(
    ctx: typer.Context,
    scenario: choice(("a", "b")) = typer.Option(..., "--scenario", metavar="[a|b]", help="The scenario."),
    out: Path = typer.Option(..., "--out", help="Study directory: one run directory per cell; rerun to resume."),
    scale: choice(tuple(STUDY_SCALES)) = typer.Option("full", "--scale", metavar=shown(STUDY_SCALES),
                                                      help="full: 10 x 50 x 100 and 30 test seeds; quick: 5 x 20 x 40; tiny: 2 x 5 x 10, 5 test seeds."),
    regimes: Optional[str] = typer.Option(None, "--regimes", help=f"Only these regimes, comma-separated (default: all: {', '.join(REGIME_NAMES)})."),
    seed: int = field_option(CampaignConfig, "seed"),
    campaign_seeds: Optional[str] = CampaignSeedsOpt,
    backend: BackendOpt = "threads",
    workers: WorkersOpt = None,
    ray_address: RayAddressOpt = None,
    quiet: QuietOpt = False,
):
    """Training regimes x {jitter, random} layouts, evolved and tested: one table (CSV, markdown) and one figure."""
    from baldwin.analysis.generalisation import write_outputs
    from baldwin.experiments.study import Study, base_cell, chosen_regimes, run_study

    seeds, names = _campaign_seeds(ctx, seed, campaign_seeds), chosen_regimes(regimes)
    for each in seeds:
        Study(scenario, scale, each).check()
    _check_out(out, seeds)

    def display(cell, campaign):
        return CampaignDisplay(campaign.trials, campaign.generations, enabled=not quiet, label=cell.name)

    with running_backend(backend, workers, ray_address) as runner:
        def run_one(directory: Path, each: int) -> list[Path]:
            return run_study(directory, Study(scenario, scale, each), runner, names, display=display, write=write_outputs,
                             on_cell=lambda cell, s: _note(f"{cell.name}: evolved and tested ({s:.0f} s)"))

        written = (run_one(out, seeds[0]) if len(seeds) == 1 else
                   _over_seeds(out, seeds, "study generalisation", run_one, base_cell))
    _note(f"{'study' if len(seeds) == 1 else 'over campaign seeds'}: {', '.join(str(p) for p in written)}")


@command()
def calibrate(
    scenario: ScenarioArg,
    out: Path = typer.Option(..., "--out", help="Study directory (Optuna SQLite study, calibration.json, best.toml); rerun to resume."),
    trials: int = field_option(Budget, "trials"),
    campaign_trials: int = field_option(Budget, "campaign_trials"),
    generations: int = field_option(Budget, "generations"),
    population: int = field_option(Budget, "population"),
    seed: int = field_option(Budget, "seed"),
    noise_repeats: int = field_option(Budget, "noise_repeats"),
    space: Optional[Path] = typer.Option(None, "--space", help="A TOML file replacing the built-in search space (docs/calibration.md)."),
    fix: Optional[list[str]] = typer.Option(None, "--fix", help="Pin a scenario key, key=value (repeatable); it is not searched."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary (calibration.json) as one JSON object."),
    quiet: QuietOpt = False,
):
    """Fit a scenario's open constants to the thesis's shared numbers: Tables 4.1 / 4.3, and 4.11 for A (Optuna, resumable)."""
    from baldwin.experiments.calibration import calibrate as run_calibration, render

    log = Console(stderr=True, soft_wrap=True)
    budget = Budget(trials=trials, campaign_trials=campaign_trials, generations=generations, population=population,
                    seed=seed, noise_repeats=noise_repeats)
    summary = run_calibration(scenario, out, budget, space, fix or [], on_event=None if quiet else log.print)
    if as_json:
        print(json.dumps(summary))
    else:
        render(summary, Console())


@command()
def replay(
    source: SourceArg,
    out: Path = typer.Option(Path("replay.html"), "--out", help="The HTML page to write."),
    seed: ReplaySeedOpt = 1000,
    trial: TrialOpt = 1,
    cohort: CohortOpt = "last",
    genome_seed: ReplayGenomeSeedOpt = 0,
):
    """One self-contained HTML page replaying a lifetime: arena, robot, cone, trail, timeline."""
    from baldwin.replay.page import write_page
    from baldwin.replay.source import trace_from

    _note(f"replay: {write_page(trace_from(source, seed, trial, cohort, genome_seed), out)}")


@command("plot-lifetime")
def plot_lifetime_command(
    source: SourceArg,
    out: Path = typer.Option(Path("lifetime.png"), "--out", help="The PNG to write."),
    seed: ReplaySeedOpt = 1000,
    trial: TrialOpt = 1,
    cohort: CohortOpt = "last",
    genome_seed: ReplayGenomeSeedOpt = 0,
):
    """A lifetime's battery, beta and delta over time, phases shaded, as a PNG."""
    from baldwin.replay.plot import plot_lifetime
    from baldwin.replay.source import trace_from

    _note(f"plot: {plot_lifetime(trace_from(source, seed, trial, cohort, genome_seed), out)}")


def _refuse_empty_values(args: list[str]) -> None:
    """An empty argument is never meant (`--out ""` would mean the current directory): refuse it."""
    for i, arg in enumerate(args):
        if arg == "" or (arg.startswith("--") and arg.endswith("=")):
            name = arg[:-1] if arg else (args[i - 1] if i and args[i - 1].startswith("-") else "an argument")
            raise BaldwinError(f"{name} is empty: give a value")


def _fail(message: str) -> None:
    """The one place a user-facing error leaves the program: one line on stderr, exit code 2, and
    no directory the refused command made left behind empty."""
    from baldwin.store.database import discard_unbegun
    from baldwin.store.files import remove_made_directories

    remove_made_directories(discard_unbegun)
    print(f"error: {' '.join(str(message).split())}", file=sys.stderr)
    sys.exit(2)


argos_app = typer.Typer(cls=Group, no_args_is_help=True,
                        help="The learners inside ARGoS3, the thesis's simulator (needs an ARGoS3 install; docs/argos.md).")
app.add_typer(argos_app, name="argos")
ArgosOpt = typer.Option(None, "--argos", help="ARGoS3 install prefix (default: ARGOS3_PREFIX, else the argos3 on PATH).")
OcclusionsOpt = typer.Option(None, "--occlusions/--no-occlusions", show_default=False,
                             help="Whether bodies block range-and-bearing messages in ARGoS3 (default: in B, not in A; docs/argos.md).")


@argos_app.command("run", cls=Command)
def argos_run(
    source: Path = typer.Argument(..., help="A genome (.json) or an evolved run directory (its elite)."),
    scenario: Optional[str] = typer.Option(None, "--scenario", help="Scenario: a, b or a TOML file (default: the genome's or the run's)."),
    seed: SimulationSeedOpt = 1000,
    trial: TrialOpt = 1,
    cohort: CohortOpt = "last",
    argos: Optional[Path] = ArgosOpt,
    occlusions: Optional[bool] = OcclusionsOpt,
    as_json: JsonOpt = False,
):
    """Run one lifetime in ARGoS3 and report it as `baldwin simulate` does."""
    from baldwin.argos.experiment import check_supported
    from baldwin.argos.install import build
    from baldwin.argos.lifetime import as_population, raw_lifetime
    from baldwin.config import load_scenario
    from baldwin.replay.source import chosen_source_genome
    from baldwin.simulate import check_seed

    check_seed(seed, "--seed")
    cfg, genome = chosen_source_genome(source, trial, cohort)
    if scenario is not None:
        chosen = load_scenario(scenario)
        if chosen.scenario != cfg.scenario:
            raise BaldwinError(f"--scenario {scenario} is Scenario {chosen.scenario.upper()}, but {source} holds a "
                               f"Scenario {cfg.scenario.upper()} genome")
        cfg = chosen
    check_supported(cfg)
    result = as_population(cfg, [raw_lifetime(build(argos), cfg, genome, seed, occlusions)]).lifetime(0)
    summary = {"scenario": cfg.scenario, "seed": seed, "genome": str(source), "simulator": "argos3", **result}
    if as_json:
        print(json.dumps(summary, allow_nan=False))
        return
    verdict = _verdict(result)
    screen.print(f"ARGoS3, Scenario {cfg.scenario}, seed {seed}: {verdict} after {result['ticks']:,} ticks; "
                 f"fitness {result['fitness']:.4f}, mean energy {result['mean_energy']:.3f} of capacity")


@argos_app.command("compare", cls=Command)
def argos_compare(
    run: RunArg,
    cohort: CohortOpt = "last",
    seeds: str = typer.Option(TEST_SEEDS, "--seeds", help="Simulation seeds: a range or a list."),
    argos: Optional[Path] = ArgosOpt,
    occlusions: Optional[bool] = OcclusionsOpt,
    workers: Optional[int] = typer.Option(None, "--workers", min=1, help="ARGoS3 processes at once (default: all cores)."),
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Every elite of the cohort on every seed in both simulators: the table side by side, the fitness tests, the first divergence."""
    from baldwin.argos.compare import compare
    from baldwin.argos.install import build
    from baldwin.experiments.protocol import parse_seeds

    seed_list = parse_seeds(seeds)
    built = build(argos)

    def progress(done: int, total: int) -> None:
        if not quiet and (done == total or done % max(1, total // 20) == 0):
            _note(f"ARGoS3 lifetimes: {done}/{total}")

    outcome = compare(run, cohort, seed_list, built, occlusions, workers, progress)
    _note(f"tables: {outcome['table']}, {Path(outcome['table']).with_suffix('.md')}")
    if as_json:
        print(json.dumps(outcome))
        return
    table = Table("", "baldwin", "ARGoS3", title=f"Scenario {outcome['scenario']}: {outcome['cohort']} elites on "
                                                 f"{len(seed_list)} seeds in both simulators")
    for key in ("survival", "fitness", "mean_energy"):
        table.add_row(key.replace("_", " "), f"{outcome['baldwin'][key]:.3f}", f"{outcome['argos'][key]:.3f}")
    screen.print(table)
    median = outcome["first_divergence_tick_median"]
    screen.print(f"fitness: Mann-Whitney p {outcome['fitness_mannwhitney_p']:.3g}, paired Wilcoxon p "
                 f"{outcome['fitness_wilcoxon_p']:.3g}; first divergence at tick "
                 f"{'(none)' if median is None else f'{median:.0f}'} (median), {outcome['identical_lifetimes']} lifetimes identical")


def main(args: Optional[list[str]] = None) -> None:
    """Entry point: user errors, OS faults and store faults print one line on stderr and exit with
    code 2, without a traceback."""
    from baldwin.store.files import forget_made_directories

    args = sys.argv[1:] if args is None else list(args)
    forget_made_directories()
    try:
        _refuse_empty_values(args)
        app(args=args, prog_name="baldwin", standalone_mode=False)
    except typer.Exit as stop:
        sys.exit(stop.exit_code)
    except typer.Abort:
        sys.exit(130)
    except NoArgsIsHelpError:  # `baldwin` alone: the help was shown
        sys.exit(0)
    except ClickException as err:
        _fail(err.format_message())
    except BaldwinError as err:
        _fail(str(err))
    except OSError as err:  # a fault no command anticipated (a closed pipe, say) is still one line
        _fail(str(os_problem("use", err.filename or "a file", err)))
