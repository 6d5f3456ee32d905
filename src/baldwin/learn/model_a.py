"""Model A: the baseline actor-critic of 3.1 (energy-modulated softmax, TD error with gamma^dt)."""

import math

import numba as nb
import numpy as np

from baldwin.learn.learner import (
    actor_forward,
    critic_value,
    init_learner,
    learn_actor,
    learn_critic,
    learner_fields,
    td_error,
)
from baldwin.learn.policy import modulated_beta, sample, softmax

N_STATE_A = 3
N_ACTIONS_A = 3
LEARNER_A = np.dtype(learner_fields(N_STATE_A, N_ACTIONS_A), align=True)
LEARNER_A_BEARING = np.dtype(learner_fields(N_STATE_A + 1, N_ACTIONS_A), align=True)
"""Model A with one more input: the bearing of the nearest available pack in view (learn/registry.py)."""
TEMPLATE_A = np.zeros(1, dtype=LEARNER_A)
TEMPLATE_A_BEARING = np.zeros(1, dtype=LEARNER_A_BEARING)
"""The learners' records as kernel constants: a kernel compiles for the record of the template it passes."""


@nb.njit(cache=True, error_model="numpy")
def new_learner_a(genome, max_action_ticks, ticks_per_second, policy_key, template):
    """A 1-element array of `template`'s record (LEARNER_A or LEARNER_A_BEARING) born from `genome`,
    sampling from `policy_key`."""
    learners = np.zeros_like(template)
    init_learner(learners[0], genome, max_action_ticks, ticks_per_second, policy_key)
    return learners


@nb.njit(cache=True, error_model="numpy", inline="always")
def select_action_a(m, u):
    """Sample an action at state m.s with uniform u (eq. 3.1, beta modulated by s[1] = energy_norm).

    Returns -1 when the logits are not finite. Leaves the activations, P(a|s) and V(s) in the
    record for `learn_a`.
    """
    beta = modulated_beta(m.s[1], m.en1, m.en2, m.beta1, m.beta2, m.beta3)
    actor_forward(m)
    critic_value(m)
    if not softmax(m.logits, beta, m.probs, 0, N_ACTIONS_A):
        return -1
    return sample(m.probs, 0, N_ACTIONS_A, u)


@nb.njit(cache=True, error_model="numpy", inline="always")
def learn_a(m, action, reward, ticks):
    """TD update after `action`, begun in m.s, ended in m.s_next after `ticks` ticks (3.1.1).

    delta = r + gamma^dt V(s') - V(s)                       (eq. 1.4, dt in seconds)
    critic: w += p delta s (eq. 1.5), back-propagated with p1/p2 through tanh
    actor:  w_a += alpha delta (I(a = action) - P(a|s)) s   (3.1.1), alpha1/alpha2 likewise
    Returns False if delta is not finite.
    """
    delta = td_error(m, reward, ticks)
    if not math.isfinite(delta):
        return False
    learn_critic(m, delta)
    for a in range(N_ACTIONS_A):
        indicator = 1.0 if a == action else 0.0
        m.grad[a] = delta * (indicator - m.probs[a])
    learn_actor(m)
    return True
