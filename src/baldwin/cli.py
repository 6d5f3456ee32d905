"""The `baldwin` command."""

from __future__ import annotations

import contextlib
import json
import sys
from pathlib import Path
from typing import Optional
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from baldwin.errors import BaldwinError, os_problem
from baldwin.protocol import TEST_SEEDS

try:  # typer vendors click from 0.2x on; older releases use click itself
    from typer._click.exceptions import ClickException, NoArgsIsHelpError
except ImportError:  # pragma: no cover
    from click.exceptions import ClickException, NoArgsIsHelpError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Evolutionary reinforcement learning in non-stationary robot worlds.",
)
out = Console()

SCENARIO_HELP = "Scenario: a, b, or a path to a scenario TOML file."
BACKEND_HELP = "threads (all cores, default), serial, or ray."
RAY_HELP = "With --backend ray: a cluster address (or 'auto'); default: RAY_ADDRESS, else a private local Ray."


def _note(message: str) -> None:
    """A one-line note on stderr, printed literally (a path is not rich markup) and never wrapped."""
    Console(stderr=True, highlight=False, soft_wrap=True).print(message, markup=False)


def _genome(layout, genome: str, genome_seed: int):
    from baldwin import rng
    from baldwin.simulate import check_seed

    if genome == "random":
        check_seed(genome_seed, "--genome-seed")
        return layout.random(rng.derive_key("genome", genome_seed), 1)[0]
    return layout.load(Path(genome))


