"""MkDocs hooks: the reference pages are generated from the code at build time, never typed again.

A page holding the marker `<!-- generated: cli -->` gets every `baldwin` command with its arguments
and options (from the typer app); `<!-- generated: scenario-keys -->` gets every scenario TOML key of
both world kinds with its type, default, shipped values, unit and docstring (from the config
records); `<!-- generated: store-schema -->` gets the SQLite schema of a run's store;
`<!-- generated: arenas -->` gets drawings of both shipped arenas, made by the environments'
renderer (`baldwin.envs.render`) while the site is built.
"""

from __future__ import annotations

import ast
import inspect
import types
import typing
from pathlib import Path

import typer
from typer._click.core import Context  # typer 0.29 carries its own click
from pydantic import BaseModel

from baldwin import config
from baldwin.config.ranges import NumberRange

MARKERS = {}


def _marker(name):
    def register(make):
        MARKERS[f"<!-- generated: {name} -->"] = make
        return make
    return register


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


@_marker("cli")
def cli_reference() -> str:
    from baldwin.cli.app import app

    group = typer.main.get_command(app)
    with Context(group, info_name="baldwin") as ctx:
        return "\n".join(_commands(group, ctx, "baldwin"))


def _commands(group, ctx, prefix: str) -> list[str]:
    """One section per command, descending into command groups (`baldwin study generalisation`)."""
    parts = []
    for name in group.list_commands(ctx):
        command, path = group.get_command(ctx, name), f"{prefix} {name}"
        if hasattr(command, "list_commands"):  # a group: its help, then each of its commands
            subcommands = ", ".join(f"`{path} {n}`" for n in command.list_commands(ctx))
            parts += [f"### `{path}`", "", _cell(command.help or ""), "", f"Its commands: {subcommands}.", ""]
            with Context(command, info_name=name, parent=ctx) as sub:
                parts += _commands(command, sub, path)
            continue
        usage = " ".join(command.collect_usage_pieces(ctx))
        parts += [f"### `{path}`", "", _cell(command.help or ""), "",
                  f"```text\n{path} {usage}\n```", "",
                  "| argument / option | takes | default | what it is |", "|---|---|---|---|"]
        for param in command.params:
            if param.name == "help":
                continue
            option = param.param_type_name == "option"
            flags = ", ".join(f"`{o}`" for o in param.opts + getattr(param, "secondary_opts", [])) if option \
                else f"`{param.name.upper()}`"
            parts.append(f"| {flags} | {_cli_takes(param)} | {_cli_default(param)} | {_cell(getattr(param, 'help', '') or '')} |")
        parts.append("")
    return parts


CLI_TYPES = {str: "text", int: "integer", float: "number", Path: "path", bool: "true / false"}


def _cli_type(annotation) -> str:
    if typing.get_origin(annotation) is typing.Literal:
        return "one of " + ", ".join(f"`{a}`" for a in typing.get_args(annotation))
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    if typing.get_origin(annotation) in (typing.Union, types.UnionType) and len(args) == 1:
        return _cli_type(args[0])  # Optional[X]: the default column says it may be unset
    if typing.get_origin(annotation) is list:
        return _cli_type(args[0]) + ", repeatable"
    return CLI_TYPES.get(annotation, _annotation(annotation))


def _cli_takes(param) -> str:
    if getattr(param, "is_flag", False):
        return "flag pair" if getattr(param, "secondary_opts", None) else "flag"
    return _cli_type(param.type_descriptor.annotation)


def _cli_default(param) -> str:
    """The default as `--help` would act on it: `0` is a default like any other."""
    if param.required:
        return "required"
    if getattr(param, "is_flag", False):
        if getattr(param, "secondary_opts", None):
            return "unset" if param.default is None else f"`{param.opts[0] if param.default else param.secondary_opts[0]}`"
        return "off" if not param.default else "on"
    if param.default is None or param.default == []:
        return "unset"
    return f"`{param.default}`"


def _docstrings(model: type) -> dict[str, str]:
    """Attribute docstrings (the string literal after a field) of a model and its bases."""
    found = {}
    for klass in reversed(model.__mro__):
        if not (isinstance(klass, type) and issubclass(klass, BaseModel)) or klass is BaseModel:
            continue
        try:
            body = ast.parse(inspect.getsource(klass)).body[0].body
        except (OSError, TypeError):
            continue
        for field, doc in zip(body, body[1:]):
            if (isinstance(field, ast.AnnAssign) and isinstance(field.target, ast.Name) and isinstance(doc, ast.Expr)
                    and isinstance(doc.value, ast.Constant) and isinstance(doc.value.value, str)):
                found[field.target.id] = " ".join(doc.value.value.split())
    return found


