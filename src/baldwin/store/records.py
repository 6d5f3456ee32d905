"""One reader for the records baldwin reads back from a file or another process: JSON records (an
ARGoS3 lifetime result, a kept one, the comparison's summary, a study's study.json and wall times)
and CSV tables (a report's tables, RUN/policies.csv, a study's assimilation tests). A record is
checked whole against its schema, every field's presence, type and range, before any field is used;
a table, every column its schema names, at least one row, every row complete and each checked cell.
A record that fails is one BaldwinError naming where it came from, the field and what it must be.

A schema maps each field's (or column's) name to a check: a function that returns the value as the
program uses it (a numpy array for an array, a number for a CSV cell's text) or raises ValueError
saying what the value must be. Fields a schema does not name are ignored; a table's column whose
check is None is kept as its text.
"""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path
from typing import Any, Callable

import numpy as np

from baldwin.errors import BaldwinError, brief, os_problem

Check = Callable[[Any], Any]
Schema = dict[str, Check]
MAX_RECORD_BYTES = 64 * 2**20
"""No record baldwin writes comes near this (an ARGoS3 lifetime of 10^6 ticks is a few MB)."""


def _interval(low, high) -> str:
    return f"[{'-inf' if low is None else f'{low:,}'}, {'inf' if high is None else f'{high:,}'}]"


def _within(value, low, high) -> bool:
    return (low is None or value >= low) and (high is None or value <= high)


def integer(low: int | None = None, high: int | None = None) -> Check:
    """An integer (never a bool or a float) in [low, high]."""
    def check(value):
        if isinstance(value, bool) or not isinstance(value, int) or not _within(value, low, high):
            raise ValueError(f"must be an integer in {_interval(low, high)}")
        return value
    return check


def number(low: float | None = None, high: float | None = None) -> Check:
    """A finite number (not a bool) in [low, high], as given (an int stays an int)."""
    def check(value):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or not _within(value, low, high):
            raise ValueError(f"must be a finite number in {_interval(low, high)}")
        return value
    return check


def boolean(value):
    if not isinstance(value, bool):
        raise ValueError("must be true or false")
    return value


def choice(options) -> Check:
    """One of `options` (strings)."""
    def check(value):
        if not isinstance(value, str) or value not in options:
            raise ValueError(f"must be one of {', '.join(options)}")
        return value
    return check


def text(most: int = 4096) -> Check:
    """A string of 1 to `most` characters."""
    def check(value):
        if not isinstance(value, str) or not 1 <= len(value) <= most:
            raise ValueError(f"must be a string of 1 to {most:,} characters")
        return value
    return check


def items(each: Check, least: int = 0) -> Check:
    """A list of at least `least` values, each passing `each`, as a tuple (a record's size is bounded
    by MAX_RECORD_BYTES)."""
    def check(value):
        if not isinstance(value, list) or len(value) < least:
            raise ValueError(f"must be a list of at least {least} values")
        return tuple(each(v) for v in value)
    return check


def mapping(each: Check) -> Check:
    """A JSON object of any keys, each value passing `each`, as a dict."""
    def check(value):
        if not isinstance(value, dict):
            raise ValueError("must be a JSON object")
        checked = {}
        for key, v in value.items():
            try:
                checked[key] = each(v)
            except ValueError as err:
                raise ValueError(f"holds {brief(json.dumps(key), 40)}: {brief(json.dumps(v), 40)}, which {err}") from None
        return checked
    return check


def array(shape: tuple[int | None, ...], integral: bool = False, low: float | None = None,
          high: float | None = None, columns: list[tuple[float | None, float | None]] | None = None) -> Check:
    """Nested lists of finite numbers of `shape` (None: any length; an empty list stands for no rows),
    integers where `integral`, each in [low, high] (or, by last index, in `columns`' ranges); as a
    numpy array (int64 where integral, else float64)."""
    what = ("integers" if integral else "finite numbers") + f" of shape ({', '.join('n' if n is None else str(n) for n in shape)})"

    def check(value):
        if isinstance(value, list) and not value and len(shape) > 1 and shape[0] is None:
            value = np.zeros((0, *(n or 0 for n in shape[1:])))
        try:
            a = np.asarray(value, dtype=np.float64)
        except (ValueError, TypeError):
            raise ValueError(f"must be {what}") from None
        if isinstance(value, (bool, str)) or a.ndim != len(shape) or any(n is not None and n != m for n, m in zip(shape, a.shape)) \
                or not np.isfinite(a).all() or (integral and not np.all(a == np.round(a))) or _holds_bools(value):
            raise ValueError(f"must be {what}")
        bounds = columns or [(low, high)]
        for k, (lo, hi) in enumerate(bounds):
            part = a[..., k] if columns else a
            if part.size and ((lo is not None and part.min() < lo) or (hi is not None and part.max() > hi)):
                raise ValueError(f"must be {what}" + (f" whose column {k} lies" if columns else ", each") + f" in {_interval(lo, hi)}")
        return a.astype(np.int64) if integral else a
    return check


