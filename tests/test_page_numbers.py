"""The numbers a page quotes are its data's (docs/guarantees.md, "The numbers on the pages"): every
summary table shipped under docs/ recomputes byte for byte from the per-trial file beside it, and every
interval ("CI a to b", "CI [a, b]", a table cell "(a to b)" or "[a, b]") and every Holm p a page
quotes is, at the precision quoted, one that a CSV the page links gives (for a table shipped beside
its CSV, that CSV), or a table the page shows from its script's output."""

from __future__ import annotations

import csv
import functools
import re
from pathlib import Path

import numpy as np
import pytest

from baldwin.analysis import page_data
from baldwin.analysis.replication import pooled_table
from baldwin.analysis.trials import paired

DOCS = Path(__file__).resolve().parents[1] / "docs"
NOT_SHIPPED = "per-trial data is not shipped"
"""What a page says where some of its numbers rest on runs whose per-trial values are not in docs/."""
SUMMARIES = sorted(p for name in page_data.RECOMPUTED for p in DOCS.rglob(name))

NUM = r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?"
INTERVAL_PROSE = re.compile(rf"CI \[?({NUM})(?:,| to) ({NUM})\]?")
INTERVAL_CELL = re.compile(rf"\(({NUM}) to ({NUM})\)|\[({NUM}), ({NUM})\]")
HOLM_PROSE = re.compile(rf"Holm p ({NUM}(?:(?:,| and| to) {NUM}(?![\w.]))*)")
HOLM_AFTER_INTERVAL = re.compile(rf"[\])], ({NUM})$")
SCRIPT_COLUMNS = ("ci95_low", "holm_p")
"""A table on a page whose columns end so is a script's output pasted in (a Table's own column names)."""


def plain(text: str) -> str:
    return " ".join(text.replace("−", "-").split())


def step(text: str) -> float:
    """The place of the last digit of a number as written: 0.001 for "0.401", 1e-05 for "3e-05"."""
    mantissa, _, exponent = text.lower().partition("e")
    return 10.0 ** (int(exponent or 0) - len(mantissa.partition(".")[2]))


def close(quoted: str, value: float, value_step: float = 0.0) -> bool:
    """`value` rounds to `quoted` at the precision quoted; a value itself rounded (a table's cell,
    `value_step` its last digit's place) may be off by its own rounding too."""
    return abs(float(quoted) - value) <= (step(quoted) + value_step) / 2 * (1 + 1e-9)


def _number(text: str) -> bool:
    try:
        return float(text) == float(text)  # not NaN
    except ValueError:
        return False


class Source:
    """The intervals and Holm p-values a page may quote, each with the place of its last digit (0 for
    a CSV's full-precision value)."""

    def __init__(self):
        self.intervals: set[tuple[float, float, float]] = set()
        self.holm: set[tuple[float, float]] = set()

    def add_table(self, head: list[str], rows: list[list[str]], rounded: bool = False):
        precision = step if rounded else (lambda text: 0.0)
        for i, name in enumerate(head):
            partner = name.replace("low", "high").replace("Low", "High")
            if partner != name and partner in head:
                j = head.index(partner)
                self.intervals |= {(float(r[i]), float(r[j]), max(precision(r[i]), precision(r[j]))) for r in rows
                                   if _number(r[i]) and _number(r[j])}
            if "holm" in name.lower():
                self.holm |= {(float(r[i]), precision(r[i])) for r in rows if _number(r[i])}

    def add_csv(self, path: Path):
        with path.open(newline="") as stream:
            head, *rows = list(csv.reader(stream))
        self.add_table(head, rows)
        if page_data.is_trials_file(path):
            trials = page_data.read_trials(path)
            table = pooled_table(trials)
            self.add_table(table.columns, [[str(v) for v in row] for row in table.rows])
            for by_measure in page_data.seed_level(trials).values():
                self.intervals |= {(r.ci_low, r.ci_high, 0.0) for r in by_measure.values()}

    def has_interval(self, low: str, high: str) -> bool:
        return any(close(low, a, s) and close(high, b, s) for a, b, s in self.intervals)

    def has_holm(self, p: str) -> bool:
        return any(close(p, v, s) for v, s in self.holm)


def markdown_tables(text: str) -> list[tuple[list[str], list[list[str]]]]:
    tables, lines = [], text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("|") and i + 1 < len(lines) and re.fullmatch(r"\|(\s*-+\s*\|)+", lines[i + 1].strip()) \
                and not (i and lines[i - 1].startswith("|")):
            cells = lambda row: [plain(c) for c in row.strip().strip("|").split("|")]
            body = []
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                body.append(cells(row))
            tables.append((cells(line), body))
    return tables


def linked_csvs(page: Path) -> list[Path]:
    return [(page.parent / link).resolve() for link in re.findall(r"\]\(([^)\s]+\.csv)\)", page.read_text())]


def data_of(page: Path) -> list[Path]:
    """The CSVs a page links, and for a table written beside its CSV (`x.md` by `x.csv`) that CSV."""
    return linked_csvs(page) + [page.with_suffix(".csv")] * page.with_suffix(".csv").exists()


