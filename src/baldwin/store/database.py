"""The SQLite experiment store of a run directory: config, every individual, statistics, GA state.

One transaction per generation (WAL journal while a writer runs): a run killed at any moment leaves
the store at its last complete generation, and resuming recomputes nothing that was stored. Stored
values are deterministic (no wall-clock times), so an interrupted and resumed run ends with the same
store as an uninterrupted one. Arrays are stored as raw little-endian bytes with their dtype and
shape fixed by the scenario.

Every open checks the file first through a read-only connection (its seal, SQLite's `quick_check`
and the store's format: sqlite_file.py), so a corrupt or foreign file is refused and left exactly as
found. Readers never write; one writer at a time holds the run directory's lock (lock.py), and seals
a finished store as a single self-contained file when it closes. SQLite errors (a full disk, say)
become one-line errors.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baldwin.errors import BaldwinError
from baldwin.store.files import make_directory, write_atomically
from baldwin.store.lock import FILES as LOCK_FILES
from baldwin.store.lock import LOCK_NAME, RunLock, discard_unheld
from baldwin.store.sqlite import (JOURNALS, SEAL_SUFFIX, begin_writing, checked_reader, close_writer, is_empty,
                                 sqlite_problem, writer)

STORE_NAME = "store.sqlite"
FORMAT = "baldwin-store-1"
GENERATIONS_CSV = "generations.csv"
CSV_COLUMNS = ["trial", "generation", "max_fitness", "mean_fitness", "min_fitness", "success_rate"]

TESTS_TABLE = """CREATE TABLE IF NOT EXISTS tests (
    trial INTEGER NOT NULL, cohort TEXT NOT NULL, seed INTEGER NOT NULL, generation INTEGER NOT NULL,
    genome BLOB NOT NULL, fitness REAL NOT NULL, survived REAL NOT NULL, non_finite INTEGER NOT NULL,
    ticks REAL NOT NULL, mean_energy REAL NOT NULL, counts BLOB NOT NULL, extra BLOB NOT NULL,
    PRIMARY KEY (trial, cohort, seed))"""
SCHEMA = [statement.strip() for statement in """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS individuals (
    trial INTEGER NOT NULL, generation INTEGER NOT NULL, idx INTEGER NOT NULL,
    genome BLOB NOT NULL, fitness REAL NOT NULL, survived REAL NOT NULL, non_finite INTEGER NOT NULL,
    ticks REAL NOT NULL, mean_energy REAL NOT NULL, counts BLOB NOT NULL, extra BLOB NOT NULL,
    PRIMARY KEY (trial, generation, idx));
CREATE TABLE IF NOT EXISTS generations (
    trial INTEGER NOT NULL, generation INTEGER NOT NULL, max_fitness REAL NOT NULL,
    mean_fitness REAL NOT NULL, min_fitness REAL NOT NULL, success_rate REAL NOT NULL,
    robot_ticks INTEGER NOT NULL, PRIMARY KEY (trial, generation));
CREATE TABLE IF NOT EXISTS ga_state (
    trial INTEGER PRIMARY KEY, next_generation INTEGER NOT NULL, population BLOB NOT NULL)
