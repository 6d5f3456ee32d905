"""The documentation site: every code block on its pages runs as written and prints what the page
shows (or says why it does not run), its generated reference names every command, subcommand and
scenario key, and `mkdocs build --strict` passes (when the docs extra is installed)."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import chromium, needs_browser

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md"))
NOT_YET = {  # pages kept elsewhere whose blocks do not follow the convention below yet
}
RUN = ("bash", "sh", "python")
"""Blocks of these languages run, in page order, in one fresh directory per page."""
NOT_RUN = re.compile(r"^# not run: \S")
"""The first line of a block that must not run, with the reason."""
OUTPUT = 'text title="output"'
"""The info string of the block right after a run block that shows what it prints."""
QUIET = ("text", "toml", "sql", "mermaid", "json", "bibtex")
"""Languages that never run: file contents, usage lines, outputs."""
COMMAND_WORDS = ("baldwin ", "pip ", "python ", "python3 ", "mkdocs ", "git ", "ray ", "bash ")
FENCE = re.compile(r"^```(?P<info>[^\n`]*)\n(?P<body>.*?)^```[ \t]*$", re.S | re.M)
NUMBER = r"(?<![\w.])[-+]?\d[\d,]*(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w])"


def blocks(page: Path) -> list[dict]:
    """The page's fenced blocks: info string, body, and the output block that follows a run block."""
    text = page.read_text()
    found = [{"info": m["info"].strip(), "body": m["body"], "start": m.start(), "end": m.end()} for m in FENCE.finditer(text)]
    for block, after in zip(found, found[1:]):
        if block["info"] in RUN and after["info"] == OUTPUT and not text[block["end"]:after["start"]].strip():
            block["output"], after["shows_output"] = after["body"], True
    return found


NUMBERS_VARY = re.compile(r"^# numbers vary: \S", re.M)
"""A line of a run block whose printed numbers are not deterministic (timings), with the reason: its
output block's numbers then stand for any number."""


def output_matches(expected: str, actual: str, exact_numbers: bool = True) -> bool:
    """`expected` against what a block printed: the text must match, numbers included (every block
    that runs is deterministic), and `...` stands for any text; with `exact_numbers` false (a block
    marked `# numbers vary: REASON`) a number stands for any number. Runs of spaces and of a table's
    rule characters count as one, so a table whose columns widen still matches."""
    def tidy(text):
        lines = (re.sub(r"([─━═])\1+", r"\1", re.sub(r"[ \t]+", " ", line)).strip() for line in text.strip().splitlines())
        return "\n".join(lines)

    pattern = ""
    for part in re.split(rf"(\.\.\.|{NUMBER})", tidy(expected)):
        pattern += ".*?" if part == "..." else NUMBER if not exact_numbers and re.fullmatch(NUMBER, part) else re.escape(part)
    return re.fullmatch(pattern, tidy(actual), re.S) is not None


def run_block(block: dict, directory: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}", "MPLBACKEND": "Agg",
           "COLUMNS": "100", "NO_COLOR": "1"}
    code = block["body"]
    command = [sys.executable, "-c", code] if block["info"] == "python" else ["bash", "-euo", "pipefail", "-c", code]
    return subprocess.run(command, cwd=directory, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=600)


def test_every_block_is_run_or_says_why_not():
    """A block runs (bash, sh, python), shows a run block's output, is marked `# not run: REASON`, or
    is not a command at all (a file, a usage line); a bare fence or a command in a text block is not."""
    bad = []
    for page in PAGES:
        if page.name in NOT_YET:
            continue
        for block in blocks(page):
            info, first = block["info"], block["body"].lstrip().split("\n", 1)[0]
            where = f"{page.relative_to(DOCS)}: ```{info} {first[:60]!r}"
            if info in RUN or info == OUTPUT and block.get("shows_output"):
                continue
            if info == OUTPUT:
                bad.append(f"{where}: an output block that follows no run block")
            elif info.split(" ")[0] not in QUIET:
                bad.append(f"{where}: give the block a language (bash, sh, python; or text for what is not a command)")
            elif any(line.lstrip().startswith(COMMAND_WORDS) for line in block["body"].splitlines()):
                bad.append(f"{where}: commands belong in a bash block, run or marked '# not run: REASON'")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("page", [p for p in PAGES if p.name not in NOT_YET and any(
    b["info"] in RUN and not NOT_RUN.match(b["body"]) for b in blocks(p))], ids=lambda p: str(p.relative_to(DOCS)))
