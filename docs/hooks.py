"""MkDocs hooks: the reference pages are generated from the code at build time, never typed again.

A page holding the marker `<!-- generated: cli -->` gets every `baldwin` command with its arguments
and options (from the typer app); `<!-- generated: scenario-keys -->` gets every scenario TOML key of
both world kinds with its type, default, shipped values, unit and docstring (from the config
records); `<!-- generated: store-schema -->` gets the SQLite schema of a run's store;
`<!-- generated: gene-blocks -->` gets every gene block with its thesis range, mutation scale and
domain (from the genome layout); `<!-- generated: arenas -->` gets drawings of both shipped arenas, made by the environments'
renderer (`baldwin.envs.render`) while the site is built. The site carries Mermaid itself
(MERMAID), so the diagrams render offline; a broken link anchor fails a strict build, `-q` or not
(`on_post_build`).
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
        usage = " ".join(group.collect_usage_pieces(ctx))
        options = ["### `baldwin`", "", "The options of the program itself, given before any command.", "",
                   f"```text\nbaldwin {usage}\n```", "", *_parameters(group)]
        return "\n".join(options + _commands(group, ctx, "baldwin"))


def _parameters(command) -> list[str]:
    """The table of a command's arguments and options (without `--help`)."""
    rows = ["| argument / option | takes | default | what it is |", "|---|---|---|---|"]
    for param in command.params:
        if param.name == "help":
            continue
        option = param.param_type_name == "option"
        flags = ", ".join(f"`{o}`" for o in param.opts + getattr(param, "secondary_opts", [])) if option \
            else f"`{param.name.upper()}`"
        rows.append(f"| {flags} | {_cli_takes(param)} | {_cli_default(param)} | {_cell(getattr(param, 'help', '') or '')} |")
    return rows + [""]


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
                  f"```text\n{path} {usage}\n```", "", *_parameters(command)]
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


def _type_text(annotation, metadata=()) -> str:
    """A key's type in words: 'integer in [1, 8]', 'a name or a list of names', 'true / false'."""
    for meta in metadata:
        if isinstance(meta, NumberRange):
            return f"{'integer' if meta.kind == 'an integer' else 'number'} in {meta.span}"
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Annotated:
        return _type_text(args[0], [*args[1:], *metadata])
    if origin is typing.Literal:
        return "one of " + ", ".join(f'`"{a}"`' for a in args)
    if origin in (typing.Union, types.UnionType):
        present = [a for a in args if a is not type(None)]
        text = " or ".join(_type_text(a) for a in present)
        return text + (" (may be absent)" if len(present) < len(args) else "")
    if origin is list:
        return f"list of {_plural(_type_text(args[0]))}" if args else "list"
    return {str: "name", int: "integer", float: "number", bool: "true / false"}.get(annotation, _annotation(annotation))


def _plural(text: str) -> str:
    return {"name": "names", "integer": "integers", "number": "numbers"}.get(text, text)


def _takes(info) -> str:
    return _type_text(info.annotation, info.metadata)


