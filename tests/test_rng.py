"""The shared SplitMix64 stream: compiled and vectorised forms agree; keys are stable."""

import numba
import numpy as np

from baldwin import rng


@numba.njit
def draw(key, n):
    state = np.empty(1, dtype=np.uint64)
    state[0] = key
    out = np.empty(n)
    for i in range(n):
        out[i] = rng.next_uniform(state)
    return out


def test_compiled_and_vectorised_streams_agree():
    key = rng.derive_key(12345, "a", 7)
    assert np.array_equal(draw(np.uint64(key), 1000), rng.uniforms(key, 1000))
    assert np.array_equal(rng.uniforms(key, 10, start=990), rng.uniforms(key, 1000)[990:])


def test_splitmix64_reference_values():
    # first outputs of SplitMix64 seeded with 0 (Vigna's reference implementation)
    z = rng.mix64(rng.GOLDEN_GAMMA)
    assert z == 0xE220A8397B1DCDAF


def test_keys_differ_by_every_part_and_order():
    keys = {rng.derive_key(1, 2), rng.derive_key(2, 1), rng.derive_key(1, 3), rng.derive_key(1), rng.derive_key(1, 2, 0)}
    assert len(keys) == 5


def test_uniforms_in_unit_interval_and_normals_moments():
    u = rng.uniforms(99, 100_000)
    assert u.min() >= 0.0 and u.max() < 1.0 and abs(u.mean() - 0.5) < 0.01
    z = rng.normals(99, 100_000)
    assert abs(z.mean()) < 0.02 and abs(z.std() - 1.0) < 0.02


def test_vectorised_stream_keys_match_derive_key():
    seeds = np.array([0, 1, 1000, 2**40 + 7, 2**63 - 1], dtype=np.uint64)
    for stream in (rng.STREAM_ARENA, rng.STREAM_POLICY):
        assert rng.stream_keys(seeds, stream).tolist() == [rng.stream_key(int(s), stream) for s in seeds]
