"""Statistics with the trial as the unit: paired first-vs-last differences, regimes against a baseline,
and Holm's correction.

A trial's test lifetimes are not independent samples: they cluster by elite (one genome on every
test seed), and a trial's first and last elites are paired (the same trial's lineage). So each elite
is summarised by its mean over the test seeds, and the tests run on those per-trial values: a
cluster bootstrap that resamples trials, and the paired Wilcoxon signed-rank test. The resamples are
drawn from `baldwin.rng` streams with fixed keys, so every interval is bit-identical between runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from baldwin import rng

RESAMPLES = 10_000
"""Bootstrap resamples of every interval."""
CONFIDENCE = 95.0
WILCOXON_DECIMALS = 12
"""Differences are rounded to this many decimals before ranking, so that equal differences reached
by different float subtractions tie (as scipy's wilcoxon documentation advises)."""


@dataclass(frozen=True)
class Paired:
    """Last against first over the trials: means of the per-elite values, their paired difference
    with its bootstrap interval, and the paired Wilcoxon p."""

    first: float
    last: float
    difference: float
    ci_low: float
    ci_high: float
    wilcoxon_p: float
    n: int


def bootstrap_key(*label: int | str) -> int:
    """The fixed stream key of one kind of interval (named, say, by its measure)."""
    return rng.derive_key("trial bootstrap", *label)


def resampled_means(values: np.ndarray, key: int) -> np.ndarray:
    """RESAMPLES means of `values` drawn with replacement (one row of indices per resample)."""
    n = len(values)
    picks = (rng.uniforms(key, RESAMPLES * n) * n).astype(np.int64).reshape(RESAMPLES, n)
    return values[picks].mean(axis=1)


def interval(estimate: float, means: np.ndarray) -> tuple[float, float]:
    """The percentile interval of resampled means, holding `estimate`: when every resample has the
    same mean (all differences equal) it is the estimate itself, and otherwise it is widened to the
    estimate where rounding (a difference of means against a mean of differences) leaves it outside."""
    if means.min() == means.max():
        return estimate, estimate
    tail = (100.0 - CONFIDENCE) / 2
    low, high = np.percentile(means, [tail, 100.0 - tail])
    return min(float(low), estimate), max(float(high), estimate)


def wilcoxon_p(differences: np.ndarray) -> float:
    """Two-sided Wilcoxon signed-rank p of paired differences; 1.0 when every difference is zero (the
    test has nothing to rank). Zero differences are dropped (scipy's default); with n trials the
    smallest attainable p is 2 / 2**n (0.5 at 2 trials, 0.0625 at 5, 0.002 at 10)."""
    d = np.round(np.asarray(differences, dtype=float), WILCOXON_DECIMALS)
    if not d.any():
        return 1.0
    with np.errstate(invalid="ignore", divide="ignore"):  # scipy's unused normal z when few differences are left
        return float(stats.wilcoxon(d, alternative="two-sided").pvalue)


def paired(first: np.ndarray, last: np.ndarray, label: str) -> Paired:
    """Per-trial values of the first and the last elites (in trial order) -> last against first; the
    bootstrap resamples trials, keeping each trial's pair together."""
    first, last = np.asarray(first, dtype=float), np.asarray(last, dtype=float)
    mean_first, mean_last = float(first.mean()), float(last.mean())
    difference = mean_last - mean_first
    low, high = interval(difference, resampled_means(last - first, bootstrap_key("paired", label)))
    return Paired(mean_first, mean_last, difference, low, high, wilcoxon_p(last - first), len(first))


def unpaired_difference(baseline: np.ndarray, other: np.ndarray, label: str) -> tuple[float, float, float]:
    """mean(other) - mean(baseline) of two independent sets of trials, with its bootstrap interval
    (each set resampled within itself)."""
    baseline, other = np.asarray(baseline, dtype=float), np.asarray(other, dtype=float)
    key = bootstrap_key("unpaired", label)
    difference = float(other.mean()) - float(baseline.mean())
    means = resampled_means(other, rng.sub_key(key, 1)) - resampled_means(baseline, rng.sub_key(key, 2))
    return (difference, *interval(difference, means))


def holm(pvalues) -> np.ndarray:
    """Holm's step-down adjustment of one family of p-values, in their order. A p-value that is not
    a number (a test undefined on constant data) is not part of the family and stays NaN."""
    p = np.asarray(pvalues, dtype=float)
    adjusted = np.full(p.shape, np.nan)
    tested = np.flatnonzero(np.isfinite(p))
    order = tested[np.argsort(p[tested], kind="stable")]
    running = 0.0
    for rank, i in enumerate(order):  # the k-th smallest of m is multiplied by m - k + 1, kept monotone
        running = max(running, min(1.0, (len(order) - rank) * p[i]))
        adjusted[i] = running
    return adjusted


def mann_whitney_p(baseline: np.ndarray, other: np.ndarray) -> float:
    """Two-sided Mann–Whitney U p of two independent sets of per-trial values; 1.0 when every value
    of both is the same (nothing to rank)."""
    baseline, other = np.asarray(baseline, dtype=float), np.asarray(other, dtype=float)
    if np.unique(np.concatenate([baseline, other])).size == 1:
        return 1.0
    return float(stats.mannwhitneyu(other, baseline, alternative="two-sided").pvalue)
