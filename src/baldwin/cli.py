"""The `baldwin` command."""

from __future__ import annotations

import contextlib
import json
import sys
from pathlib import Path
from typing import Optional
import typer
from rich.console import Console
from rich.table import Table

from baldwin.errors import BaldwinError

try:  # typer vendors click from 0.2x on; older releases use click itself
    from typer._click.exceptions import ClickException
except ImportError:  # pragma: no cover
    from click.exceptions import ClickException

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Evolutionary reinforcement learning in non-stationary robot worlds.",
)
out = Console()

SCENARIO_HELP = "Scenario: a, b, or a path to a scenario TOML file."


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
):
    """Run one lifetime and report ticks survived, fitness, energy, actions and captures per phase."""
    from baldwin.config import load_scenario
    from baldwin.simulate import check_seed, layout_for, run_population

    check_seed(seed, "--seed")
    cfg = load_scenario(scenario)
    layout = layout_for(cfg)
    row = _genome(layout, genome, genome_seed)
    result = run_population(cfg, row[None, :], seed, parallel=False).lifetime(0)
    record = {"scenario": cfg.scenario, "seed": seed, "genome": genome}
    if genome == "random":
        record["genome_seed"] = genome_seed
    record.update(result)
    if as_json:
        print(json.dumps(record))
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
        table.add_row(f"{i + 1} {phase}", *(str(v[i]) for v in columns.values()))
    out.print(table)
    if "score" in result:
        out.print(f"capture score S_total_norm {result['score']:+.3f}")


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


def main() -> None:
    """Entry point: user errors print one line on stderr and exit with code 2, without a traceback."""
    try:
        app(standalone_mode=False)
    except typer.Exit as stop:
        sys.exit(stop.exit_code)
    except typer.Abort:
        sys.exit(130)
    except ClickException as err:
        print(f"error: {err.format_message()}", file=sys.stderr)
        sys.exit(2)
    except BaldwinError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
