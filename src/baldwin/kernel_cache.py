"""Where numba caches the compiled kernels: a directory named by a digest of every source file the
kernels compile, so an edited file can never run a stale kernel.

numba keys a cached function by its own file alone: a kernel that inlines a function from another
file (every lifetime kernel does: sim/, learn/, rng.py) would load its old machine code after that
file changed. Here every file of the kernel packages goes into the directory's name, so any edit
starts an empty cache (the next run compiles) and the old directory is left for the old sources.

The directory is `$NUMBA_CACHE_DIR/baldwin-kernels-<digest>` when NUMBA_CACHE_DIR is set, else
`$XDG_CACHE_HOME/baldwin/numba/baldwin-kernels-<digest>` (`~/.cache` by default). It is exported in
NUMBA_CACHE_DIR, so helper processes (compile-ahead, replay workers, Ray's local workers) share it.
numba picks a function's cache directory when the function is defined: one defined before
`import baldwin` keeps the directory it had.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
KERNEL_SOURCES = ("sim", "learn", "config", "rng.py", "fitness.py", "errors.py")
"""What the kernels compile or read as constants, relative to the package."""
PREFIX = "baldwin-kernels-"


def source_digest(root: Path = PACKAGE) -> str:
    """A digest of every .py file of KERNEL_SOURCES under `root`: their paths and their bytes."""
    digest = hashlib.sha256()
    for name in KERNEL_SOURCES:
        path = root / name
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for file in files:
            digest.update(str(file.relative_to(root)).encode())
            digest.update(b"\0")
            digest.update(file.read_bytes())
            digest.update(b"\0")
    return digest.hexdigest()[:16]


def cache_directory(environ=os.environ, root: Path = PACKAGE) -> Path:
    """The kernel cache of these sources (see the module docstring)."""
    given = environ.get("NUMBA_CACHE_DIR")
    if given and Path(given).name.startswith(PREFIX):  # set by the process that started this one
        base = Path(given).parent
    elif given:
        base = Path(given)
    else:
        base = Path(environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "baldwin" / "numba"
    return base / f"{PREFIX}{source_digest(root)}"


def use_kernel_cache() -> Path:
    """Point numba's cache at `cache_directory()` (before any kernel is defined) and export it."""
    directory = cache_directory()
    os.environ["NUMBA_CACHE_DIR"] = str(directory)
    if "numba" in sys.modules:  # numba read its configuration already
        sys.modules["numba"].config.CACHE_DIR = str(directory)
    return directory