@app.command()
def simulate(
    scenario: str = typer.Argument(..., help=SCENARIO_HELP),
    seed: int = typer.Option(1000, "--seed", help="Simulation seed (arena, start pose, action sampling), >= 0."),
    genome: str = typer.Option("random", "--genome", help="'random' or a genome JSON file."),
    genome_seed: int = typer.Option(0, "--genome-seed", help="Seed of the random genome, >= 0."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    trace: Optional[Path] = typer.Option(None, "--trace", help="Also record the lifetime, tick by tick, to this .npz file."),
):
    """Run one lifetime and report ticks survived, fitness, energy, actions and captures per phase."""
    from baldwin.config import load_scenario
    from baldwin.simulate import check_seed, layout_for, run_population

    check_seed(seed, "--seed")
    cfg = load_scenario(scenario)
    layout = layout_for(cfg)
    row = _genome(layout, genome, genome_seed)
    result = run_population(cfg, row[None, :], seed, parallel=False).lifetime(0)
    if trace is not None:
        from baldwin.replay.trace import record

        saved = record(cfg, row, seed).save(trace)
        _note(f"trace: {saved}")
    record = {"scenario": cfg.scenario, "seed": seed, "genome": genome}
    if genome == "random":
        record["genome_seed"] = genome_seed
    record.update(result)
    if as_json:
        print(json.dumps(record, allow_nan=False))
        return
    verdict = "survived" if result["survived"] else ("weights went non-finite" if result["non_finite"] else "battery ran out")
    out.print(f"Scenario {cfg.scenario}, seed {seed}: {verdict} after {result['ticks']:,} ticks; "
              f"fitness {result['fitness']:.4f}, mean energy {result['mean_energy']:.3f} of capacity")
    captures = result["captures"]
    if isinstance(captures, list):  # Scenario A: captures per phase
        captures = {"captures": captures}
    columns = {**result["actions"], **captures, "penalties": result["penalties"]}
    table = Table("phase", *columns)
    for i, phase in enumerate(result["phases"]):
        table.add_row(escape(f"{i + 1} {phase}"), *(str(v[i]) for v in columns.values()))
    out.print(table)
    if "score" in result:
        out.print(f"capture score S_total_norm {result['score']:+.3f}")


@app.command()
def baselines(
    scenario: str = typer.Argument(..., help=SCENARIO_HELP),
    seeds: str = typer.Option(TEST_SEEDS, "--seeds", help="Simulation seeds: a range or a list."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
):
    """Scripted strategies (baldwin.sim.scripted) on the seeds: survival, fitness, mean energy."""
    from baldwin.baselines import run_baselines
    from baldwin.config import load_scenario
    from baldwin.protocol import parse_seeds

    cfg = load_scenario(scenario)
    report = run_baselines(cfg, parse_seeds(seeds))
    if as_json:
        print(json.dumps(report))
        return
    table = Table("strategy", "survival", "fitness", "mean energy",
                  title=f"Scenario {cfg.scenario}: scripted strategies on {len(report['seeds'])} seeds")
    for name, row in report["policies"].items():
        table.add_row(name, f"{row['survival']:.0%}", f"{row['fitness']:.3f}", f"{row['mean_energy']:.3f}")
    out.print(table)
    for env, scores in report.get("environments", {}).items():
        shown = ", ".join(f"{name} {value:.3f}" for name, value in scores.items())
        out.print(f"{env} only: {shown}; phase-oracle plays {report['oracle'][env]} there")


@app.command()
def bench(
    scenario: str = typer.Option("a", "--scenario", help=SCENARIO_HELP),
    population: Optional[int] = typer.Option(None, "--population", min=2, help="Random genomes, one full lifetime each (default: 200 in A, 2,000 in B)."),
    reference_ticks: int = typer.Option(3000, "--reference-ticks", min=100, help="Length of each reference lifetime."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
):
    """Kernel throughput (robot-ticks/s) on all cores and one thread, and the reference, in one run."""
    from baldwin.bench import run_bench
    from baldwin.config import load_scenario

    cfg = load_scenario(scenario)
    with contextlib.nullcontext() if as_json else out.status("benchmarking: compile, all cores, one thread, reference..."):
        result = run_bench(cfg, population=population, reference_ticks=reference_ticks)
    if as_json:
        print(json.dumps(result.to_dict()))
        return
    table = Table("measure", "robot-ticks/s", "ratio", title=f"Scenario {cfg.scenario}: {result.population} random genomes")
    table.add_row(f"kernel, {result.threads} threads", f"{result.kernel_ticks_per_s:,.0f}", f"{result.speedup_vs_reference:,.0f}x reference")
    table.add_row("kernel, 1 thread", f"{result.kernel_1thread_ticks_per_s:,.0f}", f"{result.parallel_speedup:.2f}x from threads")
    table.add_row(f"reference ({reference_ticks} ticks each)", f"{result.reference_ticks_per_s:,.0f}", "1x")
    out.print(table)
    out.print(f"compile (excluded): {result.compile_s:.1f} s")


@app.command()
def evolve(
    scenario: str = typer.Argument(..., help=SCENARIO_HELP),
    out: Path = typer.Option(..., "--out", help="Run directory (SQLite store + generations.csv); rerun to resume."),
    trials: int = typer.Option(10, "--trials", help="Independent GA runs (thesis: 10)."),
    generations: int = typer.Option(50, "--generations", help="Generations per trial (thesis: 50)."),
    population: int = typer.Option(100, "--population", help="Individuals per generation (thesis: 100)."),
    seed: int = typer.Option(0, "--seed", help="Campaign seed; every other seed derives from it."),
    backend: str = typer.Option("threads", "--backend", help=BACKEND_HELP),
    workers: Optional[int] = typer.Option(None, "--workers", help="Threads for the threads backend (default: all cores)."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help=RAY_HELP),
    training: str = typer.Option("fixed", "--training", help="fixed: one training arena per trial; per-generation: a new one each generation."),
    training_seeds: int = typer.Option(1, "--training-seeds", help="Lifetimes per evaluation, fitness averaged."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress display."),
):
    """Evolve learners with the thesis's GA: independent trials, each a population over generations."""
    from baldwin.evolve.runners import open_backend
    from baldwin.config import load_scenario
    from baldwin.evolve.campaign import CampaignConfig, check_request, run_campaign
    from baldwin.evolve.ga import GAConfig

    cfg = load_scenario(scenario)
    campaign = CampaignConfig(trials=trials, generations=generations, seed=seed, training=training,
                              training_seeds=training_seeds)
    ga = GAConfig(population=population)
    check_request(cfg, campaign, ga)  # before a backend (a Ray cluster, say) starts
    runner = open_backend(backend, workers, ray_address)
    display = CampaignDisplay(trials, generations, enabled=not quiet)
    try:
        with display:
            store = run_campaign(cfg, campaign, ga, out, runner, display.update)
    finally:
        runner.close()
    store.close()
    if not quiet:
        _note(display.summary(out))


@app.command("export-genome")
def export_genome(
    directory: Path = typer.Argument(..., help="An evolved run directory."),
    out: Path = typer.Option(..., "--out", help="The genome JSON file to write."),
    trial: int = typer.Option(1, "--trial", help="Trial, from 1."),
    generation: Optional[int] = typer.Option(None, "--generation", help="Generation, from 1 (default: the last)."),
    rank: int = typer.Option(1, "--rank", help="1 for the generation's best individual, 2 for the next, ..."),
):
    """Write one stored individual as genome JSON, for `simulate --genome` and `replay`."""
    from baldwin.evolve.campaign import load_run
    from baldwin.evolve.ga import ranking
    from baldwin.files import write_atomically

    run = load_run(directory)
    with run.store:
        generation = run.campaign.generations if generation is None else generation
        for name, value, top in (("--trial", trial, run.campaign.trials), ("--generation", generation, run.campaign.generations),
                                 ("--rank", rank, run.ga.population)):
            if not 1 <= value <= top:
                raise BaldwinError(f"{name} must be in [1, {top}] for {directory}, got {value}")
        genomes, result = run.generation(trial - 1, generation - 1)
    index = ranking(result.fitness)[rank - 1]
    genome = run.layout.check(genomes[index], f"{directory}: stored genome (a corrupt store?)")
    write_atomically(out, run.layout.to_json(genome))
    _note(f"{out}: trial {trial}, generation {generation}, rank {rank} (training fitness {result.fitness[index]:.4f})")


@app.command("test")
def test_command(
    directory: Path = typer.Argument(..., help="An evolved run directory."),
    seeds: str = typer.Option(TEST_SEEDS, "--seeds", help="Test seeds never used in training: a range or a list."),
    backend: str = typer.Option("threads", "--backend", help=BACKEND_HELP),
    workers: Optional[int] = typer.Option(None, "--workers", help="Threads for the threads backend."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help=RAY_HELP),
):
    """Test protocol (4.2.1): every trial's first- and last-generation elite on unseen seeds -> DIR/tests.csv."""
    from baldwin.evolve.runners import open_backend
    from baldwin.protocol import parse_seeds, run_tests

    chosen = parse_seeds(seeds)
    runner = open_backend(backend, workers, ray_address)
    try:
        run = run_tests(directory, chosen, runner)
        run.store.close()
    finally:
        runner.close()
    _note(f"{directory}: {2 * run.campaign.trials * len(chosen)} test lifetimes in tests.csv")


@app.command()
def report(directory: Path = typer.Argument(..., help="A run directory, or a directory of them (as reproduce writes).")):
    """Tables, figures and an HTML report of evolved and tested runs -> DIR/report/index.html."""
    from baldwin.analysis.report import write_report

    _note(f"report: {write_report(directory)}")


SCALES = {  # trials, generations, population; both scales test on TEST_SEEDS
    "full": (10, 50, 100),
    "quick": (5, 20, 40),
}


@app.command()
def reproduce(
    out: Path = typer.Option(Path("reproduction"), "--out", help="Directory of the reproduction (resumable)."),
    scale: str = typer.Option("full", "--scale", help="full: the thesis's 10 x 50 x 100 and 30 test seeds; quick: 5 x 20 x 40."),
    scenario: str = typer.Option("both", "--scenario", help="a, b or both."),
    seed: int = typer.Option(0, "--seed", help="Campaign seed."),
    backend: str = typer.Option("threads", "--backend", help=BACKEND_HELP),
    workers: Optional[int] = typer.Option(None, "--workers", help="Threads for the threads backend."),
    ray_address: Optional[str] = typer.Option(None, "--ray-address", help=RAY_HELP),
    quiet: bool = typer.Option(False, "--quiet", help="No progress display."),
):
    """The thesis end to end: evolve, test protocol and report, for one or both scenarios."""
    import time

    from baldwin.analysis.report import write_report
    from baldwin.evolve.runners import open_backend
    from baldwin.config import load_scenario
    from baldwin.evolve.campaign import CampaignConfig, run_campaign
    from baldwin.evolve.ga import GAConfig
    from baldwin.files import make_directory
    from baldwin.lock import RunLock
    from baldwin.protocol import parse_seeds, run_tests

    if scale not in SCALES:
        raise BaldwinError(f"--scale must be one of {', '.join(SCALES)}, got {scale!r}")
    if scenario not in ("a", "b", "both"):
        raise BaldwinError(f"--scenario must be a, b or both, got {scenario!r}")
    trials, generations, population = SCALES[scale]
    campaign = CampaignConfig(trials=trials, generations=generations, seed=seed)
    campaign.check()
    started = time.perf_counter()
    if out.exists() and not out.is_dir():
        raise BaldwinError(f"{out} is a file, not a directory: choose another --out")
    runner = open_backend(backend, workers, ray_address)
    lock = None
    try:
        lock = RunLock(make_directory(out), "reproduce").acquire()
        for name in ("a", "b") if scenario == "both" else (scenario,):
            display = CampaignDisplay(trials, generations, enabled=not quiet, label=f"scenario {name}")
            with display:
                run_campaign(load_scenario(name), campaign, GAConfig(population=population), out / name, runner,
                             display.update).close()
            run_tests(out / name, parse_seeds(TEST_SEEDS), runner).store.close()
            _note(f"scenario {name}: evolved and tested in {out / name}")
        index = write_report(out)
    finally:
        runner.close()
        if lock is not None:
            lock.release()
    _note(f"report: {index} ({time.perf_counter() - started:.0f} s)")


@app.command()
def calibrate(
    scenario: str = typer.Argument(..., help=SCENARIO_HELP),
    out: Path = typer.Option(..., "--out", help="Study directory (Optuna SQLite study, calibration.json, best.toml); rerun to resume."),
    trials: int = typer.Option(40, "--trials", help="Settings to evaluate in all, counting those the study already holds."),
    campaign_trials: int = typer.Option(3, "--campaign-trials", help="GA trials of each evaluation's campaign."),
    generations: int = typer.Option(50, "--generations", help="Generations per GA trial (the last stands for the thesis's 50)."),
    population: int = typer.Option(100, "--population", help="Individuals per generation."),
    seed: int = typer.Option(0, "--seed", help="Seeds the sampler, the campaigns and the checks."),
    noise_repeats: int = typer.Option(3, "--noise-repeats", help="Extra campaign seeds for the best and the shipped setting."),
    space: Optional[Path] = typer.Option(None, "--space", help="A TOML file replacing the built-in search space (docs/calibration.md)."),
    fix: Optional[list[str]] = typer.Option(None, "--fix", help="Pin a scenario key, key=value (repeatable); it is not searched."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary (calibration.json) as one JSON object."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress lines."),
):
    """Fit a scenario's open constants to the thesis's eight shared numbers (Optuna, resumable)."""
    from baldwin.calibration import Budget, calibrate as run_calibration, render

    log = Console(stderr=True, soft_wrap=True)
    budget = Budget(trials=trials, campaign_trials=campaign_trials, generations=generations, population=population,
                    seed=seed, noise_repeats=noise_repeats)
    summary = run_calibration(scenario, out, budget, space, fix or [], on_event=None if quiet else log.print)
    if as_json:
        print(json.dumps(summary))
    else:
        render(summary, Console())


def _trace_from(source: Path, seed: int, trial: int, cohort: str, genome_seed: int):
    """A trace from a .npz trace, a genome .json, a scenario id, or a run directory's elite."""
    from baldwin.config import load_scenario
    from baldwin.genome import LAYOUTS, load_genome
    from baldwin.replay.trace import Trace, record

    text = str(source)
    if not source.exists() and Path(text + ".npz").is_file():  # numpy added the suffix on save
        source, text = Path(text + ".npz"), text + ".npz"
    if text.endswith(".npz") or (source.is_file() and source.suffix not in (".json", ".toml")):
        return Trace.load(source)
    if text.endswith(".json"):
        scenario_id, genome = load_genome(source)
        return record(load_scenario(scenario_id), genome, seed)
    if text in ("a", "b") or text.endswith(".toml"):
        cfg = load_scenario(text)
        return record(cfg, _genome(LAYOUTS[cfg.scenario], "random", genome_seed), seed)
    from baldwin.evolve.campaign import load_run
    from baldwin.protocol import COHORTS, elite

    run = load_run(source)
    with run.store:
        if not 1 <= trial <= run.campaign.trials:
            raise BaldwinError(f"--trial must be in [1, {run.campaign.trials}] for {source}, got {trial}")
        if cohort not in COHORTS:
            raise BaldwinError(f"--cohort must be first or last, got {cohort!r}")
        _, genome = elite(run, trial - 1, cohort)
    return record(run.scenario, genome, seed)


SOURCE_HELP = "A trace (.npz), a genome (.json), a scenario (a, b, .toml: a random genome) or an evolved run directory."


@app.command()
def replay(
    source: Path = typer.Argument(..., help=SOURCE_HELP),
    out: Path = typer.Option(Path("replay.html"), "--out", help="The HTML page to write."),
    seed: int = typer.Option(1000, "--seed", help="Simulation seed (ignored for a trace)."),
    trial: int = typer.Option(1, "--trial", help="With a run directory: the trial (from 1)."),
    cohort: str = typer.Option("last", "--cohort", help="With a run directory: the elite of the first or the last generation."),
    genome_seed: int = typer.Option(0, "--genome-seed", help="With a scenario: the random genome's seed."),
):
    """One self-contained HTML page replaying a lifetime: arena, robot, cone, trail, timeline."""
    from baldwin.replay.page import write_page

    _note(f"replay: {write_page(_trace_from(source, seed, trial, cohort, genome_seed), out)}")


@app.command("plot-lifetime")
def plot_lifetime_command(
    source: Path = typer.Argument(..., help=SOURCE_HELP),
    out: Path = typer.Option(Path("lifetime.png"), "--out", help="The PNG to write."),
    seed: int = typer.Option(1000, "--seed", help="Simulation seed (ignored for a trace)."),
    trial: int = typer.Option(1, "--trial", help="With a run directory: the trial (from 1)."),
    cohort: str = typer.Option("last", "--cohort", help="With a run directory: first or last."),
    genome_seed: int = typer.Option(0, "--genome-seed", help="With a scenario: the random genome's seed."),
):
    """A lifetime's battery, beta and delta over time, phases shaded, as a PNG."""
    from baldwin.replay.plot import plot_lifetime

    _note(f"plot: {plot_lifetime(_trace_from(source, seed, trial, cohort, genome_seed), out)}")


class CampaignDisplay:
    """A rich progress bar over all generations of all trials, with the latest statistics. It appears
    with the first generation, so a refused run prints nothing but its error."""

    def __init__(self, trials: int, generations: int, enabled: bool = True, label: str = "evolving"):
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        self.total = trials * generations
        self.enabled = enabled
        self.kernel_s = self.wall_s = 0.0
        self.robot_ticks = 0
        self.progress = Progress(
            TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
            TextColumn("{task.fields[stats]}"), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            console=Console(stderr=True), disable=not enabled,
        )
        self.label = label
        self.task = self.progress.add_task(label, total=self.total, stats="")
        self.started = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return self.progress.__exit__(*exc) if self.started else None

    def update(self, report) -> None:
        if not self.started:
            self.progress.__enter__()
            self.started = True
        self.kernel_s += report.kernel_s
        self.wall_s += report.wall_s
        self.robot_ticks += report.robot_ticks
        rate = report.robot_ticks / max(report.kernel_s, 1e-9)
        stats = (f"best {report.max_fitness:.3f} mean {report.mean_fitness:.3f} "
                 f"success {report.success_rate:.0%} {rate / 1e6:.1f} M ticks/s")
        self.progress.update(self.task, advance=1, stats=stats,
                             description=f"{self.label}: trial {report.trial + 1} gen {report.generation + 1}")

    def summary(self, out: Path) -> str:
        if self.wall_s == 0:
            return f"{out}: nothing left to evolve (complete)"
        overhead = self.wall_s - self.kernel_s
        return (f"{out}: {self.robot_ticks:,} robot-ticks in {self.wall_s:.1f} s of generations "
                f"({self.robot_ticks / self.wall_s / 1e6:.1f} M ticks/s); evaluation {self.kernel_s:.1f} s, "
                f"GA + store {overhead:.2f} s ({overhead / self.wall_s:.1%}); generations.csv written")


def _refuse_empty_values(args: list[str]) -> None:
    """An empty argument is never meant (`--out ""` would mean the current directory): refuse it."""
    for i, arg in enumerate(args):
        if arg == "" or (arg.startswith("--") and arg.endswith("=")):
            name = arg[:-1] if arg else (args[i - 1] if i and args[i - 1].startswith("-") else "an argument")
            raise BaldwinError(f"{name} is empty: give a value")


def _fail(message: str) -> None:
    """The one place a user-facing error leaves the program: one line on stderr, exit code 2."""
    print(f"error: {' '.join(str(message).split())}", file=sys.stderr)
    sys.exit(2)


def main(args: Optional[list[str]] = None) -> None:
    """Entry point: user errors, OS faults and store faults print one line on stderr and exit with
    code 2, without a traceback."""
    args = sys.argv[1:] if args is None else list(args)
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
