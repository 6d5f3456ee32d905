"""Up-front bounds on what one request may cost, so a typo cannot exhaust the machine.

A request (a population, a range of test seeds, a trace) estimates its memory before anything is
allocated or written; beyond the limit it is refused with the estimate and the limit. The limit is
half of the machine's memory (or of the container's cgroup limit), or BALDWIN_MEMORY_LIMIT_MB.
"""

from __future__ import annotations

import os
from pathlib import Path

from baldwin.errors import BaldwinError

FALLBACK_LIMIT_BYTES = 4 * 2**30


def _machine_bytes() -> int | None:
    try:
        total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not a POSIX system
        total = None
    try:  # cgroup v2: "max" or a byte count
        cgroup = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        if cgroup.isdigit():
            total = min(total or int(cgroup), int(cgroup))
    except OSError:
        pass
    return total


def memory_limit_bytes() -> int:
    configured = os.environ.get("BALDWIN_MEMORY_LIMIT_MB", "")
    if configured.isascii() and configured.isdigit() and int(configured) > 0:
        return int(configured) * 2**20
    total = _machine_bytes()
    return total // 2 if total else FALLBACK_LIMIT_BYTES


def size_text(n_bytes: float) -> str:
    for unit, scale in (("EB", 2**60), ("PB", 2**50), ("TB", 2**40), ("GB", 2**30), ("MB", 2**20)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:,.1f} {unit}"
    return f"{n_bytes / 2**10:,.1f} KB"


def require_memory(what: str, n_bytes: float, fix: str) -> None:
    """Refuse `what` if its estimated memory exceeds the limit; `fix` says what to ask instead."""
    limit = memory_limit_bytes()
    if n_bytes > limit:
        raise BaldwinError(f"{what} needs about {size_text(n_bytes)} of memory, more than the limit of "
                           f"{size_text(limit)}: {fix}")
