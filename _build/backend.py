"""setuptools' build backend, plus one file in every wheel it builds (regular and editable): the
startup file `baldwin_erl-gymnasium.pth`, which registers baldwin's Gymnasium ids in every fresh
interpreter without importing baldwin (src/baldwin/envs/registration.py says why and how)."""

from __future__ import annotations

import base64
import hashlib
import zipfile
from pathlib import Path

from setuptools import build_meta as _setuptools
from setuptools.build_meta import *  # noqa: F401,F403  (every hook not redefined here)

PTH_NAME = "baldwin_erl-gymnasium.pth"
# one line, executed by `site` at start-up; it loads envs/registration.py alone (not the baldwin
# package, which would import gymnasium in every interpreter) and never fails the start-up
PTH_LINE = ("import sys; exec(\"try:\\n import importlib.util as u, os\\n s = u.find_spec('baldwin')\\n"
            " f = os.path.join(os.path.dirname(s.origin), 'envs', 'registration.py')\\n"
            " m = u.module_from_spec(u.spec_from_file_location('baldwin_erl_gymnasium_hook', f))\\n"
            " m.__spec__.loader.exec_module(m)\\n m.install_hook()\\nexcept Exception:\\n pass\\n\")\n")


def _record_line(name: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}\n"


def _add_pth(wheel: Path) -> None:
    """Rewrite the wheel with the startup file at its root and its line in RECORD."""
    data = PTH_LINE.encode()
    rewritten = wheel.with_suffix(".tmp")
    with zipfile.ZipFile(wheel) as src, zipfile.ZipFile(rewritten, "w", zipfile.ZIP_DEFLATED) as out:
        for item in src.infolist():
            content = src.read(item.filename)
            if item.filename.endswith(".dist-info/RECORD"):
                content += _record_line(PTH_NAME, data).encode()
            out.writestr(item, content)
        if PTH_NAME not in src.namelist():
            out.writestr(PTH_NAME, data)
    rewritten.replace(wheel)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    name = _setuptools.build_wheel(wheel_directory, config_settings, metadata_directory)
    _add_pth(Path(wheel_directory) / name)
    return name


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    name = _setuptools.build_editable(wheel_directory, config_settings, metadata_directory)
    _add_pth(Path(wheel_directory) / name)
    return name