def _model_of(annotation) -> type | None:
    """The config record an annotation holds: itself, or one inside dict[...], list[...], X | None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    return next((m for arg in typing.get_args(annotation) if (m := _model_of(arg)) is not None), None)


def _fields(model: type, prefix: str = "", default=None, optional: str | None = None):
    """(key, field info, docstring, default text) of every leaf key; `default` is the value the
    enclosing section takes when a file leaves it out, `optional` the table that may be absent."""
    docs = _docstrings(model)
    for name, info in model.model_fields.items():
        sub = _model_of(info.annotation)
        own = None if info.is_required() else info.get_default(call_default_factory=True)
        if sub is not None:
            container = typing.get_origin(info.annotation)
            inner = f"{prefix}{name}" + (".NAME" if container is dict else "[]" if container is list else "")
            table = optional  # the innermost table a file may leave out
            if not info.is_required() and own is None:
                table = f"[{prefix}{name}]"
            section_default = getattr(default, name, None) if default is not None else own
            if container in (dict, list):
                section_default = None
            yield from _fields(sub, inner + ".", section_default if isinstance(section_default, BaseModel) else None, table)
        else:
            if default is not None and name in type(default).model_fields:
                text = _value(getattr(default, name))
            elif not info.is_required():
                text = _value(own) if own is not None else "absent"
            else:
                text = "required"
            if text == "required" and "[]" in prefix:
                text = "required in each entry"
            elif text == "required" and optional is not None:
                text = f"required in {optional}"
            yield f"{prefix}{name}", info, docs.get(name, ""), text


def _value(value) -> str:
    if isinstance(value, BaseModel):
        value = value.model_dump(mode="json")
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, (list, tuple)):
        return "`[" + ", ".join(_value(v).strip("`") for v in value) + "]`"
    return f"`{value}`"


def _shipped(record, key: str) -> str:
    """The value a shipped scenario's record holds at `key` (`envs.NAME.` per environment,
    `layout[].` over the entries; a value the file leaves at its default is that default)."""
    head, _, rest = key.partition(".")
    if head.endswith("[]"):
        entries = getattr(record, head[:-2], None) if record is not None else None
        if not entries:
            return "none"
        values = [_shipped(entry, rest) for entry in entries]
        distinct = list(dict.fromkeys(values))
        if len(distinct) <= 3:
            return ", ".join(f"{v} ×{values.count(v)}" if values.count(v) > 1 else v for v in distinct)
        numbers = sorted(float(v.strip("`")) for v in values)
        return f"`{numbers[0]:g}` to `{numbers[-1]:g}` ({len(values)} entries)"
    if head == "NAME":
        if not record:
            return "none"
        values = {name: _shipped(table, rest) for name, table in record.items()}
        if len(set(values.values())) == 1 and len(values) > 1:
            return f"{next(iter(values.values()))} in every environment"
        return "; ".join(f"{name}: {value}" for name, value in values.items())
    value = getattr(record, head, None)
    if value is None:
        return "absent"
    return _shipped(value, rest) if rest else _value(value)


UNITS = (("_cm_s_per_rad", "cm/s per rad"), ("_cm_s", "cm/s"), ("_deg_s", "°/s"), ("_deg", "°"),
         ("_per_m", "units/m"), ("substeps_per_tick", "iterations/tick"), ("ticks_per_second", "ticks/s"),
         ("_per_tick", "units/tick"), ("_m", "m"), ("_ticks", "ticks"), ("_tick", "tick"), ("_units", "units"),
         ("_fraction", "fraction"), ("_probability", "probability"))


def _unit(key: str, takes: str) -> str:
    """The unit a key's name carries (every scenario value does); 'units' are battery energy units."""
    name = key.rsplit(".", 1)[-1]
    for suffix, unit in UNITS:
        if name.endswith(suffix):
            return unit
    if takes.startswith(("integer", "number")):
        return "count" if takes.startswith("integer") else "dimensionless"
    return "—"


@_marker("scenario-keys")
def scenario_keys() -> str:
    from baldwin.config import load_scenario

    shipped = {kind: load_scenario(kind) for kind in ("a", "b")}
    rows = {}
    for kind, model in (("a", config.ScenarioAConfig), ("b", config.ScenarioBConfig)):
        for key, info, doc, default in _fields(model):
            rows.setdefault(kind, {})[key] = (_takes(info), default, doc)
    both = [k for k in rows["a"] if k in rows["b"] and rows["a"][k] == rows["b"][k]]
    def absent_table(kind: str, key: str) -> str | None:
        """The outermost table of `key` the shipped file leaves out, if any."""
        parts = key.split(".")
        for n in range(1, len(parts)):
            prefix = ".".join(parts[:n])
            if "[]" not in prefix and "NAME" not in prefix and _shipped(shipped[kind], prefix) == "absent":
                return prefix
        return None

    optional = {kind: {k: t for k in rows[kind] if (t := absent_table(kind, k))} for kind in rows}
    both.sort(key=lambda k: k in optional["a"])  # the thesis's sections first, the optional ones after
    parts = []
    for title, kinds, keys in (("Keys of both world kinds", ("a", "b"), both),
                               ("Scenario A only (`scenario = \"a\"`)", ("a",), [k for k in rows["a"] if k not in both]),
                               ("Scenario B only (`scenario = \"b\"`)", ("b",), [k for k in rows["b"] if k not in both])):
        header = " | ".join(f"in {k}.toml" for k in kinds)
        parts += [f"### {title}", "", f"| key | type | default | {header} | unit | what it is |",
                  "|---|---|---|" + "---|" * len(kinds) + "---|---|"]
        for key in keys:
            takes, default, doc = rows[kinds[0]][key]
            values = " | ".join(_cell(_shipped(shipped[k], key)) if key not in optional[k]
                                else f"no `[{optional[k][key]}]`" for k in kinds)
            parts.append(f"| `{key}` | {_cell(takes)} | {_cell(default)} | {values} | {_unit(key, takes)} | {_cell(doc)} |")
        parts.append("")
    return "\n".join(parts)


