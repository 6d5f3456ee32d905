"""The command line's parts that several commands share: options declared once, help taken from the
config records' field docstrings, choices shown as [a|b], flags shown without a value type."""

from __future__ import annotations

import ast
import contextlib
import functools
import inspect
import textwrap
from pathlib import Path
from typing import Annotated, Literal, Optional

import typer
from rich.markup import escape
from typer.core import TyperCommand, TyperGroup

from baldwin.backends import BACKENDS
from baldwin.experiments.protocol import COHORTS


class _FlagsShowNoType:
    """Help lists a flag (`--quiet`, `--help`) without a value type: it takes no value."""

    def get_params(self, ctx):
        params = super().get_params(ctx)
        for param in params:
            if getattr(param, "is_flag", False) and param.metavar is None:
                param.metavar = ""
        return params


class Group(_FlagsShowNoType, TyperGroup):
    pass


class Command(_FlagsShowNoType, TyperCommand):
    pass


@functools.cache
def _field_docstrings(record: type) -> dict[str, str]:
    body = ast.parse(textwrap.dedent(inspect.getsource(record))).body[0].body
    return {node.target.id: " ".join(doc.value.value.split()) for node, doc in zip(body, body[1:])
            if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name)
            and isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant) and isinstance(doc.value.value, str)}


def help_of(record: type, field: str) -> str:
    """The docstring of a config record's field, on one line: the help of the option that sets it."""
    return _field_docstrings(record)[field]


def field_option(record: type, field: str, flag: str | None = None, **extra):
    """An option setting `record.field`: its default and its help are the record's."""
    return typer.Option(getattr(record, field), flag or "--" + field.replace("_", "-"),
                        help=escape(help_of(record, field)), **extra)


def choice(values: tuple[str, ...]):
    """An option type taking one of `values`, shown as [a|b|c] in the help."""
    return Literal[values]


def shown(values) -> str:
    return "[" + "|".join(values) + "]"


ScenarioArg = Annotated[str, typer.Argument(help="Scenario: a shipped one by name (a, b, a_irregular, b_return, ...) or a path to a scenario TOML file.")]
RunArg = Annotated[Path, typer.Argument(help="An evolved run directory.")]
SourceArg = Annotated[Path, typer.Argument(
    help="A trace (.npz), a genome (.json), a scenario (a, b, a shipped task such as a_irregular, or a .toml path: "
         "a random genome) or an evolved run directory (a run directory named like a task is the run).")]
BackendOpt = Annotated[choice(BACKENDS), typer.Option(
    "--backend", metavar=shown(BACKENDS), help="Where lifetimes run: all cores, one thread, or a Ray cluster.")]
WorkersOpt = Annotated[Optional[int], typer.Option("--workers", help="Threads for the threads backend (default: all cores).")]
RayAddressOpt = Annotated[Optional[str], typer.Option(
    "--ray-address", help="With --backend ray: a cluster address (or 'auto'); default: RAY_ADDRESS, else a private local Ray.")]
QuietOpt = Annotated[bool, typer.Option("--quiet", help="No progress display.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object.")]
SimulationSeedOpt = Annotated[int, typer.Option("--seed", help="Simulation seed (arena, start pose, action sampling), >= 0.")]
GenomeSeedOpt = Annotated[int, typer.Option("--genome-seed", help="Seed of the random genome, >= 0.")]
ReplaySeedOpt = Annotated[int, typer.Option("--seed", help="Simulation seed (ignored for a trace).")]
ReplayGenomeSeedOpt = Annotated[int, typer.Option("--genome-seed", help="With a scenario: the random genome's seed.")]
TrialOpt = Annotated[int, typer.Option("--trial", help="With a run directory: the trial (from 1).")]
CohortOpt = Annotated[choice(COHORTS), typer.Option(
    "--cohort", metavar=shown(COHORTS), help="With a run directory: the elite of the first or the last generation.")]


@contextlib.contextmanager
def running_backend(name: str, workers: int | None, ray_address: str | None):
    """The chosen backend, closed at the end (a private Ray cluster shuts down)."""
    from baldwin.evolve.runners import open_backend

    runner = open_backend(name, workers, ray_address)
    try:
        yield runner
    finally:
        runner.close()
