"""The world functions run by the Python interpreter: the kernels' own source, not compiled.

numba compiles a world's functions in tens of seconds on first use; the interpreter runs the same
source at once. The Gymnasium environments answer their first decisions this way while a helper
process compiles their kernels (envs/first_use.py). A kernel's `py_func` is its Python source, but
run as it is it would call the other kernels it names (compiling each) and read records by
attribute, which numba's records allow and numpy's structured scalars do not. So `interpreted`
rebuilds a function over a copy of its module's globals in which every kernel is its interpreted
twin, every package module a mirror of the same, and numpy makes structured arrays as record arrays
(whose elements take attributes); its arguments are handed over as record views. Arithmetic
is the same IEEE double arithmetic as the compiled code, and the state is the same memory: a world
started here and stepped by the kernel later goes on bit for bit (tests/test_interpreted.py compares
whole lives of every shipped task). numba's numpy error model is kept: overflow, division by zero and
invalid operations give inf, nan or wrapped integers without a warning.
"""

from __future__ import annotations

import functools
import types
from typing import Any, Callable

import numpy as np
from numba.core.dispatcher import Dispatcher

_functions: dict[Any, Callable] = {}
"""A kernel's Python function -> its interpreted twin."""
_namespaces: dict[str, dict] = {}
"""A module's name -> the mirrored globals its interpreted functions run in."""


def interpreted(kernel: Dispatcher) -> Callable:
    """`kernel` run by the interpreter: same arguments, same results, same effects on its arrays."""
    function = _twin(kernel.py_func)

    @functools.wraps(kernel.py_func)
    def run(*args):
        with np.errstate(all="ignore"):
            result = function(*(_records(a) for a in args))
        return _plain(result)

    return run


def _records(value):
    """A structured array as a record array, a structured scalar as a record (the same memory both),
    anything else as it is."""
    if isinstance(value, np.ndarray) and value.dtype.names is not None and not isinstance(value, np.recarray):
        return value.view(np.recarray)
    if type(value) is np.void and value.dtype.names is not None:
        return _Record(value)
    return value


class _Record:
    """One element of a plain structured array whose fields read and write as attributes, as a numba
    record's do (numpy's structured scalar takes only `element["field"]`)."""

    __slots__ = ("_element",)

    def __init__(self, element: np.void):
        object.__setattr__(self, "_element", element)

    def __getattr__(self, name: str):
        return self._element[name]

    def __setattr__(self, name: str, value) -> None:
        self._element[name] = value

    def __getitem__(self, name: str):
        return self._element[name]

    def __setitem__(self, name: str, value) -> None:
        self._element[name] = value


def _plain(value):
    """A record array made here handed back as the plain structured array numpy users expect."""
    if isinstance(value, np.recarray):
        return value.view(np.ndarray).view(np.dtype((np.void, value.dtype)))
    if isinstance(value, tuple):
        return tuple(_plain(v) for v in value)
    return value


def _twin(function: Callable) -> Callable:
    twin = _functions.get(function)
    if twin is None:
        closure = None if function.__closure__ is None else tuple(
            types.CellType(_mirrored(cell.cell_contents)) for cell in function.__closure__)
        twin = types.FunctionType(function.__code__, _namespace(function.__globals__), function.__name__,
                                  function.__defaults__, closure)
        twin.__kwdefaults__ = function.__kwdefaults__
        _functions[function] = twin
    return twin


def _namespace(globals_: dict) -> dict:
    name = globals_["__name__"]
    namespace = _namespaces.get(name)
    if namespace is None:
        namespace = _namespaces[name] = {}  # registered before it is filled: modules import each other
        namespace.update({key: _mirrored(value) for key, value in globals_.items()})
    return namespace


def _mirrored(value):
    if isinstance(value, Dispatcher):
        return _twin(value.py_func)
    if value is np:
        return NUMPY
    if isinstance(value, types.ModuleType) and value.__name__.startswith("baldwin."):
        return _Mirror(value)
    return _records(value)


class _Mirror(types.ModuleType):
    """A package module whose kernels are their interpreted twins (looked up on first use)."""

    def __init__(self, module: types.ModuleType):
        super().__init__(module.__name__)
        self._module = module

    def __getattr__(self, name: str):
        value = _mirrored(getattr(self._module, name))
        setattr(self, name, value)
        return value


def _making_records(make: Callable) -> Callable:
    @functools.wraps(make)
    def made(*args, **kwargs):
        return _records(make(*args, **kwargs))

    return made


class _Numpy(types.ModuleType):
    """numpy, but the array constructors give record arrays for structured dtypes."""

    def __init__(self):
        super().__init__("numpy")
        for name in ("zeros", "empty", "ones", "full", "zeros_like", "empty_like", "ones_like", "full_like", "copy"):
            setattr(self, name, _making_records(getattr(np, name)))

    def __getattr__(self, name: str):
        return getattr(np, name)


NUMPY = _Numpy()
