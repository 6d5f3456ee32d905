"""Model B: the multi-headed actor-critic of 3.2 (action head, target head, performance-based beta).

The actor's output layer holds both heads: logits 0-1 are the action head (SEARCH, CAPTURE),
logits 2-4 the target head (YELLOW, RED, GREEN). Each head has its own softmax with the same beta.
"""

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

N_STATE_B = 5
N_ACTIONS_B = 2
N_TARGETS_B = 3
ACTION_HEAD = (0, N_ACTIONS_B)
TARGET_HEAD = (N_ACTIONS_B, N_ACTIONS_B + N_TARGETS_B)
CAPTURE = 1
LEARNER_B = np.dtype(
    learner_fields(N_STATE_B, N_ACTIONS_B + N_TARGETS_B) + [("average_reward", np.float64)], align=True
)

REWARD_CLAMP = (-0.5, 2.5)  # eq. 3.2
P_MIN, P_SPAN = 0.01, 9.99  # eq. 3.2: P in [0.01, 10]


@nb.njit(cache=True, error_model="numpy")
def new_learner_b(genome, max_action_ticks, ticks_per_second, policy_key):
    """A 1-element LEARNER_B array born from `genome` (LAYOUT_B), sampling from `policy_key`."""
    learners = np.zeros(1, dtype=LEARNER_B)
    init_learner(learners[0], genome, max_action_ticks, ticks_per_second, policy_key)
    return learners


@nb.njit(cache=True, error_model="numpy", inline="always")
def normalised_performance(average_reward):
    """(clamp(avg, -0.5, 2.5) + 0.5) / 3, in [0, 1] (eq. 3.2, before the mapping to P)."""
    clamped = min(max(average_reward, REWARD_CLAMP[0]), REWARD_CLAMP[1])
    return (clamped + 0.5) / 3.0


@nb.njit(cache=True, error_model="numpy", inline="always")
def performance_metric(average_reward):
    """P = 0.01 + ((clamp(avg, -0.5, 2.5) + 0.5) / 3) 9.99, in [0.01, 10] (eq. 3.2)."""
    return P_MIN + normalised_performance(average_reward) * P_SPAN


@nb.njit(cache=True, error_model="numpy", inline="always")
def select_b(m, beta_input, u_action, u_target):
    """Sample (action, target colour) at m.s (Alg. 2 l.4-5); beta from `beta_input` (3.2).

    Returns (-1, -1) when the logits are not finite.
    """
    beta = modulated_beta(beta_input, m.en1, m.en2, m.beta1, m.beta2, m.beta3)
    actor_forward(m)
    critic_value(m)
    if not (softmax(m.logits, beta, m.probs, ACTION_HEAD[0], ACTION_HEAD[1])
            and softmax(m.logits, beta, m.probs, TARGET_HEAD[0], TARGET_HEAD[1])):
        return -1, -1
    return sample(m.probs, ACTION_HEAD[0], ACTION_HEAD[1], u_action), sample(m.probs, TARGET_HEAD[0], TARGET_HEAD[1], u_target)


@nb.njit(cache=True, error_model="numpy", inline="always")
def learn_b(m, action, target, reward, ticks):
    """TD update after (action, target), begun in m.s, ended in m.s_next (3.2, Alg. 2 l.27-28).

    The critic and the action head learn from every decision; the target head only when the
    action was CAPTURE (eq. 3.3): during SEARCH its gradient is zero, so a hidden layer adapts to
    the action head alone. Returns False if delta is not finite.
    """
    delta = td_error(m, reward, ticks)  # eq. 1.4
    if not math.isfinite(delta):
        return False
    learn_critic(m, delta)  # eq. 1.5
    for a in range(ACTION_HEAD[0], ACTION_HEAD[1]):
        m.grad[a] = delta * ((1.0 if a - ACTION_HEAD[0] == action else 0.0) - m.probs[a])
    for t in range(TARGET_HEAD[0], TARGET_HEAD[1]):  # eq. 3.3
        chosen = 1.0 if t - TARGET_HEAD[0] == target else 0.0
        m.grad[t] = delta * (chosen - m.probs[t]) if action == CAPTURE else 0.0
    learn_actor(m)
    return True
