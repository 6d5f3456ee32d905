"""The package's data flow points down: read every `import` in src/baldwin (module level or inside a
function alike) and hold the folders to their layers, low to high (a folder is one layer; the three
modules at the root that only re-export a moved module, `genome`, `protocol` and `baselines`, sit in
the layer of the module they re-export). A module imports its own layer
or lower ones, never a higher one, and no chain of imports anywhere comes back to where it began.

The package root (`baldwin/__init__.py`, which registers the Gymnasium environments) is left out: every
submodule's import runs it first anyway, and `import baldwin` reads `__version__` only.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[1] / "src" / "baldwin"

LAYERS = [
    {"errors", "rng", "fitness", "kernel_cache"},  # shared by every layer: the error type, the seed streams,
    # eqs. 2.1-2.4, where numba caches the kernels
    {"store"},  # storage: atomic files, limits, the directory lock, SQLite, the experiment store
    {"backends"},  # where lifetimes run: handed its functions (and its warm-up) from above
    {"config", "genome"},  # scenario records, sections, ranges, genome layouts, the thesis's numbers
    {"learn"},  # the actor-critic learners
    {"sim"},  # the world kernels
    {"reference"},  # the same world in plain Python, the kernels' oracle
    {"simulate"},  # lifetimes: populations through the kernels, single lifetimes traced
    {"evolve"},  # the GA and the campaign loop
    {"experiments", "protocol", "baselines"},  # test protocol, baselines, learnability, studies, calibration
    {"argos"},  # the learners inside ARGoS3: experiments written, lifetimes run, both simulators compared
    {"analysis", "replay"},  # outputs: tables, figures, the report, replays
    {"envs"},  # the Gymnasium interface, with PPO and policy evaluation
    {"cli", "__main__"},  # the command line
]
"""Low to high; a name stands for a module or a package (the longest name that fits decides)."""


def module_name(path: Path, root: Path = SOURCE) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def import_graph(root: Path = SOURCE) -> dict[str, set[str]]:
    """module (without 'baldwin.') -> the package's modules it imports."""
    files = {module_name(p, root): p for p in sorted(root.rglob("*.py"))}
    modules = set(files)

    def resolve(name: str) -> str | None:
        name = name.removeprefix("baldwin").removeprefix(".")
        while name and name not in modules:
            name = name.rpartition(".")[0]
        return name or None  # '' is the package root

    graph = {}
    for module, path in files.items():
        package = module if path.name == "__init__.py" else module.rpartition(".")[0]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names if a.name.split(".")[0] == "baldwin"]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    parts = ["baldwin", *package.split(".")] if package else ["baldwin"]
                    base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
                elif (node.module or "").split(".")[0] == "baldwin":
                    base = node.module
                else:
                    continue
                names = [f"{base}.{a.name}" for a in node.names]  # a submodule, else resolve() drops the name
            else:
                continue
            targets |= {t for t in map(resolve, names) if t is not None}
        graph[module] = targets - {module}
    return {m: t for m, t in graph.items() if m}


def layer_of(module: str) -> int | None:
    candidates = [(len(name), i) for i, names in enumerate(LAYERS) for name in names
                  if module == name or module.startswith(name + ".")]
    return max(candidates)[1] if candidates else None


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    found = []
    for module, targets in sorted(graph.items()):
        for target in sorted(targets):
            low, high = layer_of(module), layer_of(target)
            if low is not None and high is not None and high > low:
                found.append(f"{module} (layer {low}) imports {target} (layer {high})")
    return found


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_every_module_has_a_layer():
    assert [m for m in import_graph() if layer_of(m) is None] == []


def test_no_module_imports_a_higher_layer():
    assert upward_imports(import_graph()) == []


def test_no_import_cycle_anywhere():
    assert cycles(import_graph()) == []


def test_backends_import_nothing_of_the_pipeline():
    graph = import_graph()
    assert {t for m, t in graph.items() if m.startswith("backends") for t in t if not t.startswith("backends")} <= {"errors"}


@pytest.mark.parametrize("line, expect", [
    ("from baldwin.simulate import run_population\n", "learn.learner (layer 4) imports simulate (layer 7)"),
    ("from baldwin import cli\n", "learn.learner (layer 4) imports cli (layer 13)"),
    ("from ..evolve import campaign\n", "learn.learner (layer 4) imports evolve.campaign (layer 8)"),
])
def test_an_upward_import_is_found(tmp_path, line, expect):
    """A copy of the package with one upward import added to the learner fails the check."""
    import shutil

    copy = tmp_path / "baldwin"
    shutil.copytree(SOURCE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    learner = copy / "learn" / "learner.py"
    learner.write_text(learner.read_text() + "\n\ndef _late():\n    " + line)
    graph = import_graph(copy)
    assert upward_imports(graph) == [expect]


def test_a_cycle_is_found():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