def _annotation(annotation) -> str:
    if typing.get_origin(annotation) is typing.Literal:
        return " \\| ".join(f'`"{a}"`' for a in typing.get_args(annotation))
    return _cell(getattr(annotation, "__name__", repr(annotation)).replace("typing.", ""))


def _takes(info) -> str:
    for meta in info.metadata:
        if isinstance(meta, NumberRange):
            return f"{'integer' if meta.kind == 'an integer' else 'number'} in {meta.span}"
    return _annotation(info.annotation)


def _model_of(annotation) -> type | None:
    """The config record an annotation holds: itself, or one inside dict[...], list[...], X | None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    return next((m for arg in typing.get_args(annotation) if (m := _model_of(arg)) is not None), None)


def _keys(model: type, prefix: str = ""):
    docs = _docstrings(model)
    for name, info in model.model_fields.items():
        sub = _model_of(info.annotation)
        if sub is not None:
            container = typing.get_origin(info.annotation)
            inner = f"{prefix}{name}" + (".NAME" if container is dict else "[]" if container is list else "")
            yield from _keys(sub, inner + ".")
        else:
            yield f"{prefix}{name}", _takes(info), docs.get(name, "")


@_marker("scenario-keys")
def scenario_keys() -> str:
    parts = []
    for title, model in (("Scenario A", config.ScenarioAConfig), ("Scenario B", config.ScenarioBConfig)):
        tables = sorted({key.split(".")[0] for key, _, _ in _keys(model) if "." in key})
        parts += [f"### {title} (`scenario = \"{model.model_fields['scenario'].annotation.__args__[0]}\"`)", "",
                  "Tables: " + ", ".join(f"`[{t}]`" for t in tables), "",
                  "| key | takes | what it is |", "|---|---|---|"]
        parts += [f"| `{key}` | {takes} | {_cell(doc)} |" for key, takes, doc in _keys(model)]
        parts.append("")
    return "\n".join(parts)


@_marker("store-schema")
def store_schema() -> str:
    from baldwin import store

    return "```sql\n" + ";\n".join(store.SCHEMA) + ";\n```"


ARENA_SEED = 1000
ARENA_PAGE = "explanation/architecture.md"


def arena_png(kind: str) -> bytes:
    """The start of lifetime ARENA_SEED in the shipped scenario `kind`, as the `rgb_array` renderer
    draws it (shown at twice its pixels)."""
    import io

    import matplotlib
    import numpy as np

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from baldwin.envs.colors_b import ColorsBEnv
    from baldwin.envs.foraging_a import ForagingAEnv

    env = {"a": ForagingAEnv, "b": ColorsBEnv}[kind](render_mode="rgb_array")
    env.reset(seed=ARENA_SEED)
    frame = np.kron(env.render(), np.ones((2, 2, 1), dtype=np.uint8))
    out = io.BytesIO()
    plt.imsave(out, frame, format="png")
    return out.getvalue()


@_marker("arenas")
def arenas() -> str:
    from baldwin.config import load_scenario

    a, b = load_scenario("a"), load_scenario("b")
    packs = {env: sum(env in p.envs for p in a.packs.layout) for env in a.envs}
    colours = sorted({bot.colour for bot in b.bots.layout})
    return "\n".join([
        f"![Scenario A's arena at the start of lifetime {ARENA_SEED}](arena-a.png){{ width=\"175\" }}"
        f"![Scenario B's arena at the start of lifetime {ARENA_SEED}](arena-b.png){{ width=\"240\" }}", "",
        f"Left, Scenario A: a {a.arena.width_m} m x {a.arena.length_m} m arena in {a.time.phases[0]}, whose "
        f"{packs[a.time.phases[0]]} battery packs are drawn (" + ", ".join(f"{n} in {e}" for e, n in packs.items())
        + f"), the robot (blue) and its {2 * a.sensor.cone_half_angle_deg:g}° sensor cone of "
        f"{a.sensor.range_m} m. Right, Scenario B: a {b.arena.width_m} m x {b.arena.length_m} m arena with "
        f"{len(b.bots.layout)} ColorBots ({', '.join(c.lower() for c in colours)}). Both are the start of "
        f"the lifetime of simulation seed {ARENA_SEED}, drawn by the environments' `rgb_array` renderer when "
        "this site was built.",
    ])


def on_files(files, config):
    """The arena drawings as files of the site, made by the renderer at build time."""
    from mkdocs.structure.files import File

    folder = ARENA_PAGE.rsplit("/", 1)[0]
    for kind in ("a", "b"):
        files.append(File.generated(config, f"{folder}/arena-{kind}.png", content=arena_png(kind)))
    return files


def on_page_markdown(markdown: str, **_) -> str:
    for marker, make in MARKERS.items():
        if marker in markdown:
            markdown = markdown.replace(marker, make())
    return markdown