def _holds_bools(value) -> bool:
    return isinstance(value, bool) or (isinstance(value, list) and any(_holds_bools(v) for v in value))


def checked(data: Any, schema: Schema | Check, what: str, fix: str) -> Any:
    """`data` (a parsed JSON value) checked against `schema`: a Schema's checked fields (`data` must
    be an object holding each), or what a Check of the whole value returns; otherwise a refusal."""
    if callable(schema):
        try:
            return schema(data)
        except ValueError as err:
            raise BaldwinError(f"{what} {err}: {fix}") from None
    if not isinstance(data, dict):
        raise BaldwinError(f"{what} is not a JSON object: {fix}")
    record = {}
    for name, check in schema.items():
        if name not in data:
            raise BaldwinError(f"{what} lacks the field {name!r}: {fix}")
        try:
            record[name] = check(data[name])
        except ValueError as err:
            raise BaldwinError(f"{what}: {name} = {brief(json.dumps(data[name]), 40)} {err}: {fix}") from None
    return record


def parse(text: str | bytes, schema: Schema | Check, what: str, fix: str) -> Any:
    """A record's JSON text parsed and checked whole (`checked`)."""
    try:
        data = json.loads(text)
    except (ValueError, RecursionError):  # (UnicodeDecodeError and JSONDecodeError are ValueErrors)
        raise BaldwinError(f"{what} is not JSON: {fix}") from None
    return checked(data, schema, what, fix)


def read(path: Path, schema: Schema | Check, fix: str) -> Any:
    """The record in the file at `path`, read and checked whole (`parse`)."""
    path = Path(path)
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_RECORD_BYTES + 1)
    except FileNotFoundError:
        raise BaldwinError(f"{path} does not exist: {fix}") from None
    except OSError as err:
        raise os_problem("read", path, err) from None
    if len(raw) > MAX_RECORD_BYTES:
        raise BaldwinError(f"{path} is larger than any record baldwin writes: {fix}")
    return parse(raw, schema, str(path), fix)


# --- CSV tables: each cell's text through its column's check ------------------------------------------


def integer_text(low: int | None = None, high: int | None = None) -> Check:
    """A CSV cell holding an integer in [low, high]."""
    inner = integer(low, high)

    def check(text: str):
        if not re.fullmatch(r"-?[0-9]{1,30}", text):
            raise ValueError(f"must be an integer in {_interval(low, high)}")
        return inner(int(text))
    return check


def number_text(low: float | None = None, high: float | None = None, undefined: bool = False, blank: bool = False) -> Check:
    """A CSV cell holding a finite number in [low, high], as a float; also NaN where `undefined` allows
    it (a p-value the data leave undefined), and None for an empty cell where `blank` does."""
    inner = number(low, high)

    def check(text: str):
        if blank and text == "":
            return None
        try:
            value = float(text)
        except ValueError:
            value = None
        if undefined and value is not None and math.isnan(value):
            return value
        if value is None:
            raise ValueError(f"must be a finite number in {_interval(low, high)}")
        return float(inner(value))
    return check


def read_table(path: Path, schema: dict[str, Check | None], fix: str) -> list[dict[str, Any]]:
    """The rows of the CSV table at `path`, checked whole: the file there, holding every column of
    `schema` and at least one row, every row as long as its header, every checked cell passing its
    column's check; otherwise a refusal that ends with `fix`."""
    path = Path(path)
    if not path.is_file():
        raise BaldwinError(f"{path} is missing: {fix}")
    if path.stat().st_size > MAX_RECORD_BYTES:
        raise BaldwinError(f"{path} is larger than any table baldwin writes: {fix}")
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            rows = list(reader)
            header = reader.fieldnames or []
    except UnicodeDecodeError:
        raise BaldwinError(f"{path} is not a CSV table (not UTF-8 text): {fix}") from None
    except csv.Error as err:
        raise BaldwinError(f"{path} is not a CSV table ({err}): {fix}") from None
    except OSError as err:
        raise os_problem("read", path, err) from None
    lacking = [c for c in schema if c not in header]
    if lacking:
        raise BaldwinError(f"{path} lacks the column {lacking[0]!r}: {fix}")
    if not rows:
        raise BaldwinError(f"{path} holds no rows: {fix}")
    for line, row in enumerate(rows, start=2):
        if None in row or None in row.values():
            raise BaldwinError(f"{path} line {line} does not hold one value per column: {fix}")
        for column, check in schema.items():
            if check is not None:
                try:
                    row[column] = check(row[column])
                except ValueError as err:
                    raise BaldwinError(f"{path} line {line}: {column} = {brief(repr(row[column]), 40)} {err}: {fix}") from None
    return rows