""".split(";")] + [TESTS_TABLE]
RESULT_COLUMNS = "fitness, survived, non_finite, ticks, mean_energy, counts, extra"


@dataclass
class Evaluated:
    """Per-individual outcome of one generation (means over the training seeds)."""

    fitness: np.ndarray
    survived: np.ndarray  # fraction of training seeds survived
    non_finite: np.ndarray
    ticks: np.ndarray
    mean_energy: np.ndarray
    counts: np.ndarray  # (n, phases, columns), summed over the training seeds
    extra: np.ndarray  # (n, k) scenario-specific floats (see campaign.EXTRA_COLUMNS)
    robot_ticks: int  # simulated ticks this generation actually cost
    learned: np.ndarray | None = None  # (n, genes): each genome with the weights its lifetime ended with, if asked

    def rows(self, index: np.ndarray) -> "Evaluated":
        return Evaluated(self.fitness[index], self.survived[index], self.non_finite[index], self.ticks[index],
                         self.mean_energy[index], self.counts[index], self.extra[index], 0)


def _flatten(data: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(data, dict):
        out: dict[str, Any] = {}
        for key, value in data.items():
            out.update(_flatten(value, f"{prefix}{key}."))
        return out
    return {prefix[:-1]: data}


def config_differences(stored: dict, wanted: dict) -> list[str]:
    """Dotted keys whose values differ, e.g. ['campaign.population (40 != 41)']."""
    a, b = _flatten(stored), _flatten(wanted)
    keys = sorted(set(a) | set(b))
    return [f"{k} ({a.get(k, 'absent')} != {b.get(k, 'absent')})" for k in keys if a.get(k) != b.get(k)]


def _guarded(method):
    """SQLite errors and unreadable stored values of a store method become one-line errors."""
    @functools.wraps(method)
    def guarded(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except BaldwinError:
            raise
        except sqlite3.DatabaseError as err:
            raise sqlite_problem(self.path, err) from None
        except (ValueError, TypeError, KeyError, IndexError) as err:
            raise BaldwinError(f"{self.path}: stored values do not match the run's configuration ({err}): "
                               "a corrupt store? restore it from a copy") from None
    return guarded


def _holds_other_files(directory: Path) -> bool:
    try:
        return any(entry.name not in LOCK_FILES + (STORE_NAME + SEAL_SUFFIX,) for entry in directory.iterdir())
    except OSError as err:
        raise BaldwinError(f"cannot read run directory {directory}: {err.strerror}") from None


def _checked_store(path: Path) -> sqlite3.Connection:
    """A read-only connection to a sound store of this format (see sqlite_file.checked_reader)."""
    db = checked_reader(path)
    try:
        tables = {row[0] for row in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        meta = dict(db.execute("SELECT key, value FROM meta")) if "meta" in tables else {}
    except sqlite3.DatabaseError as err:
        db.close()
        raise sqlite_problem(path, err) from None
    if meta.get("format") != FORMAT or "config" not in meta:
        db.close()
        raise BaldwinError(f"{path} is not a baldwin store of format {FORMAT}; it is left as found: choose a new --out")
    return db


class Store:
    """A run directory's store. `Store.open` creates or resumes it (the writer, holding the run
    directory's lock); `Store.read` opens an existing one, read-only unless a writer command is named."""

    def __init__(self, path: Path, connection: sqlite3.Connection, lock: RunLock | None = None):
        self.path = path
        self.db = connection
        self.lock = lock
        self.wrote = False

    # --- opening ---------------------------------------------------------------------------

    @classmethod
    def open(cls, directory: Path, run_config: dict, code_version: str, command: str = "evolve") -> "Store":
        """Open a run directory's store for writing, holding the directory's lock.

        Args:
            directory: a new or empty directory, or one whose store holds the same configuration.
            run_config: the run's full configuration (scenario, campaign, GA), as stored.
            code_version: the package version recorded with a new store.
            command: the writing command, named to another process the lock refuses.

        Returns:
            The store, new or reopened to resume.

        Raises:
            BaldwinError: a directory holding something else, a store of another configuration
                (the keys that differ named), a damaged store, or one another process owns.
        """
        directory = Path(directory)
        path = directory / STORE_NAME
        if directory.exists() and not directory.is_dir():
            raise BaldwinError(f"{directory} is a file, not a run directory: choose another --out")
        if not path.exists() and directory.is_dir() and _holds_other_files(directory):
            raise BaldwinError(f"{directory} is not empty and holds no baldwin run ({STORE_NAME}): choose a new or empty --out")
        lock = cls._lock(directory, command)
        try:
            if is_empty(path):
                store = cls(path, writer(path), lock)
                store._create(run_config, code_version)
                return store
            return cls._existing(path, lock, json.loads(json.dumps(run_config)))
        except BaseException:
            lock.release()
            raise

    @classmethod
    def read(cls, directory: Path, command: str | None = None) -> "Store":
        """Open an existing store.

        Args:
            directory: the run directory.
            command: None for read-only (never written, readable on read-only media), or the
                writing command (e.g. "test"): writable, holding the directory's lock.

        Returns:
            The open store.

        Raises:
            BaldwinError: no store in the directory, a damaged or foreign file, or (with `command`)
                a directory another process owns.
        """
        path = Path(directory) / STORE_NAME
        if not path.is_file():
            raise BaldwinError(f"{directory} holds no baldwin run ({STORE_NAME} is missing)")
        if command is None:
            return cls(path, _checked_store(path))
        lock = cls._lock(Path(directory), command)
        try:
            return cls._existing(path, lock, None)
        except BaseException:
            lock.release()
            raise

    @staticmethod
    def _lock(directory: Path, command: str) -> RunLock:
        path = directory / STORE_NAME
        if path.exists() and not (directory / LOCK_NAME).exists():  # (not a run made by this version)
            _checked_store(path).close()  # a foreign or damaged file is refused before the lock file is made
        return RunLock(make_directory(directory), command).acquire()

    @classmethod
    def _existing(cls, path: Path, lock: RunLock, wanted: dict | None) -> "Store":
        """Check an existing store (and its config) read-only, so a refused one is left as found; then write."""
        reader = cls(path, _checked_store(path))
        with reader:
            differences = [] if wanted is None else config_differences(reader.run_config, wanted)
            old = not reader._has_tests_table()
        if differences:
            raise BaldwinError(f"{path.parent} holds a run with a different configuration: {'; '.join(differences)}; "
                               "rerun with the same options or choose a new --out")
        store = cls(path, writer(path), lock)
        if old:  # a store written before the test protocol existed gains its table
            store._add_tests_table()
        return store

    def close(self) -> None:
        """Close; a writer seals the finished file (sqlite_file.close_writer) and releases the lock."""
        try:
            if self.wrote:
                close_writer(self.db, self.path)
            else:
                self.db.close()
        finally:
            if self.lock is not None:
                self.lock.release()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def run_config(self) -> dict:
        """The run's full configuration as stored: `{"scenario": ..., "campaign": ..., "ga": ...}`."""
        return self._run_config()

    @_guarded
    def _run_config(self) -> dict:
        row = self.db.execute("SELECT value FROM meta WHERE key = 'config'").fetchone()
        config = json.loads(row[0]) if row is not None else None
        if not isinstance(config, dict):
            raise ValueError("no config")
        return config

    @_guarded
    def _has_tests_table(self) -> bool:
        return self.db.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'tests'").fetchone() is not None

    @_guarded
    def _add_tests_table(self) -> None:
        with self._writing():
            self.db.execute(TESTS_TABLE)

    def _writing(self) -> "_transaction":
        """A write transaction; the first one unseals the file and switches it to WAL."""
        if not self.wrote:
            begin_writing(self.db, self.path)
            self.wrote = True
        return _transaction(self.db)

    @_guarded
    def _create(self, run_config: dict, code_version: str) -> None:
        with self._writing():  # one transaction: a store has its schema and config, or nothing
            for statement in SCHEMA:
                self.db.execute(statement)
            self.db.executemany("INSERT INTO meta VALUES (?, ?)", [
                ("format", FORMAT), ("config", json.dumps(run_config, sort_keys=True)), ("code_version", code_version)])

    # --- writing ---------------------------------------------------------------------------

    @_guarded
    def commit_generation(self, trial: int, generation: int, genomes: np.ndarray, result: Evaluated,
                          next_population: np.ndarray | None) -> None:
        """Store one evaluated generation, its statistics and the GA state, atomically."""
        rows = [(trial, generation, i, genomes[i].astype("<f8").tobytes(), *_result_row(result, i))
                for i in range(len(genomes))]
        stats = (trial, generation, float(np.max(result.fitness)), float(np.mean(result.fitness)),
                 float(np.min(result.fitness)), float(np.mean(result.survived)), int(result.robot_ticks))
        with self._writing():
            self.db.executemany("INSERT INTO individuals VALUES (?,?,?,?,?,?,?,?,?,?,?)", rows)
            self.db.execute("INSERT INTO generations VALUES (?,?,?,?,?,?,?)", stats)
            population = b"" if next_population is None else next_population.astype("<f8").tobytes()
            self.db.execute("INSERT OR REPLACE INTO ga_state VALUES (?, ?, ?)", (trial, generation + 1, population))

    # --- reading ---------------------------------------------------------------------------

    @_guarded
    def resume_point(self, trial: int, shape: tuple[int, int]) -> tuple[int, np.ndarray | None]:
        """(next generation to evaluate, its population of `shape`), or (0, None) for a trial not begun."""
        row = self.db.execute("SELECT next_generation, population FROM ga_state WHERE trial = ?", (trial,)).fetchone()
        if row is None:
            return 0, None
        population = np.frombuffer(row[1], dtype="<f8").reshape(shape) if row[1] else None
        return int(row[0]), population

    @_guarded
    def generation(self, trial: int, generation: int, n_genes: int, counts_shape: tuple[int, int],
                   n_extra: int) -> tuple[np.ndarray, Evaluated]:
        """One stored generation (`Run.generation` supplies the shapes).

        Args:
            trial: the trial, from 0.
            generation: the generation, from 0.
            n_genes: the genome layout's size.
            counts_shape: (phases, count columns).
            n_extra: the width of the world's extra columns.

        Returns:
            (genomes, results) in individual order.

        Raises:
            BaldwinError: no such generation, or stored values that fail their checks.
        """
        rows = self.db.execute(f"SELECT genome, {RESULT_COLUMNS} FROM individuals WHERE trial = ? AND generation = ? "
                               "ORDER BY idx", (trial, generation)).fetchall()
        if not rows:
            raise BaldwinError(f"{self.path}: trial {trial + 1} has no generation {generation + 1}")
        return _unpack(rows, n_genes, counts_shape, n_extra, self.path, "individuals",
                       [f"trial {trial + 1}, generation {generation + 1}, individual {i + 1}" for i in range(len(rows))])

    @_guarded
    def completed_generations(self, trial: int) -> int:
        """How many generations of `trial` (from 0) are stored."""
        return self.db.execute("SELECT COUNT(*) FROM generations WHERE trial = ?", (trial,)).fetchone()[0]

    # --- the test protocol (4.2.1) ---------------------------------------------------------

    @_guarded
    def test_seeds(self, wanted: list[int] | None) -> list[int]:
        """The run's test seeds: recorded by the first test run, then required to match
        (`None` only reads them)."""
        row = self.db.execute("SELECT value FROM meta WHERE key = 'test_seeds'").fetchone()
        if row is None and wanted is None:
            raise BaldwinError(f"{self.path.parent} has not been tested yet: run `baldwin test` first")
        if row is None:
            with self._writing():
                self.db.execute("INSERT INTO meta VALUES ('test_seeds', ?)", (json.dumps(wanted),))
            return wanted
        recorded = json.loads(row[0])
        if wanted is not None and recorded != wanted:
            raise BaldwinError(f"{self.path.parent} was tested on seeds {seed_text(recorded)}, not {seed_text(wanted)}: "
                               "rerun with the same --seeds or evolve into a new --out")
        return recorded

    @_guarded
    def tested(self) -> set[tuple[int, str, int]]:
        """The (trial, cohort, seed) of every stored test lifetime."""
        return set(self.db.execute("SELECT trial, cohort, seed FROM tests"))

    @_guarded
    def commit_tests(self, trial: int, cohort: str, generation: int, genome: np.ndarray, seeds: list[int],
                     result: Evaluated) -> None:
        rows = [(trial, cohort, seed, generation, genome.astype("<f8").tobytes(), *_result_row(result, i))
                for i, seed in enumerate(seeds)]
        with self._writing():
            self.db.executemany("INSERT INTO tests VALUES (?,?,?,?,?,?,?,?,?,?,?,?)", rows)

    @_guarded
    def tests(self, n_genes: int, counts_shape: tuple[int, int], n_extra: int) -> tuple[list[tuple], np.ndarray, Evaluated]:
        """Every stored test lifetime.

        Args:
            n_genes: the genome layout's size.
            counts_shape: (phases, count columns).
            n_extra: the width of the world's extra columns.

        Returns:
            (keys, genomes, results): one (trial, cohort, seed, generation) key per lifetime
            (trial and generation from 0, cohort `first` or `last`), ordered by trial, cohort
            and seed, with the elite's genome and its result in the same order.
        """
        rows = self.db.execute(f"SELECT trial, cohort, seed, generation, genome, {RESULT_COLUMNS} FROM tests "
                               "ORDER BY trial, cohort, seed").fetchall()
        keys = [tuple(r[:4]) for r in rows]
        genomes, result = _unpack([r[4:] for r in rows], n_genes, counts_shape, n_extra, self.path, "tests",
                                  [f"trial {t + 1}, {cohort} elite, seed {seed}" for t, cohort, seed, _ in keys])
        return keys, genomes, result

    @_guarded
    def generation_rows(self) -> list[tuple]:
        return self.db.execute(
            "SELECT trial, generation, max_fitness, mean_fitness, min_fitness, success_rate FROM generations "
            "ORDER BY trial, generation").fetchall()

    def write_generations_csv(self, directory: Path) -> Path:
        """DIR/generations.csv from the store (trials and generations numbered from 1), atomically."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(CSV_COLUMNS)
        for trial, generation, *values in self.generation_rows():
            writer.writerow([trial + 1, generation + 1, *(repr(float(v)) for v in values)])
        return write_atomically(Path(directory) / GENERATIONS_CSV, buffer.getvalue())


def _result_row(result: Evaluated, i: int) -> tuple:
    return (float(result.fitness[i]), float(result.survived[i]), int(result.non_finite[i]), float(result.ticks[i]),
            float(result.mean_energy[i]), result.counts[i].astype("<i8").tobytes(), result.extra[i].astype("<f8").tobytes())


def _unpack(rows: list, n_genes: int, counts_shape: tuple[int, int], n_extra: int, path: Path, table: str,
            where: list[str]) -> tuple[np.ndarray, Evaluated]:
    """(genome, fitness, survived, non_finite, ticks, mean_energy, counts, extra) rows -> arrays, each value
    checked on read (a store without its seal may have been edited by another tool): a bad one is refused
    with its table, row and value named, before anything is derived from it."""
    try:
        genomes, result = _arrays(rows, n_genes, counts_shape, n_extra)
    except (TypeError, ValueError):
        i = next((i for i, row in enumerate(rows) if not _converts(row, n_genes, counts_shape, n_extra)), None)
        raise _edited(path, table, where[i] if i is not None else None, "a value of the wrong shape or type") from None
    n = len(rows)
    checks = {"fitness": (result.fitness, -1e300, 1e300), "survived": (result.survived, 0.0, 1.0),
              "ticks": (result.ticks, 0.0, 1e300), "mean_energy": (result.mean_energy, 0.0, 1.0 + 1e-9)}
    for name, (values, low, high) in checks.items():
        bad = ~np.isfinite(values) | (values < low) | (values > high)
        if bad.any():
            i = int(np.argmax(bad))
            raise _edited(path, table, where[i], f"{name} = {float(values[i])!r} is impossible")
    for name, bad in (("a genome", ~np.isfinite(genomes).all(axis=1)),
                      ("a count", (result.counts.reshape(n, -1) < 0).any(axis=1)),
                      ("a scenario value (a score, a phase's energy)", ~np.isfinite(result.extra).all(axis=1))):
        if bad.any():
            raise _edited(path, table, where[int(np.argmax(bad))], f"{name} is impossible")
    return genomes, result


def _edited(path: Path, table: str, row: str | None, what: str) -> BaldwinError:
    """A stored value refused on read, with its table and row (when known) named."""
    return BaldwinError(f"{path}: table {table}{f', {row}' if row else ''}: {what} (a store edited by another tool?); "
                        "evolve or test into a new --out")


def _arrays(rows: list, n_genes: int, counts_shape: tuple[int, int], n_extra: int) -> tuple[np.ndarray, Evaluated]:
    """Stored lifetime rows as arrays (TypeError or ValueError where a value has the wrong type or size)."""
    n = len(rows)
    genomes = np.array([np.frombuffer(r[0], dtype="<f8") for r in rows]).reshape(n, n_genes)
    return genomes, Evaluated(
        fitness=np.array([r[1] for r in rows], dtype=float),
        survived=np.array([r[2] for r in rows], dtype=float),
        non_finite=np.array([bool(r[3]) for r in rows], dtype=bool),
        ticks=np.array([r[4] for r in rows], dtype=float),
        mean_energy=np.array([r[5] for r in rows], dtype=float),
        counts=np.array([np.frombuffer(r[6], dtype="<i8") for r in rows]).reshape(n, *counts_shape),
        extra=np.array([np.frombuffer(r[7], dtype="<f8") for r in rows]).reshape(n, n_extra),
        robot_ticks=0,
    )


def _converts(row: tuple, n_genes: int, counts_shape: tuple[int, int], n_extra: int) -> bool:
    try:
        _arrays([row], n_genes, counts_shape, n_extra)
    except (TypeError, ValueError):
        return False
    return True


def discard_unbegun(directory: Path) -> None:
    """Clear a directory a refused command made of what it left there without results: SQLite
    files that hold no table (with SQLite's journals of them), then the lock file no process holds."""
    try:
        empty = [path for path in Path(directory).glob("*.sqlite") if is_empty(path)]
        for path in empty:
            for file in (path, *(path.with_name(path.name + suffix) for suffix in JOURNALS)):
                file.unlink(missing_ok=True)
    except OSError:
        return
    discard_unheld(directory)


def seed_text(seeds: list[int]) -> str:
    """A sorted list of seeds as `--seeds` reads it: '1000-1029', or '1000,1005' where it is no range."""
    if seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}"
    return ",".join(map(str, seeds))


class _transaction:
    def __init__(self, db: sqlite3.Connection):
        self.db = db

    def __enter__(self):
        self.db.execute("BEGIN IMMEDIATE")
        return self.db

    def __exit__(self, kind, value, traceback):
        if kind is None:
            self.db.execute("COMMIT")
        elif self.db.in_transaction:  # SQLite may have rolled back already (a full disk)
            self.db.execute("ROLLBACK")
        return False
