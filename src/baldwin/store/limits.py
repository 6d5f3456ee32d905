"""Up-front bounds on what one request may cost, so a typo cannot exhaust the machine.

A request (a population, a range of test seeds, a trace) estimates its memory before anything is
allocated or written; beyond the limit it is refused with the estimate and the limit. The limit is
half of the machine's memory (or of the container's cgroup limit), or BALDWIN_MEMORY_LIMIT_MB, and
never more than this process may really still take: the smallest of what its address-space limit
(RLIMIT_AS, `ulimit -v`) leaves beside what it maps already, what its cgroup's `memory.max` leaves
beside the cgroup's use, and the machine's MemAvailable.
"""

from __future__ import annotations

import os
from pathlib import Path

from baldwin.errors import BaldwinError

FALLBACK_LIMIT_BYTES = 4 * 2**30
CGROUP = Path("/sys/fs/cgroup")
"""Where cgroup v2 states this process's memory limit (memory.max) and use (memory.current)."""
PROC = Path("/proc")


def _read_int(path: Path) -> int | None:
    """The integer a kernel file holds, or None where it holds none ('max') or cannot be read."""
    try:
        text = path.read_text().split()[0]
    except (OSError, IndexError, UnicodeDecodeError):
        return None
    return int(text) if text.isdigit() else None


def _machine_bytes() -> int | None:
    try:
        total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not a POSIX system
        total = None
    cgroup = _read_int(CGROUP / "memory.max")
    if cgroup is not None:
        total = min(total or cgroup, cgroup)
    return total


def _meminfo_available() -> int | None:
    try:
        for line in (PROC / "meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _address_space_left() -> int | None:
    """What RLIMIT_AS (`ulimit -v`) leaves beside the address space this process maps already."""
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError):  # pragma: no cover - not a POSIX system
        return None
    if soft == resource.RLIM_INFINITY or soft < 0:
        return None
    mapped = _read_int(PROC / "self" / "statm")
    return max(soft - (mapped or 0) * os.sysconf("SC_PAGE_SIZE"), 0)


def usable_bytes() -> int | None:
    """The memory this process may really still take, the smallest bound the system states (None where
    it states none): its address-space limit, its cgroup's limit, the machine's available memory."""
    cgroup_max = _read_int(CGROUP / "memory.max")
    cgroup_left = None if cgroup_max is None else max(cgroup_max - (_read_int(CGROUP / "memory.current") or 0), 0)
    bounds = [b for b in (_address_space_left(), cgroup_left, _meminfo_available()) if b is not None]
    return min(bounds) if bounds else None


def memory_limit_bytes() -> int:
    configured = os.environ.get("BALDWIN_MEMORY_LIMIT_MB", "")
    if configured.isascii() and configured.isdigit() and int(configured) > 0:
        limit = int(configured) * 2**20
    else:
        total = _machine_bytes()
        limit = total // 2 if total else FALLBACK_LIMIT_BYTES
    usable = usable_bytes()
    return limit if usable is None else min(limit, usable)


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
