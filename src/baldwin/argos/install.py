"""Find an ARGoS3 install and build the integration (integrations/argos3) against it, once per
install and source version."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from baldwin.errors import BaldwinError

SOURCE = Path(__file__).resolve().parents[3] / "integrations" / "argos3"
"""The integration's C++ sources (CMake), beside the package in a checkout."""
LIBRARY = "libbaldwin_argos3.so"
HOW_TO_GET = "build it with `bash integrations/argos3/build_argos3.sh SRC PREFIX` (docs/argos.md) and pass --argos PREFIX"


@dataclass(frozen=True)
class Argos:
    """An ARGoS3 install and the integration built against it."""

    prefix: Path
    library: Path

    @property
    def executable(self) -> Path:
        return self.prefix / "bin" / "argos3"

    def environment(self) -> dict[str, str]:
        """The environment `argos3` needs to find its own plugins."""
        plugins = str(self.prefix / "lib" / "argos3")
        env = dict(os.environ)
        env["ARGOS_PLUGIN_PATH"] = plugins
        env["LD_LIBRARY_PATH"] = plugins + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
        return env


def find_prefix(prefix: str | Path | None = None) -> Path:
    """The ARGoS3 install: `prefix` (--argos), else $ARGOS3_PREFIX, else the `argos3` on PATH."""
    if prefix is None:
        prefix = os.environ.get("ARGOS3_PREFIX") or None
    if prefix is None:
        found = shutil.which("argos3")
        if found is None:
            raise BaldwinError(f"ARGoS3 not found (no --argos, no ARGOS3_PREFIX, no argos3 on PATH): {HOW_TO_GET}")
        prefix = Path(found).resolve().parents[1]
    prefix = Path(prefix).expanduser().resolve()
    if not (prefix / "share" / "argos3" / "cmake").is_dir() or not (prefix / "bin" / "argos3").is_file():
        raise BaldwinError(f"{prefix} is not an ARGoS3 install (it needs bin/argos3 and share/argos3/cmake): {HOW_TO_GET}")
    return prefix


def source_digest() -> str:
    """A digest of the integration's sources: a change rebuilds it."""
    digest = hashlib.sha256()
    for path in sorted(SOURCE.rglob("*")):
        if path.is_file() and path.suffix in {".cpp", ".h", ".hpp", ".txt"}:
            digest.update(str(path.relative_to(SOURCE)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "baldwin" / "argos3"


def build(prefix: str | Path | None = None, quiet: bool = True) -> Argos:
    """The integration built against the ARGoS3 install (cached per install and source digest)."""
    prefix = find_prefix(prefix)
    if not (SOURCE / "CMakeLists.txt").is_file():
        raise BaldwinError(f"the ARGoS3 integration's sources are not at {SOURCE}: run from a checkout of the repository")
    for tool in ("cmake", "g++"):
        if shutil.which(tool) is None:
            raise BaldwinError(f"building the ARGoS3 integration needs {tool}: apt-get install cmake g++")
    key = hashlib.sha256(f"{prefix}\0{source_digest()}".encode()).hexdigest()[:16]
    out = cache_dir() / key
    library = out / LIBRARY
    if library.is_file():
        return Argos(prefix, library)
    tmp = out.with_name(out.name + f".tmp{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    steps = [["cmake", "-S", str(SOURCE), "-B", str(tmp), f"-DARGOS3_PREFIX={prefix}", "-DCMAKE_BUILD_TYPE=Release"],
             ["cmake", "--build", str(tmp), "--parallel", str(os.cpu_count() or 1)]]
    for step in steps:
        done = subprocess.run(step, capture_output=True, text=True)
        if done.returncode != 0:
            lines = [line for line in (done.stdout + done.stderr).splitlines() if "error" in line.lower()]
            raise BaldwinError(f"building the ARGoS3 integration failed: {(lines or ['(no error line)'])[0].strip()}")
    built = tmp / LIBRARY
    if not built.is_file():
        raise BaldwinError(f"building the ARGoS3 integration made no {LIBRARY} in {tmp}")
    out.mkdir(parents=True, exist_ok=True)
    os.replace(built, library)
    shutil.rmtree(tmp, ignore_errors=True)
    return Argos(prefix, library)
