"""Softmax action selection and the piecewise-linear beta schedule (eq. 3.1; learn/policy.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baldwin.learn.policy import modulated_beta, sample, softmax


def run_softmax(logits, beta, start=0, stop=None):
    logits = np.asarray(logits, dtype=np.float64)
    stop = logits.shape[0] if stop is None else stop
    probs = np.full(logits.shape[0], -7.0)
    ok = softmax(logits, beta, probs, start, stop)
    return bool(ok), probs


# --- softmax ------------------------------------------------------------------------------------


def test_softmax_matches_the_formula():
    logits = np.array([0.3, -1.2, 2.0])
    ok, probs = run_softmax(logits, 1.7)
    e = np.exp(1.7 * logits)
    assert ok
    np.testing.assert_allclose(probs, e / e.sum(), rtol=0, atol=1e-15)
    assert probs.sum() == pytest.approx(1.0, abs=1e-15)


@pytest.mark.parametrize(
    "logits, expected",
    [
        ([1e6, -1e6, 0.0], [1.0, 0.0, 0.0]),
        ([-1e6, -1e6, -1e6], [1 / 3, 1 / 3, 1 / 3]),
        ([1e6, 1e6, -1e6], [0.5, 0.5, 0.0]),
        ([-1e6, 1e6, -1e6], [0.0, 1.0, 0.0]),
    ],
)
def test_softmax_is_stable_at_extreme_logits(logits, expected):
    ok, probs = run_softmax(logits, 15.0)
    assert ok
    assert np.isfinite(probs).all()
    assert probs.sum() == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(probs, expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    "logits, beta",
    [
        ([math.nan, 0.0, 1.0], 1.0),
        ([0.0, math.nan, 1.0], 15.0),
        ([math.inf, 0.0, 1.0], 1.0),
        ([0.0, 1.0, math.inf], 15.0),
        ([-math.inf, -math.inf, -math.inf], 1.0),
        ([math.inf, math.inf, math.inf], 1.0),
        ([1e308, 0.0, 0.0], 15.0),  # beta * logit overflows
        ([0.5, 0.0, 1.0], math.nan),
        ([0.5, 0.0, 1.0], math.inf),
    ],
)
def test_softmax_rejects_non_finite_inputs(logits, beta):
    ok, _ = run_softmax(logits, beta)
    assert ok is False


def test_softmax_writes_only_its_slice():
    logits = np.array([9.0, 9.0, 0.0, 1.0, 2.0, 9.0])
    ok, probs = run_softmax(logits, 2.0, start=2, stop=5)
    assert ok
    e = np.exp(2.0 * np.array([0.0, 1.0, 2.0]))
    np.testing.assert_allclose(probs[2:5], e / e.sum(), rtol=0, atol=1e-15)
    assert list(probs[[0, 1, 5]]) == [-7.0, -7.0, -7.0]


def test_softmax_beta_zero_is_uniform():
    ok, probs = run_softmax([5.0, -3.0, 100.0], 0.0)
    assert ok
    np.testing.assert_allclose(probs, 1 / 3, rtol=0, atol=1e-15)


# --- modulated beta -----------------------------------------------------------------------------

EN1, EN2 = 0.3, 0.7
B1, B2, B3 = 2.0, 5.0, 12.0


@pytest.mark.parametrize(
    "x, expected",
    [
        (0.0, B1),
        (EN1, B2),
        (EN2, B3),
        (0.8, B3),
        (1.0, B3),
        (EN1 / 2, (B1 + B2) / 2),
        ((EN1 + EN2) / 2, (B2 + B3) / 2),
        (0.1, B1 + (B2 - B1) * 0.1 / EN1),
        (0.6, B2 + (B3 - B2) * (0.6 - EN1) / (EN2 - EN1)),
    ],
)
def test_modulated_beta_schedule(x, expected):
    assert modulated_beta(x, EN1, EN2, B1, B2, B3) == pytest.approx(expected, abs=1e-12)


def test_modulated_beta_is_linear_on_each_segment_and_continuous():
    xs = np.linspace(0.0, 1.0, 1001)
    b = np.array([modulated_beta(x, EN1, EN2, B1, B2, B3) for x in xs])
    expected = np.interp(xs, [0.0, EN1, EN2, 1.0], [B1, B2, B3, B3])
    np.testing.assert_allclose(b, expected, rtol=0, atol=1e-12)


def test_modulated_beta_decreasing_schedule():
    assert modulated_beta(0.0, 0.2, 0.8, 10.0, 4.0, 1.0) == 10.0
    assert modulated_beta(0.2, 0.2, 0.8, 10.0, 4.0, 1.0) == pytest.approx(4.0, abs=1e-12)
    assert modulated_beta(0.5, 0.2, 0.8, 10.0, 4.0, 1.0) == pytest.approx(2.5, abs=1e-12)
    assert modulated_beta(0.9, 0.2, 0.8, 10.0, 4.0, 1.0) == 1.0


def test_modulated_beta_with_equal_thresholds():
    en = 0.5
    assert modulated_beta(0.0, en, en, B1, B2, B3) == B1
    assert modulated_beta(0.25, en, en, B1, B2, B3) == pytest.approx((B1 + B2) / 2, abs=1e-12)
    assert modulated_beta(en, en, en, B1, B2, B3) == pytest.approx(B2, abs=1e-12)  # no 0 / 0
    assert modulated_beta(en + 1e-12, en, en, B1, B2, B3) == B3
    assert modulated_beta(1.0, en, en, B1, B2, B3) == B3
    for x in np.linspace(0.0, 1.0, 101):
        assert math.isfinite(modulated_beta(x, en, en, B1, B2, B3))


def test_modulated_beta_with_crossed_thresholds_jumps_to_beta3_above_en1():
    assert modulated_beta(0.6, 0.6, 0.4, B1, B2, B3) == pytest.approx(B2, abs=1e-12)
    assert modulated_beta(0.5, 0.6, 0.4, B1, B2, B3) == pytest.approx(B1 + (B2 - B1) * 0.5 / 0.6, abs=1e-12)
    assert modulated_beta(0.61, 0.6, 0.4, B1, B2, B3) == B3


# --- sample -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "u, expected",
    [(0.0, 0), (0.2499, 0), (0.25, 1), (0.5, 1), (0.7499, 1), (0.75, 2), (0.9999999, 2)],
)
def test_sample_by_cumulative_probability(u, expected):
    probs = np.array([0.25, 0.5, 0.25])
    assert sample(probs, 0, 3, u) == expected


def test_sample_skips_zero_probability_actions():
    probs = np.array([0.0, 1.0, 0.0])
    for u in (0.0, 0.3, 0.999999):
        assert sample(probs, 0, 3, u) == 1
    probs = np.array([0.0, 0.0, 1.0])
    assert sample(probs, 0, 3, 0.0) == 2


def test_sample_returns_the_last_action_when_rounding_leaves_a_gap():
    probs = np.array([0.3, 0.3, 0.3])  # sums to 0.9: u beyond it still picks the last action
    assert sample(probs, 0, 3, 0.95) == 2


def test_sample_is_relative_to_start():
    probs = np.array([0.9, 0.05, 0.5, 0.25, 0.25, 0.9])
    assert sample(probs, 2, 5, 0.1) == 0
    assert sample(probs, 2, 5, 0.6) == 1
    assert sample(probs, 2, 5, 0.8) == 2


def test_sample_frequencies_follow_the_softmax():
    ok, probs = run_softmax([0.2, -0.4, 0.9], 3.0)
    assert ok
    u = (np.arange(20_000) + 0.5) / 20_000  # a uniform grid over [0, 1)
    picks = np.array([sample(probs, 0, 3, x) for x in u])
    freq = np.bincount(picks, minlength=3) / u.size
    np.testing.assert_allclose(freq, probs, rtol=0, atol=1e-4)
