"""Opening a SQLite file safely: checked before use, read-only readers, one-line errors.

A file is checked through a read-only connection before anything may write to it, so a corrupt or
foreign file is refused and left exactly as found. Two checks, both cheap next to a run:

- SQLite's `PRAGMA quick_check` finds a damaged page structure;
- the seal: a writer that closes cleanly records the SHA-256 of the finished file beside it
  (`store.sqlite.sha256`, the format of `sha256sum`, so `sha256sum -c` checks it too), and drops the
  seal before it writes again. Damage inside stored values, which quick_check cannot see, breaks the
  seal. A writer killed mid-run leaves no seal; the next clean close writes one.

Readers open with the URI `mode=ro` (and `immutable=1` on read-only media, where a file left in
WAL mode could not be read otherwise): they never write, not even the schema.
"""

from __future__ import annotations

import hashlib
import os
import sqlite3
from pathlib import Path
from urllib.parse import quote

from baldwin.errors import BaldwinError, is_a_directory
from baldwin.store.files import write_atomically

SEAL_SUFFIX = ".sha256"
JOURNALS = ("-journal", "-wal", "-shm")
"""The files SQLite keeps beside a database while it writes."""


def sqlite_problem(path: Path, err: sqlite3.DatabaseError) -> BaldwinError:
    """One line for a SQLite failure, saying what to do about it (a directory where SQLite needs a
    file is said as such, not as the disk fault SQLite reports)."""
    path = Path(path)
    if path.is_dir():
        return is_a_directory(path)
    for journal in (path.with_name(path.name + suffix) for suffix in JOURNALS):
        if journal.is_dir():
            return BaldwinError(f"{journal} is a directory, where SQLite needs a file (the journal of {path.name}): "
                                "move it out of the way and rerun")
    text = str(err)
    if "full" in text or "disk I/O error" in text:
        cause = "" if "full" in text else " (a full or failing disk?)"
        return BaldwinError(f"{path}: {text}{cause}: free some space and rerun the same command (it resumes from "
                            "the last stored step)")
    if "malformed" in text or "not a database" in text:
        return BaldwinError(f"{path} is not a valid baldwin store ({text}); it is left as found: restore it from a "
                            "copy or choose a new --out")
    if "readonly" in text or "read-only" in text:
        return BaldwinError(f"{path}: {text}: this command writes into the run directory; use a writable copy")
    return BaldwinError(f"{path}: SQLite error: {text}")


def seal_path(path: Path) -> Path:
    return path.with_name(path.name + SEAL_SUFFIX)


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def seal(path: Path) -> None:
    """Record the finished file's digest beside it."""
    write_atomically(seal_path(path), f"{_sha256(path)}  {path.name}\n")


def unseal(path: Path) -> None:
    """Drop the seal before writing (a killed writer must not leave a stale one)."""
    try:
        seal_path(path).unlink(missing_ok=True)
    except OSError as err:
        raise BaldwinError(f"cannot remove {seal_path(path)}: {err.strerror}") from None


def _check_seal(path: Path) -> None:
    try:
        recorded = seal_path(path).read_text("ascii").split()[0]
        actual = _sha256(path)
    except FileNotFoundError:
        return  # unsealed: being written, or its writer was killed
    except (OSError, UnicodeDecodeError, IndexError):
        recorded, actual = "unreadable", ""
    if recorded != actual and seal_path(path).exists():  # (a writer that just began has dropped the seal)
        raise BaldwinError(f"{path} does not match its seal {seal_path(path).name} (damaged, or changed outside "
                           "baldwin); it is left as found: restore it from a copy or choose a new --out")


def _text(raw: bytes) -> str:
    """TEXT values: a damaged one is a database error, like any other damage."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise sqlite3.DatabaseError("malformed text (not UTF-8)") from None


def _connect(target: str, **kwargs) -> sqlite3.Connection:
    db = sqlite3.connect(target, isolation_level=None, **kwargs)
    db.text_factory = _text
    return db


def _reader(path: Path) -> sqlite3.Connection:
    uri = f"file:{quote(str(path.resolve()))}"
    db = _connect(f"{uri}?mode=ro", uri=True)
    try:
        db.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()
        return db
    except UnicodeDecodeError:  # (Python decoding SQLite's message about a damaged schema)
        db.close()
        raise sqlite3.DatabaseError("malformed database schema (text that is not UTF-8)") from None
    except sqlite3.OperationalError:
        db.close()
        if os.access(path.parent, os.W_OK):
            raise
    return _connect(f"{uri}?immutable=1", uri=True)


def is_empty(path: Path) -> bool:
    """No file, or an unsealed SQLite file without a table (what a writer killed before its first
    commit leaves; SQLite also reads a file of a few bytes so)."""
    if not path.exists():
        return True
    if seal_path(path).exists():
        return False
    try:
        db = _reader(path)
        try:
            return db.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()[0] == 0
        finally:
            db.close()
    except sqlite3.DatabaseError:
        return False


def checked_reader(path: Path) -> sqlite3.Connection:
    """A read-only connection to a file that keeps its seal and passes SQLite's quick_check."""
    _check_seal(path)
    try:
        db = _reader(path)
    except sqlite3.DatabaseError as err:
        raise sqlite_problem(path, err) from None
    try:
        verdict = db.execute("PRAGMA quick_check").fetchall()
    except sqlite3.DatabaseError as err:
        db.close()
        raise sqlite_problem(path, err) from None
    if verdict != [("ok",)]:
        db.close()
        raise BaldwinError(f"{path} is corrupt (SQLite quick_check: {verdict[0][0]}); it is left as found: "
                           "restore it from a copy or choose a new --out")
    return db


def writer(path: Path) -> sqlite3.Connection:
    """A connection that may write; it changes nothing until `begin_writing` (so a writer refused
    after opening, or with nothing to do, leaves the file as found)."""
    try:
        return _connect(str(path))
    except sqlite3.DatabaseError as err:
        raise sqlite_problem(path, err) from None


def begin_writing(db: sqlite3.Connection, path: Path) -> None:
    """Before the first write: drop the seal, and write with a WAL journal (readers keep reading)."""
    unseal(path)
    try:
        db.execute("PRAGMA journal_mode=WAL")
        db.execute("PRAGMA synchronous=NORMAL")
    except sqlite3.DatabaseError as err:
        raise sqlite_problem(path, err) from None


def close_writer(db: sqlite3.Connection, path: Path) -> None:
    """After writing: return the file to a rollback journal (one self-contained file) and seal it;
    while another process reads it the switch waits at most briefly, and the file stays in WAL mode,
    unsealed."""
    try:
        db.execute("PRAGMA busy_timeout = 100")
        finished = db.execute("PRAGMA journal_mode = DELETE").fetchone()[0] == "delete"
    except sqlite3.DatabaseError:
        finished = False
    db.close()
    if finished:
        try:
            seal(path)
        except BaldwinError:  # (a full disk, say) the store stays unsealed, as after a crash
            pass