def quoted(text: str) -> tuple[list[tuple[str, str, str]], list[tuple[str, str]]]:
    """(low, high, where) of every interval and (p, where) of every Holm p the page quotes."""
    intervals, holm = [], []
    prose = "\n".join(line for line in text.splitlines() if not line.startswith("|"))
    for m in INTERVAL_PROSE.finditer(plain(prose)):
        intervals.append((m[1], m[2], m[0]))
    for m in HOLM_PROSE.finditer(plain(prose)):
        holm += [(p, m[0]) for p in re.findall(NUM, m[1])]
    for head, rows in markdown_tables(text):
        for row in rows:
            for name, cell in zip(head, row):
                if "CI" not in name:
                    continue
                for m in INTERVAL_CELL.finditer(cell):
                    low, high = (m[1], m[2]) if m[1] is not None else (m[3], m[4])
                    intervals.append((low, high, f"{name}: {cell}"))
                after = HOLM_AFTER_INTERVAL.search(cell)
                if after and "Holm p" in name:
                    holm.append((after[1], f"{name}: {cell}"))
            for name, cell in zip(head, row):
                if name == "Holm p" and _number(cell):
                    holm.append((cell, f"{name}: {cell}"))
    return intervals, holm


@functools.cache
def csv_source(path: Path) -> Source:
    source = Source()
    source.add_csv(path)
    return source


@functools.cache
def sources_of(page: Path) -> Source:
    source = Source()
    for path in data_of(page):
        source.intervals |= csv_source(path).intervals
        source.holm |= csv_source(path).holm
    for head, rows in markdown_tables(page.read_text()):
        if any(name.endswith(SCRIPT_COLUMNS) for name in head):  # a script's output the page shows
            source.add_table(head, rows, rounded=True)
    return source


def mismatches(page: Path, text: str | None = None) -> list[str]:
    text = page.read_text() if text is None else text
    source = sources_of(page)
    intervals, holm = quoted(text)
    bad = [f"interval [{low}, {high}] in '{where}'" for low, high, where in intervals if not source.has_interval(low, high)]
    return bad + [f"Holm p {p} in '{where}'" for p, where in holm if not source.has_holm(p)]


CHECKED = [str(p.relative_to(DOCS)) for p in sorted(DOCS.rglob("*.md")) if any(quoted(p.read_text()))]
"""Every page that quotes an interval or a Holm p."""
PAGES = [name for name in CHECKED if not (DOCS / name).with_suffix(".csv").exists()]
"""Those that are pages, not a table shipped beside its CSV."""


def test_the_pages_that_quote_numbers_are_found():
    assert {"generalisation.md", "future-work.md", "optimizers.md", "baldwin-effect.md", "explanation/results.md",
            "howto/new-learner.md"} <= set(PAGES)


@pytest.mark.parametrize("summary", SUMMARIES, ids=lambda p: str(p.relative_to(DOCS)))
def test_a_shipped_summary_recomputes_from_its_per_trial_file(summary, tmp_path):
    """The bootstrap keys, labels and Holm families of the study or script that wrote it, run afresh."""
    assert page_data.recompute(summary).write_csv(tmp_path).read_bytes() == summary.read_bytes()


@pytest.mark.parametrize("name", CHECKED)
def test_every_quoted_interval_and_holm_p_is_the_pages_data(name):
    page = DOCS / name
    assert not mismatches(page), f"{name}: quoted, but no CSV it links gives it:\n" + "\n".join(mismatches(page))


def summaries(head: list[str]) -> bool:
    """Whether a table's columns hold intervals or Holm p-values (a summary, not raw values)."""
    return any(name.endswith(("ci95_low", "CI low", "holm_p", "Holm p")) for name in head)


@pytest.mark.parametrize("name", PAGES)
def test_a_page_ships_the_per_trial_data_of_its_numbers_or_says_which_it_does_not(name):
    """Every summary a page links recomputes from a per-trial file (test above), and the page shows no
    script's summary table of its own; where not, the page says that some of its per-trial data is not
    shipped."""
    page = DOCS / name
    linked = linked_csvs(page)
    assert linked and all(p.exists() for p in linked), f"{name} links no CSV, or a missing one: {linked}"
    heads = {p: next(csv.reader(p.open(newline=""))) for p in linked}
    partial = [p.name for p in linked if summaries(heads[p]) and p.name not in page_data.RECOMPUTED] + \
              [" | ".join(head[:3]) for head, _ in markdown_tables(page.read_text())
               if any(c.endswith(SCRIPT_COLUMNS) for c in head)]
    assert not partial or NOT_SHIPPED in plain(page.read_text()), \
        f"{name} rests on {partial}, which no shipped per-trial file recomputes, and does not say '{NOT_SHIPPED}'"


def test_a_changed_number_is_found():
    """The check is not vacuous: the last digit of a quoted interval's end, or of a Holm p, changed by
    one, each is reported."""
    page = DOCS / "optimizers.md"
    text = plain(page.read_text())
    assert not mismatches(page, text)
    intervals, holm = quoted(text)
    for quote in (intervals[0][2], holm[0][1]):
        at = max(i for i, c in enumerate(quote) if c.isdigit())
        changed = quote[:at] + str((int(quote[at]) + 1) % 10) + quote[at + 1:]
        assert changed != quote and mismatches(page, text.replace(quote, changed, 1)), quote


def test_the_plain_reproduction_is_the_full_scale_jitter_fixed_cell_of_b():
    """generalisation.md quotes the cell's interval from optimizers/trials.csv: the same 30 trials, so
    under the cell's own label they give the study's pooled row exactly."""
    plain = page_data.read_trials(DOCS / "optimizers" / "trials.csv")["b"]
    rows = {r[1]: r for r in csv.reader((DOCS / "generalisation" / "seeds" / "b_full_pooled.csv").open()) if r[0] == "jitter-fixed"}
    for measure, row in rows.items():
        first, last = (np.concatenate([getattr(plain[s], c)[measure] for s in sorted(plain)]) for c in ("first", "last"))
        r = paired(first, last, f"jitter-fixed {measure}")
        assert [repr(v) for v in (r.first, r.last, r.difference, r.ci_low, r.ci_high, r.wilcoxon_p)] == row[4:10]
    assert set(rows) == {"success", "fitness"}
