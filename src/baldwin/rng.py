"""The one small RNG shared by kernels, the reference and seed derivation: SplitMix64.

SplitMix64 (Steele, Lea & Flood 2014) is a 64-bit counter generator: the state advances by a fixed odd
constant and each output is a bijective mix of the state. It is tiny, has no per-thread hidden state,
and its stream is defined by integer arithmetic alone, so the numba kernels, the plain-Python
reference and the GA draw bit-identical numbers on every platform and backend.

Seeds are never taken from a global RNG: every stream key is derived by hashing the integers that
name it (campaign seed, scenario, trial, generation, individual, stream id) with `derive_key`.
"""

from __future__ import annotations

import numba as nb
import numpy as np

MASK64 = (1 << 64) - 1
GOLDEN_GAMMA = 0x9E3779B97F4A7C15
_MIX1 = 0xBF58476D1CE4E5B9
_MIX2 = 0x94D049BB133111EB
UNIT_53 = 2.0**-53

# Stream ids: each lifetime draws its arena and its action samples from separate streams, so a change
# in how many layout numbers are drawn never shifts the action-sampling sequence.
STREAM_ARENA = 1
STREAM_POLICY = 2
# Streams of the optional world features (docs/scenarios.md: noise, fault, wander, maze, moving discs), each keyed
# from the arena stream's key by `sub_key`, so the arena and policy streams above never change.
STREAM_NOISE = 3
STREAM_FAULT = 4
STREAM_WANDER = 5
STREAM_MAZE = 6
STREAM_COMPANIONS = 7  # the other learners of an arena (docs/scenarios.md [robots]), from either key
STREAM_OBSTACLES = 8  # the moving discs' headings and turns (docs/scenarios.md [obstacles])


def mix64(z: int) -> int:
    """SplitMix64 output function: a bijection of 64-bit integers."""
    z &= MASK64
    z = ((z ^ (z >> 30)) * _MIX1) & MASK64
    z = ((z ^ (z >> 27)) * _MIX2) & MASK64
    return z ^ (z >> 31)


def derive_key(*parts: int | str) -> int:
    """Hash integers (and short strings such as a scenario id) into one 64-bit stream key."""
    key = 0
    for part in parts:
        if isinstance(part, str):
            part = int.from_bytes(part.encode("utf-8"), "little")
        if part < 0:
            raise ValueError(f"seed parts must be non-negative, got {part}")
        while True:  # fold integers wider than 64 bits
            key = mix64(key + GOLDEN_GAMMA + (part & MASK64))
            part >>= 64
            if part == 0:
                break
    return key


def stream_key(seed: int, stream: int) -> int:
    """Key of one named stream (`STREAM_ARENA`, `STREAM_POLICY`) of a simulation seed."""
    return derive_key(seed, stream)


def sub_key(key: int, stream: int) -> int:
    """Key of stream `stream` derived from another stream's key (the world's own option streams)."""
    return mix64((key + GOLDEN_GAMMA + stream) & MASK64)


def uniform_at(key: int, index: int) -> float:
    """Draw `index` (from 0) of the stream with initial state `key`: one value of `uniforms`."""
    return (mix64((key + (index + 1) * GOLDEN_GAMMA) & MASK64) >> 11) * UNIT_53


def _mix64_array(z: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore"):
        z = (z ^ (z >> np.uint64(30))) * np.uint64(_MIX1)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(_MIX2)
    return z ^ (z >> np.uint64(31))


def stream_keys(seeds: np.ndarray, stream: int) -> np.ndarray:
    """`stream_key` of many seeds below 2**64 at once (the same values, vectorised)."""
    gamma = np.uint64(GOLDEN_GAMMA)
    with np.errstate(over="ignore"):
        key = _mix64_array(np.asarray(seeds, dtype=np.uint64) + gamma)  # derive_key's first part
        return _mix64_array(key + gamma + np.uint64(stream))


def uniforms(key: int, n: int, start: int = 0) -> np.ndarray:
    """Draws start..start+n-1 of the SplitMix64 stream with initial state `key`, as floats in [0, 1).

    Vectorised counter form: draw i is mix64(key + (i + 1) * GOLDEN_GAMMA), identical to calling
    `next_uniform` i + 1 times on a state initialised to `key`.
    """
    counters = np.arange(start + 1, start + n + 1, dtype=np.uint64)
    with np.errstate(over="ignore"):
        z = np.uint64(key) + counters * np.uint64(GOLDEN_GAMMA)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(_MIX1)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(_MIX2)
        z = z ^ (z >> np.uint64(31))
    return (z >> np.uint64(11)).astype(np.float64) * UNIT_53


def normals(key: int, n: int, start: int = 0) -> np.ndarray:
    """n standard normal draws by Box-Muller on uniform pairs (2n uniforms from draw 2*start on)."""
    u = uniforms(key, 2 * n, 2 * start)
    u1 = 1.0 - u[0::2]  # in (0, 1], so log is finite
    u2 = u[1::2]
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


# --- compiled twins for the kernels (state is a uint64 array of length 1, advanced in place) ---

_GAMMA_U64 = np.uint64(GOLDEN_GAMMA)
_MIX1_U64 = np.uint64(_MIX1)
_MIX2_U64 = np.uint64(_MIX2)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)


@nb.njit(cache=True, error_model="numpy", inline="always")
def next_uniform(state):
    """Advance `state[0]` and return a float in [0, 1) (53 random bits)."""
    z = state[0] + _GAMMA_U64
    state[0] = z
    z = (z ^ (z >> _S30)) * _MIX1_U64
    z = (z ^ (z >> _S27)) * _MIX2_U64
    z = z ^ (z >> _S31)
    return np.float64(z >> _S11) * UNIT_53


@nb.njit(cache=True, error_model="numpy", inline="always")
def _mix(z):
    z = (z ^ (z >> _S30)) * _MIX1_U64
    z = (z ^ (z >> _S27)) * _MIX2_U64
    return z ^ (z >> _S31)


@nb.njit(cache=True, error_model="numpy", inline="always")
def sub_key_nb(key, stream):
    """`sub_key` in a kernel."""
    return _mix(np.uint64(key) + _GAMMA_U64 + np.uint64(stream))


@nb.njit(cache=True, error_model="numpy", inline="always")
def uniform_at_nb(key, index):
    """`uniform_at` in a kernel: counter-based, so a draw depends on its index only (not on how
    many draws ran before it)."""
    z = _mix(key + np.uint64(index + 1) * _GAMMA_U64)
    return np.float64(z >> _S11) * UNIT_53
