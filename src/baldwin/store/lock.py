"""One owner per run directory: an OS file lock (flock, via the `filelock` library) held while a
command writes into it.

The kernel releases the lock when its holder exits, however it exits, so a lock left by a killed
process is free at once and the next command takes it over. Beside the lock, the holder records who
it is (pid, host, start time, command) so a refused command can name it. The lock file itself stays
in place: deleting it would let two processes lock two different files of the same name.
"""

from __future__ import annotations

import json
import os
import socket
from datetime import datetime, timezone
from pathlib import Path

from filelock import FileLock, Timeout

from baldwin.errors import BaldwinError, os_problem
from baldwin.store.files import write_atomically

LOCK_NAME = ".baldwin.lock"
OWNER_NAME = ".baldwin.owner.json"
FILES = (LOCK_NAME, OWNER_NAME)
"""Bookkeeping files of a run directory (not results)."""


def _holder(directory: Path) -> str:
    try:
        owner = json.loads((directory / OWNER_NAME).read_text("utf-8"))
        return f"pid {int(owner['pid'])} on {owner['host']} (`baldwin {owner['command']}`, started {owner['started']})"
    except (OSError, ValueError, KeyError, TypeError):
        return "another process (it has not recorded itself yet)"


def discard_unheld(directory: Path) -> None:
    """Remove the lock file of a directory that holds nothing else and whose lock no process holds
    (what a command refused at its start leaves); taken first, so that no owner loses its lock."""
    path = Path(directory) / LOCK_NAME
    try:
        if [entry.name for entry in Path(directory).iterdir()] != [LOCK_NAME]:
            return
        lock = FileLock(str(path), timeout=0)
        lock.acquire()
    except (OSError, Timeout):
        return
    try:
        path.unlink(missing_ok=True)
    except OSError:
        pass
    finally:
        lock.release()


class RunLock:
    """The owner lock of one run directory; `command` names what the holder does, for messages."""

    def __init__(self, directory: Path, command: str):
        self.directory = Path(directory)
        self.command = command
        self._lock = FileLock(str(self.directory / LOCK_NAME), timeout=0)

    def acquire(self) -> "RunLock":
        try:
            self._lock.acquire()
        except Timeout:
            raise BaldwinError(f"{self.directory} is in use by {_holder(self.directory)}: wait for it to finish "
                               "or stop it, then rerun") from None
        except OSError as err:
            raise BaldwinError(f"{os_problem('lock', self.directory, err)}; `baldwin {self.command}` writes into "
                               "the run directory, so it needs one it may write to") from None
        started = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
        owner = {"pid": os.getpid(), "host": socket.gethostname(), "started": started, "command": self.command}
        try:
            write_atomically(self.directory / OWNER_NAME, json.dumps(owner))
        except BaldwinError:
            self._lock.release()
            raise
        return self

    def release(self) -> None:
        if not self._lock.is_locked:
            return
        try:  # before the release: the next owner writes its own record
            (self.directory / OWNER_NAME).unlink(missing_ok=True)
        except OSError:
            pass
        finally:
            self._lock.release()
