"""Statistics with the trial as the unit (analysis/trials.py): Holm against a worked example, the
cluster bootstrap's determinism and invariants, and the paired Wilcoxon on ties, zeros and few trials."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from baldwin.analysis import trials

FIRST = np.array([0.5, 0.6, 0.7, 0.2, 0.9, 0.4])
LAST = np.array([0.8, 0.9, 0.7, 0.6, 1.0, 0.3])


def test_holm_matches_a_worked_example():
    # sorted: 0.005 x 4 = 0.02, 0.01 x 3 = 0.03, 0.03 x 2 = 0.06, 0.04 x 1 = 0.04 -> 0.06 (kept monotone);
    # 0.5 x ... is not part of it: a NaN p-value stays out of the family
    p = trials.holm([0.01, 0.04, 0.03, 0.005, float("nan")])
    assert p[:4] == pytest.approx([0.03, 0.06, 0.06, 0.02], abs=1e-15) and np.isnan(p[4])
    assert trials.holm([0.3, 0.6]).tolist() == [0.6, 0.6]  # capped at 1 only above it
    assert trials.holm([0.7, 0.8]).tolist() == [1.0, 1.0]
    assert trials.holm([]).tolist() == []


def test_paired_difference_its_interval_and_its_determinism():
    result = trials.paired(FIRST, LAST, "success")
    assert (result.first, result.last, result.n) == (FIRST.mean(), LAST.mean(), 6)
    assert result.difference == result.last - result.first
    assert result.ci_low < result.difference < result.ci_high
    assert trials.paired(FIRST, LAST, "success") == result, "the same resamples on every call"
    assert trials.paired(FIRST, LAST, "fitness") != result, "each measure has its own stream"
    assert trials.paired(FIRST, np.roll(LAST, 1), "success").ci_high != result.ci_high, "pairs stay together"


def test_resamples_are_trials_drawn_with_replacement():
    means = trials.resampled_means(np.array([0.0, 1.0]), trials.bootstrap_key("x"))
    assert len(means) == trials.RESAMPLES and set(np.unique(means)) == {0.0, 0.5, 1.0}
    assert abs((means == 0.5).mean() - 0.5) < 0.02


def test_degenerate_data_collapse_the_interval():
    same = trials.paired([0.1, 0.2, 0.3], [0.2, 0.3, 0.4], "success")  # every difference 0.1 (as floats, nearly)
    assert same.ci_low <= same.difference <= same.ci_high and same.ci_high - same.ci_low < 1e-15
    nothing = trials.paired([0.5, 0.5], [0.5, 0.5], "success")
    assert (nothing.difference, nothing.ci_low, nothing.ci_high, nothing.wilcoxon_p) == (0.0, 0.0, 0.0, 1.0)


def test_wilcoxon_is_scipy_two_sided_on_the_paired_values():
    assert trials.paired(FIRST, LAST, "success").wilcoxon_p == stats.wilcoxon(
        np.round(LAST - FIRST, 12), alternative="two-sided").pvalue
    assert trials.wilcoxon_p(np.zeros(4)) == 1.0
    assert trials.wilcoxon_p(np.array([0.1, 0.1])) == 0.5  # the smallest p two trials can give
    assert 0 < trials.wilcoxon_p(np.array([0.1, 0.0, 0.1, -0.2, 0.3])) <= 1  # a zero and a tie


def test_unpaired_difference_resamples_each_set_within_itself():
    difference, low, high = trials.unpaired_difference(FIRST, LAST, "success")
    assert difference == LAST.mean() - FIRST.mean() and low <= difference <= high
    assert trials.unpaired_difference(FIRST, LAST, "success") == (difference, low, high)
    within = trials.paired(FIRST, LAST, "success")
    assert high - low > within.ci_high - within.ci_low, "unpaired: the trials' correlation does not narrow it"
    assert trials.unpaired_difference([0.4, 0.4], [0.5, 0.5], "success")[1:] == (0.09999999999999998,) * 2