def test_page_runs_as_written(page, tmp_path):
    """Every run block of the page, in order, in one fresh directory: it exits 0, prints the output
    block shown after it, and leaves the files its `# expect: FILE` lines name."""
    for block in blocks(page):
        if block["info"] not in RUN or NOT_RUN.match(block["body"]):
            continue
        done = run_block(block, tmp_path)
        code = block["body"]
        assert done.returncode == 0, f"{page.name}: block failed\n{code}\n{done.stdout[-3000:]}"
        if "output" in block:
            assert output_matches(block["output"], done.stdout, exact_numbers=not NUMBERS_VARY.search(code)), \
                f"{page.name}: the block\n{code}\nprinted\n{done.stdout}\nnot the output the page shows\n{block['output']}"
        for expected in re.findall(r"^# expect: (\S+)$", code, re.M):
            assert (tmp_path / expected).exists(), f"{page.name}: {expected} was not written"


def test_every_scenario_file_shown_loads():
    """A TOML block that is a whole scenario file (it starts with `extends` or `scenario`) validates."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib

    from baldwin.config import scenario_from_dict

    shown = [(page, b["body"]) for page in PAGES for b in blocks(page)
             if b["info"] == "toml" and b["body"].lstrip().startswith(("extends", "scenario"))]
    assert shown
    for page, body in shown:
        scenario_from_dict(tomllib.loads(body), f"{page.name}: {body.strip().splitlines()[0]}")


def test_the_output_matcher():
    assert output_matches("best 1.856 after 3 generations\n", "best 1.856 after 3 generations  \n")
    assert not output_matches("best 1.856 after 3 generations", "best 1.857 after 3 generations")
    assert not output_matches("a fitness of 0.2457", "a fitness of 0.24570")
    assert output_matches("best 1.856 after 3 generations", "best 0.2 after 12 generations", exact_numbers=False)
    assert output_matches("replay: ...\n", "replay: /tmp/x/r.html")
    assert not output_matches("best 1.856 after 3 generations", "worst 1.856 after 3 generations", exact_numbers=False)
    assert not output_matches("ENV1 4 ticks", "ENV2 4 ticks", exact_numbers=False)
    assert output_matches("│ 1 ENV1 │ 2295   │\n└──────┴────┘", "│ 1 ENV1 │ 2295 │\n└───┴──────┘")
    assert not output_matches("│ 1 ENV1 │ 2295   │", "│ 1 ENV1 │ 12 │")


def test_only_blocks_that_print_timings_may_vary():
    """The opt-out names its reason, and no page uses it on a block without an output to compare."""
    marked = [(page, b) for page in PAGES for b in blocks(page) if b["info"] in RUN and NUMBERS_VARY.search(b["body"])]
    assert all("output" in b for _, b in marked), [str(p) for p, b in marked if "output" not in b]


def hooks():
    spec = importlib.util.spec_from_file_location("docs_hooks", DOCS / "hooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_generated_reference_names_every_command_and_key():
    from baldwin.cli.app import app
    from baldwin.config import load_scenario

    import typer
    from typer._click.core import Context

    h = hooks()
    cli = h.cli_reference()
    group = typer.main.get_command(app)
    ctx = Context(group, info_name="baldwin")
    commands = group.list_commands(ctx)
    assert commands and all(f"`baldwin {name}`" in cli for name in commands)
    for name in commands:  # and every subcommand of a group
        sub = group.get_command(ctx, name)
        for subname in getattr(sub, "list_commands", lambda _: [])(ctx):
            assert f"### `baldwin {name} {subname}`" in cli, f"baldwin {name} {subname}"
    rows = [line.split(" | ") for line in cli.splitlines() if line.startswith("| `")]
    assert rows and all(len(row) == 4 and row[1].strip() and row[2].strip() for row in rows), "a blank type or default"
    assert "| `--seed` | integer | `0` |" in cli and "one of `threads`, `serial`, `ray`" in cli
    assert "### `baldwin`\n" in cli and "| `--version` | flag | off |" in cli  # the program's own options
    keys = h.scenario_keys()
    for kind in ("a", "b"):
        data = load_scenario(kind).model_dump(mode="json")
        for table, value in data.items():
            if isinstance(value, dict) and table != "envs":
                for key in value:
                    assert f"`{table}.{key}`" in keys or f"`{table}.{key}[]." in keys, f"{table}.{key}"
    rows = [line.split(" | ") for line in keys.splitlines() if line.startswith("| `")]
    blank = [row[0] for row in rows if any(not cell.strip(" |") for cell in row)]
    assert rows and not blank, f"keys with a blank cell (type, default, shipped value, unit, description): {blank}"
    assert "| `time.phase_ticks` | integer or list of integers | required | `10800` | `14400` | ticks |" in keys
    assert "CREATE TABLE IF NOT EXISTS individuals" in h.store_schema()


needs_docs_extra = pytest.mark.skipif(
    importlib.util.find_spec("mkdocs") is None or importlib.util.find_spec("mkdocstrings") is None,
    reason="the docs extra is not installed (pip install -e '.[docs]')")


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site, built once with `mkdocs build --strict` (without -q, though the hooks make a broken
    anchor fail under -q too)."""
    site = tmp_path_factory.mktemp("site") / "site"
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(site)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert done.returncode == 0, done.stderr[-3000:]
    return site


