"""numba's kernel cache is keyed by every kernel source (baldwin/kernel_cache.py): editing a file a kernel
inlines from (numba itself would keep the old machine code) moves the cache to a new, empty directory."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numba

import baldwin
from baldwin.kernel_cache import PACKAGE, PREFIX, cache_directory, source_digest

SRC = Path(baldwin.__file__).resolve().parents[1]


def numba_cache_of(src: Path, **env: str) -> str:
    """numba's cache directory in a fresh interpreter that imports baldwin from `src`."""
    environ = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    done = subprocess.run([sys.executable, "-c", "import baldwin, numba; print(numba.config.CACHE_DIR)"],
                          capture_output=True, text=True, timeout=120,
                          env={**environ, "PYTHONPATH": str(src), **env})
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_this_process_caches_kernels_under_the_digest_of_their_sources():
    assert numba.config.CACHE_DIR == os.environ["NUMBA_CACHE_DIR"] == str(cache_directory())
    assert Path(numba.config.CACHE_DIR).name == PREFIX + source_digest()


def test_an_edited_inlined_source_moves_the_cache(tmp_path):
    """A copy of the package, then an edit of sim/sensing.py (inlined into every lifetime kernel):
    the new interpreter compiles into another directory; an edit outside the kernels does not."""
    copy = tmp_path / "src"
    shutil.copytree(SRC / "baldwin", copy / "baldwin", ignore=shutil.ignore_patterns("__pycache__"))
    xdg = str(tmp_path / "xdg")
    before = numba_cache_of(copy, XDG_CACHE_HOME=xdg)
    assert before == str(Path(xdg) / "baldwin" / "numba" / (PREFIX + source_digest(PACKAGE)))
    with (copy / "baldwin" / "cli" / "app.py").open("a") as app:
        app.write("\n# not a kernel source\n")
    assert numba_cache_of(copy, XDG_CACHE_HOME=xdg) == before
    with (copy / "baldwin" / "sim" / "sensing.py").open("a") as sensing:
        sensing.write("\n# an edit numba's own cache would not notice\n")
    after = numba_cache_of(copy, XDG_CACHE_HOME=xdg)
    assert after != before and Path(after).parent == Path(before).parent


def test_a_given_numba_cache_dir_holds_the_digest_directory_once(tmp_path):
    inside = cache_directory({"NUMBA_CACHE_DIR": str(tmp_path)})
    assert inside == tmp_path / (PREFIX + source_digest())
    assert cache_directory({"NUMBA_CACHE_DIR": str(inside)}) == inside  # a helper process started by this one
