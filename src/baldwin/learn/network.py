"""Tiny networks on fixed-size weight arrays: linear (0 hidden units) or one tanh hidden layer.

A network is three arrays: `linear` (n_out x n_in) used when n_hidden = 0; otherwise rows j < n_hidden
of `w1` (MAX_HIDDEN x n_in) and columns j < n_hidden of `w2` (n_out x MAX_HIDDEN). The state vector
carries its own bias input (s0 = 1.0), so the layers have no separate bias weights. The arrays are
fields of a learner record, which numba accesses without reference counting.

Sums run in index order; the reference implementation follows the same order, so the two agree
to the last bit where the formulas agree.

The activation is tanh computed as Cephes does: x + x z P(z)/Q(z) with z = x^2 for |x| < 0.625,
else 1 - 2 / (exp(2x) + 1). It is within 6e-16 relative of libm's tanh and about three times
cheaper than it (libm calls expm1); the reference implementation uses the same formula.
"""

import math

import numba as nb


# Cephes tanh: a rational function below |x| = 0.625, where 1 - 2 / (exp(2x) + 1) would cancel
_P0, _P1, _P2 = -9.64399179425052238628e-1, -9.92877231001918586564e1, -1.61468768441708447952e3
_Q0, _Q1, _Q2 = 1.12811678491632931402e2, 2.23548839060100448583e3, 4.84406305325125486048e3


@nb.njit(cache=True, error_model="numpy", inline="always")
def tanh(x):
    """Hyperbolic tangent (3.1 hidden units); see the module docstring."""
    if -0.625 < x < 0.625:
        z = x * x
        return x + x * z * ((_P0 * z + _P1) * z + _P2) / (((z + _Q0) * z + _Q1) * z + _Q2)
    return 1.0 - 2.0 / (math.exp(2.0 * x) + 1.0)


@nb.njit(cache=True, error_model="numpy", inline="always")
def net_forward(linear, w1, w2, n_hidden, s, hidden, out):
    """out = linear s, or w2 tanh(w1 s); fills `hidden` with the tanh activations."""
    n_in = s.shape[0]
    if n_hidden == 0:
        for o in range(out.shape[0]):
            acc = 0.0
            for i in range(n_in):
                acc += linear[o, i] * s[i]
            out[o] = acc
        return
    for j in range(n_hidden):
        acc = 0.0
        for i in range(n_in):
            acc += w1[j, i] * s[i]
        hidden[j] = tanh(acc)
    for o in range(out.shape[0]):
        acc = 0.0
        for j in range(n_hidden):
            acc += w2[o, j] * hidden[j]
        out[o] = acc


@nb.njit(cache=True, error_model="numpy", inline="always")
def net_learn(linear, w1, w2, n_hidden, s, hidden, grad_out, lr_hidden, lr_out):
    """One gradient step raising out . grad_out, at input s with activations `hidden`.

    Linear: w[o,i] += lr_out g_o s_i (eqs. 1.5 and 3.3 with g = delta or delta (I - P)).
    Hidden: w2[o,j] += lr_out g_o h_j; w1[j,i] += lr_hidden (sum_o g_o w2[o,j]) (1 - h_j^2) s_i,
    back-propagated through tanh with the weights before this step (3.1.1).
    """
    n_in = s.shape[0]
    n_out = grad_out.shape[0]
    if n_hidden == 0:
        for o in range(n_out):
            for i in range(n_in):
                linear[o, i] += lr_out * grad_out[o] * s[i]
        return
    for j in range(n_hidden):
        back = 0.0
        for o in range(n_out):
            back += grad_out[o] * w2[o, j]
        back = back * (1.0 - hidden[j] * hidden[j])
        for o in range(n_out):
            w2[o, j] += lr_out * grad_out[o] * hidden[j]
        for i in range(n_in):
            w1[j, i] += lr_hidden * back * s[i]