@_marker("gene-blocks")
def gene_blocks() -> str:
    from baldwin.config.genome import LAYOUT_A, LAYOUT_B

    rows = ["| block (`[evolution.genes.NAME]`) | genes in A / B | low | high | mutation_scale | domain | what it is |",
            "|---|---|---|---|---|---|---|"]
    for a, b in zip(LAYOUT_A.blocks, LAYOUT_B.blocks):
        kind = "integer, " if a.integer else ""
        rows.append(f"| `{a.name}` | {a.size} / {b.size} | `{a.low:g}` | `{a.high:g}` | `{a.mutation_scale:g}` | "
                    f"{kind}[{a.domain[0]:g}, {a.domain[1]:g}] | {_cell(a.doc)} |")
    return "\n".join(rows)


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


MERMAID = "11.17.2"
"""The Mermaid release the site carries: the major version Material would fetch from a CDN."""
MERMAID_SHA256 = "6ad2f42c3fc26bbf9e45cbb6d11898972573ea52b33a5f4ff51952899f950ffd"
MERMAID_URL = f"https://registry.npmjs.org/mermaid/-/mermaid-{MERMAID}.tgz"
MERMAID_JS = "assets/javascripts/mermaid.min.js"
"""Where the site carries it; `extra_javascript` in mkdocs.yml loads it on every page. Material
fetches Mermaid from a CDN only while no global `mermaid` is defined, so diagrams render offline."""


def mermaid_files() -> dict[str, bytes]:
    """Mermaid's browser bundle and its licence, from the npm registry's tarball of release MERMAID,
    checked against MERMAID_SHA256 and kept in the user's cache (`~/.cache/baldwin/mermaid/`, or under
    XDG_CACHE_HOME), so only the first build needs the network."""
    import hashlib
    import io
    import os
    import tarfile
    import urllib.request

    from mkdocs.exceptions import PluginError

    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "baldwin" / "mermaid"
    tarball = cache / f"mermaid-{MERMAID}.tgz"
    data = tarball.read_bytes() if tarball.exists() else None
    if data is None or hashlib.sha256(data).hexdigest() != MERMAID_SHA256:
        try:
            with urllib.request.urlopen(MERMAID_URL, timeout=120) as response:
                data = response.read()
        except OSError as err:
            raise PluginError(f"cannot fetch Mermaid {MERMAID} from {MERMAID_URL} ({err}): build once with "
                              f"network, or put that file at {tarball}") from None
        if hashlib.sha256(data).hexdigest() != MERMAID_SHA256:
            raise PluginError(f"{MERMAID_URL} is not the Mermaid {MERMAID} release the docs pin "
                              f"(sha256 {hashlib.sha256(data).hexdigest()}, expected {MERMAID_SHA256})")
        cache.mkdir(parents=True, exist_ok=True)
        partial = tarball.with_suffix(".partial")
        partial.write_bytes(data)
        partial.replace(tarball)
    with tarfile.open(fileobj=io.BytesIO(data)) as archive:
        return {MERMAID_JS: archive.extractfile("package/dist/mermaid.min.js").read(),
                MERMAID_JS.replace(".min.js", ".LICENSE.txt"): archive.extractfile("package/LICENSE").read()}


def on_files(files, config):
    """The arena drawings, made by the renderer at build time, and Mermaid, as files of the site."""
    from mkdocs.structure.files import File

    folder = ARENA_PAGE.rsplit("/", 1)[0]
    for kind in ("a", "b"):
        files.append(File.generated(config, f"{folder}/arena-{kind}.png", content=arena_png(kind)))
    if MERMAID_JS in config.extra_javascript:
        for path, content in mermaid_files().items():
            files.append(File.generated(config, path, content=content))
    return files


def on_page_markdown(markdown: str, **_) -> str:
    for marker, make in MARKERS.items():
        if marker in markdown:
            markdown = markdown.replace(marker, make())
    return markdown


_BUILT = {}


def on_env(env, config, files):
    _BUILT["files"] = files
    return env


def on_post_build(config):
    """A broken link anchor fails a strict build also under `-q`: quiet mode drops mkdocs's warnings
    before strict mode counts them, so then the anchors (`validation: links: anchors: warn`) are
    checked again and a broken one is logged as an error."""
    import logging

    level, files = config.validation.links.anchors, _BUILT.pop("files", None)
    if not config.strict or files is None or level < logging.WARNING or logging.getLogger("mkdocs").isEnabledFor(level):
        return
    for file in files.documentation_pages():
        if file.page is not None:
            file.page.validate_anchor_links(files=files, log_level=logging.ERROR)