@needs_docs_extra
def test_site_builds_strictly(site):
    assert (site / "reference" / "cli" / "index.html").exists()
    assert '<pre class="mermaid">' in (site / "explanation" / "architecture" / "index.html").read_text()
    for kind in ("a", "b"):  # drawn by the renderer during the build
        assert (site / "explanation" / f"arena-{kind}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    api = (site / "reference" / "api" / "index.html").read_text()
    assert api.count("Parameters:") >= 10 and api.count("Returns:") >= 10 and api.count("Raises:") >= 5


SHADOW_PROBE = """<script>
const attach = Element.prototype.attachShadow;  // open the diagram's shadow root and copy it out
Element.prototype.attachShadow = function (init) { return attach.call(this, {...init, mode: "open"}); };
new MutationObserver(() => document.querySelectorAll("div.mermaid").forEach(div => {
  if (div.shadowRoot && !div.nextElementSibling?.matches("div.probe"))
    div.insertAdjacentHTML("afterend", `<div class="probe">${div.shadowRoot.innerHTML}</div>`);
})).observe(document, {childList: true, subtree: true});
</script>"""
"""Material draws a diagram into a closed shadow root, which `--dump-dom` does not show: this script,
put before Material's bundle in a copy of the page, copies the drawing into the document."""


@needs_docs_extra
@needs_browser
def test_the_diagram_renders_offline(site, tmp_path):
    """The architecture page's Mermaid diagram, in headless Chromium that can resolve no host name,
    is drawn as an SVG flowchart by the Mermaid the site carries; without it (Material would fetch
    Mermaid from a CDN) the page shows the diagram's source."""
    page = site / "explanation" / "architecture" / "index.html"
    html = page.read_text()
    ours = '<script src="../../assets/javascripts/mermaid.min.js"></script>'
    bundle = '<script src="../../assets/javascripts/bundle.'
    assert ours in html and bundle in html and (site / "assets" / "javascripts" / "mermaid.min.js").stat().st_size > 10**6

    def dom(name, text):
        copy = page.with_name(name)
        copy.write_text(text.replace(bundle, SHADOW_PROBE + bundle, 1))
        return chromium(copy.as_uri(), tmp_path / name, "--host-resolver-rules=MAP * ~NOTFOUND",
                        "--virtual-time-budget=5000", "--dump-dom").stdout

    drawn = dom("offline.html", html)
    assert re.search(r'<svg[^>]*aria-roledescription="flowchart', drawn) and "flowchart TD" not in drawn
    source = dom("cdn.html", html.replace(ours, ""))
    assert "flowchart TD" in source and "aria-roledescription" not in source

def _tiny_site(root: Path, link: str) -> Path:
    """A two-page site with the project's `validation:` section and hooks, whose index links `link`."""
    config = (ROOT / "mkdocs.yml").read_text()
    validation = re.search(r"^validation:.*?(?=^\S)", config, re.S | re.M)[0]
    (root / "docs").mkdir(parents=True)
    (root / "docs" / "index.md").write_text(f"# Home\n\n[the other page]({link})\n")
    (root / "docs" / "other.md").write_text("# Other\n\n## A heading\n")
    (root / "mkdocs.yml").write_text(f"site_name: tiny\nhooks: [{DOCS / 'hooks.py'}]\n{validation}"
                                     "nav: [index.md, other.md]\n")
    return root


@needs_docs_extra
def test_a_broken_anchor_fails_the_strict_build(tmp_path):
    """`validation:` makes a link to a missing heading a warning, so `--strict` fails on it; under
    `-q` (which drops warnings before strict mode counts them) the hooks log it as an error."""
    def build(link, *flags):
        site = _tiny_site(tmp_path / f"{link.replace('#', '_')}{''.join(flags)}", link)
        return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", *flags], cwd=site,
                              capture_output=True, text=True, timeout=300, env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})

    assert build("other.md#a-heading", "-q").returncode == 0
    for flags in ((), ("-q",)):
        broken = build("other.md#no-such-heading", *flags)
        assert broken.returncode != 0 and "'#no-such-heading'" in broken.stderr, (flags, broken.stderr[-2000:])

