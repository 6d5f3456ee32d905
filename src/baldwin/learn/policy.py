"""Softmax action selection with a piecewise-linear inverse temperature (eq. 3.1 and its schedule)."""

import math

import numba as nb


@nb.njit(cache=True, error_model="numpy", inline="always")
def modulated_beta(x, en1, en2, beta1, beta2, beta3):
    """beta from beta1 (x = 0) to beta2 (x = en1) to beta3 (x >= en2), linear in between (3.1.1, 3.2).

    x is the normalised energy (Model A) or the performance metric P (Model B). When en2 <= en1 the
    middle segment is empty and beta jumps to beta3 above en1.
    """
    if x <= en1:
        return beta1 + (beta2 - beta1) * (x / en1)
    if x <= en2:
        return beta2 + (beta3 - beta2) * ((x - en1) / (en2 - en1))
    return beta3


@nb.njit(cache=True, error_model="numpy", inline="always")
def beta_zone(x, en1, en2):
    """Segment of the beta schedule that input x falls in: 0 (x <= en1), 1 (up to en2), 2 (above)."""
    if x <= en1:
        return 0
    return 1 if x <= en2 else 2


@nb.njit(cache=True, error_model="numpy", inline="always")
def softmax(logits, beta, probs, start, stop):
    """probs[start:stop] = exp(beta P_a) / sum_j exp(beta P_j) (eq. 3.1), shifted by the max for stability.

    Returns False when the logits or beta are not finite (the caller ends the lifetime as a failure).
    """
    top = -math.inf
    for a in range(start, stop):
        z = beta * logits[a]
        if z > top:
            top = z
    total = 0.0
    for a in range(start, stop):
        z = beta * logits[a] - top
        e = 1.0 if z == 0.0 else math.exp(z)  # exp(0) is exactly 1: skip the call for the top action
        probs[a] = e
        total += e
    if not (total >= 1.0 and total < math.inf):  # the max term is exp(0) = 1; NaN fails too
        return False
    inverse = 1.0 / total  # one division, then products (the reference normalises the same way)
    for a in range(start, stop):
        probs[a] = probs[a] * inverse
    return True


@nb.njit(cache=True, error_model="numpy", inline="always")
def sample(probs, start, stop, u):
    """Index (from 0) of the first action whose cumulative probability exceeds u in [0, 1)."""
    # counted without branches (the outcome is random, a mispredicted branch costs more than the
    # adds): the cumulative sums only grow, so the first one above u follows all those at or below
    cumulative = 0.0
    index = 0
    for a in range(start, stop - 1):
        cumulative += probs[a]
        index += 1 if cumulative <= u else 0
    return index
