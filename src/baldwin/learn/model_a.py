"""Model A: the baseline actor-critic of 3.1 (energy-modulated softmax, TD error with gamma^dt).

A learner is one numba record (`LEARNER_A`): its meta-parameters, a private copy of the genome's
initial weights (evolution keeps the innate ones; learning changes the copy) and scratch vectors.
"""

import math

import numba as nb
import numpy as np

from baldwin.config import MAX_ACTION_TICKS
from baldwin.evolve import genome as g
from baldwin.learn.network import net_forward, net_learn
from baldwin.learn.policy import modulated_beta, sample, softmax

N_STATE_A = 3
N_ACTIONS_A = 3
H = g.MAX_HIDDEN
LEARNER_A = np.dtype(
    [
        ("actor_linear", np.float64, (N_ACTIONS_A, N_STATE_A)),
        ("actor_w1", np.float64, (H, N_STATE_A)),
        ("actor_w2", np.float64, (N_ACTIONS_A, H)),
        ("critic_linear", np.float64, (1, N_STATE_A)),
        ("critic_w1", np.float64, (H, N_STATE_A)),
        ("critic_w2", np.float64, (1, H)),
        ("actor_hidden_units", np.int64),
        ("critic_hidden_units", np.int64),
        ("alpha1", np.float64),
        ("alpha2", np.float64),
        ("p1", np.float64),
        ("p2", np.float64),
        ("en1", np.float64),
        ("en2", np.float64),
        ("beta1", np.float64),
        ("beta2", np.float64),
        ("beta3", np.float64),
        ("discount", np.float64, (MAX_ACTION_TICKS + 1,)),  # gamma^(k tick_s), eq. 1.4
        ("rng", np.uint64, (1,)),  # action-sampling stream (SplitMix64 state)
        ("s", np.float64, (N_STATE_A,)),  # state at the current decision
        ("s_next", np.float64, (N_STATE_A,)),
        ("hidden", np.float64, (H,)),  # actor activations at s
        ("logits", np.float64, (N_ACTIONS_A,)),
        ("probs", np.float64, (N_ACTIONS_A,)),  # P(a|s) of the current decision
        ("grad", np.float64, (N_ACTIONS_A,)),
        ("critic_hidden", np.float64, (H,)),  # critic activations at s
        ("value", np.float64, (1,)),  # V(s), then delta
        ("critic_hidden_next", np.float64, (H,)),
        ("value_next", np.float64, (1,)),
    ],
    align=True,
)

_ACTOR_LINEAR = g.LAYOUT_A.slices["actor_linear"]
_ACTOR_W1 = g.LAYOUT_A.slices["actor_w1"]
_ACTOR_W2 = g.LAYOUT_A.slices["actor_w2"]
_CRITIC_LINEAR = g.LAYOUT_A.slices["critic_linear"]
_CRITIC_W1 = g.LAYOUT_A.slices["critic_w1"]
_CRITIC_W2 = g.LAYOUT_A.slices["critic_w2"]


@nb.njit(cache=True, error_model="numpy")
def new_learner_a(genome, max_action_ticks, ticks_per_second, policy_key):
    """A learner born from `genome` (layout of evolve/genome.py, LAYOUT_A), sampling from `policy_key`."""
    learners = np.zeros(1, dtype=LEARNER_A)
    m = learners[0]
    m.rng[0] = policy_key
    m.actor_linear[:] = genome[_ACTOR_LINEAR.start : _ACTOR_LINEAR.stop].reshape(N_ACTIONS_A, N_STATE_A)
    m.actor_w1[:] = genome[_ACTOR_W1.start : _ACTOR_W1.stop].reshape(H, N_STATE_A)
    m.actor_w2[:] = genome[_ACTOR_W2.start : _ACTOR_W2.stop].reshape(N_ACTIONS_A, H)
    m.critic_linear[:] = genome[_CRITIC_LINEAR.start : _CRITIC_LINEAR.stop].reshape(1, N_STATE_A)
    m.critic_w1[:] = genome[_CRITIC_W1.start : _CRITIC_W1.stop].reshape(H, N_STATE_A)
    m.critic_w2[:] = genome[_CRITIC_W2.start : _CRITIC_W2.stop].reshape(1, H)
    m.actor_hidden_units = int(genome[g.ACTOR_HIDDEN])
    m.critic_hidden_units = int(genome[g.CRITIC_HIDDEN])
    m.alpha1 = genome[g.ALPHA1]
    m.alpha2 = genome[g.ALPHA2]
    m.p1 = genome[g.P1]
    m.p2 = genome[g.P2]
    m.en1 = genome[g.EN1]
    m.en2 = genome[g.EN2]
    m.beta1 = genome[g.BETA1]
    m.beta2 = genome[g.BETA2]
    m.beta3 = genome[g.BETA3]
    for k in range(min(max_action_ticks, MAX_ACTION_TICKS) + 1):  # config validation keeps actions shorter
        m.discount[k] = math.pow(genome[g.GAMMA], k / ticks_per_second)  # dt in seconds
    return learners


@nb.njit(cache=True, error_model="numpy", inline="always")
def select_action_a(m, u):
    """Sample an action at state m.s with uniform u (eq. 3.1, beta modulated by s[1] = energy_norm).

    Returns -1 when the logits are not finite. Leaves the actor's activations, P(a|s), the
    critic's activations and V(s) in the record for `learn_a`.
    """
    beta = modulated_beta(m.s[1], m.en1, m.en2, m.beta1, m.beta2, m.beta3)
    net_forward(m.actor_linear, m.actor_w1, m.actor_w2, m.actor_hidden_units, m.s, m.hidden, m.logits)
    # V(s) for eq. 1.4: the weights stay as they are until the action ends, so it can be had now,
    # off the critical path of the update
    net_forward(m.critic_linear, m.critic_w1, m.critic_w2, m.critic_hidden_units, m.s, m.critic_hidden, m.value)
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
    c_lin, c_w1, c_w2, c_h = m.critic_linear, m.critic_w1, m.critic_w2, m.critic_hidden_units
    net_forward(c_lin, c_w1, c_w2, c_h, m.s_next, m.critic_hidden_next, m.value_next)
    delta = reward + m.discount[ticks] * m.value_next[0] - m.value[0]  # eq. 1.4
    if not math.isfinite(delta):
        return False
    m.value[0] = delta
    net_learn(c_lin, c_w1, c_w2, c_h, m.s, m.critic_hidden, m.value, m.p1, m.p2)  # eq. 1.5
    for a in range(N_ACTIONS_A):
        indicator = 1.0 if a == action else 0.0
        m.grad[a] = delta * (indicator - m.probs[a])
    net_learn(m.actor_linear, m.actor_w1, m.actor_w2, m.actor_hidden_units, m.s, m.hidden, m.grad, m.alpha1, m.alpha2)
    return True