def nav_pages() -> list[str]:
    """The pages of mkdocs.yml's nav, in its order."""
    nav = (ROOT / "mkdocs.yml").read_text().split("\nnav:\n", 1)[1]
    return re.findall(r"^\s*- (?:[^\n]*: )?(\S+\.md)\s*$", nav, re.M)


def test_where_to_start_lists_every_page():
    """The index's "Where to start" links every page of the navigation but itself."""
    index = (DOCS / "index.md").read_text()
    section = index.split("## Where to start", 1)[1].split("\n## ", 1)[0]
    linked = set(re.findall(r"\]\(([^)#]+\.md)", section))
    pages = nav_pages()
    assert len(pages) > 20 and pages[0] == "index.md" and "glossary.md" in pages
    assert not [page for page in pages[1:] if page not in linked], "pages of the nav missing from Where to start"


def bibtex_entries(text: str) -> dict[str, dict[str, str]]:
    """The BibTeX entries of the page's bibtex blocks: entry type -> field -> value (whitespace folded)."""
    entries = {}
    for block in (b["body"] for b in FENCE.finditer(text) if b["info"].strip() == "bibtex"):
        kind = re.match(r"\s*@(\w+)\{", block)[1]
        fields = re.findall(r"^\s*(\w+)\s*=\s*\{((?:[^{}]|\{[^{}]*\})*)\}", block, re.S | re.M)
        entries[kind] = {name: " ".join(value.split()) for name, value in fields}
    return entries


def test_citation_page_is_the_citation_file():
    """How to cite: the software's BibTeX carries CITATION.cff's title, author, licence and version,
    which is pyproject's; the thesis's its title and degree, and no invented author or year."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib

    cff = (ROOT / "CITATION.cff").read_text()
    top, references = cff.split("\nreferences:", 1)
    field = lambda name, text, indent="": re.search(rf'^{indent}{name}: "?(.*?)"?$', text, re.M)[1]
    entries = bibtex_entries((DOCS / "cite.md").read_text())
    software, thesis = entries["software"], entries["mastersthesis"]
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert software["title"] == field("title", top) and software["license"] == field("license", top)
    assert software["version"] == field("version", top) == version
    assert software["author"] == "{" + field("  - name", top) + "}"
    assert thesis["title"] == field("title", references, "    ") and thesis["title"] in software["note"]
    assert thesis["type"] == field("thesis-type", references, "    ")
    assert not {"author", "year", "school"} & thesis.keys()


SCANNED = ["README.md", "CHANGELOG.md", "CITATION.cff", "mkdocs.yml", "docs", "src", "tests", "scripts",
           "examples", "integrations"]
TEXT_SUFFIXES = {".md", ".py", ".toml", ".yml", ".yaml", ".cff", ".txt", ".sh", ".cpp", ".hpp", ".h", ".cmake", ".js"}
OUTSIDE = re.compile(r"(\.\./)?" + "shared" + r"/(spec|golden|checks)")
WORK_ITEM = re.compile(r"\b[Ii]ssues?\s*#?\d+|\b(the|this|that|an|[Tt]he)\s+issue('s)?\b|\bwork[- ]" + r"items?\b")


def scanned_files():
    for name in SCANNED:
        path = ROOT / name
        files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else []
        for file in files:
            if (file.suffix in TEXT_SUFFIXES or file.name == "CMakeLists.txt") and ".hypothesis" not in file.parts:
                yield file


def hits(pattern: re.Pattern) -> list[str]:
    found = []
    for file in scanned_files():
        for number, line in enumerate(file.read_text(errors="ignore").splitlines(), 1):
            if pattern.search(line):
                found.append(f"{file.relative_to(ROOT)}:{number}: {line.strip()[:120]}")
    return found


def test_no_path_outside_the_repository_is_cited():
    """The repository stands alone: nothing in it points at files beside the checkout."""
    assert not hits(OUTSIDE)


def test_no_internal_work_item_names():
    """Docs, README and comments say what a thing is, not which task of the project asked for it."""
    assert not hits(WORK_ITEM)
