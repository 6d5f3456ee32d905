"""What Models A and B share: the learner record, its birth from a genome, and the critic (3.1.1).

A learner is one numba record: its meta-parameters, a private copy of the genome's initial weights
(evolution keeps the innate ones; learning changes the copy), its action-sampling stream and
scratch vectors. The weight fields follow the genome's block order (genome.py).
"""

import math

import numba as nb
import numpy as np

from baldwin.config import MAX_ACTION_TICKS
from baldwin.config import genome as g
from baldwin.learn.network import net_forward, net_learn

H = g.MAX_HIDDEN


def learner_fields(n_state: int, n_actor_out: int) -> list:
    """Record fields of a learner with `n_state` inputs and `n_actor_out` actor logits."""
    return [
        ("actor_linear", np.float64, (n_actor_out, n_state)),  # genome block order from here ...
        ("actor_w1", np.float64, (H, n_state)),
        ("actor_w2", np.float64, (n_actor_out, H)),
        ("critic_linear", np.float64, (1, n_state)),
        ("critic_w1", np.float64, (H, n_state)),
        ("critic_w2", np.float64, (1, H)),  # ... to here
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
        ("discount", np.float64, (MAX_ACTION_TICKS + 1,)),  # gamma^(k / ticks_per_second), eq. 1.4
        ("rng", np.uint64, (1,)),  # action-sampling stream (SplitMix64 state)
        ("s", np.float64, (n_state,)),  # state at the current decision
        ("s_next", np.float64, (n_state,)),
        ("hidden", np.float64, (H,)),  # actor activations at s
        ("logits", np.float64, (n_actor_out,)),
        ("probs", np.float64, (n_actor_out,)),  # P(a|s) of the current decision
        ("grad", np.float64, (n_actor_out,)),
        ("critic_hidden", np.float64, (H,)),  # critic activations at s
        ("value", np.float64, (1,)),  # V(s), then delta
        ("critic_hidden_next", np.float64, (H,)),
        ("value_next", np.float64, (1,)),
    ]


@nb.njit(cache=True, error_model="numpy")
def _copy_block(block, genome, offset):
    for i in range(block.shape[0]):
        for j in range(block.shape[1]):
            block[i, j] = genome[offset]
            offset += 1
    return offset


@nb.njit(cache=True, error_model="numpy")
def init_learner(m, genome, max_action_ticks, ticks_per_second, policy_key):
    """Birth of learner record `m` from `genome`, sampling from the stream `policy_key`."""
    o = _copy_block(m.actor_linear, genome, g.N_META)
    o = _copy_block(m.actor_w1, genome, o)
    o = _copy_block(m.actor_w2, genome, o)
    o = _copy_block(m.critic_linear, genome, o)
    o = _copy_block(m.critic_w1, genome, o)
    _copy_block(m.critic_w2, genome, o)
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
    m.rng[0] = policy_key


@nb.njit(cache=True, error_model="numpy")
def _store_block(block, out, offset):
    for i in range(block.shape[0]):
        for j in range(block.shape[1]):
            out[offset] = block[i, j]
            offset += 1
    return offset


@nb.njit(cache=True, error_model="numpy")
def learned_genome(m, genome, out):
    """`genome` with learner `m`'s weights as they are now, into `out` (the inverse of init_learner's
    copy; the meta-genes are the genome's): what a lifetime learned, in the genome's layout."""
    for k in range(g.N_META):
        out[k] = genome[k]
    o = _store_block(m.actor_linear, out, g.N_META)
    o = _store_block(m.actor_w1, out, o)
    o = _store_block(m.actor_w2, out, o)
    o = _store_block(m.critic_linear, out, o)
    o = _store_block(m.critic_w1, out, o)
    _store_block(m.critic_w2, out, o)


@nb.njit(cache=True, error_model="numpy", inline="always")
def actor_forward(m):
    """Logits at m.s; the activations stay in m.hidden for the actor's update."""
    net_forward(m.actor_linear, m.actor_w1, m.actor_w2, m.actor_hidden_units, m.s, m.hidden, m.logits)


@nb.njit(cache=True, error_model="numpy", inline="always")
def critic_value(m):
    """V(s) into m.value, activations into m.critic_hidden. The weights stay as they are until the
    action ends, so it is computed at the decision, off the critical path of the update."""
    net_forward(m.critic_linear, m.critic_w1, m.critic_w2, m.critic_hidden_units, m.s, m.critic_hidden, m.value)


@nb.njit(cache=True, error_model="numpy", inline="always")
def td_error(m, reward, ticks):
    """delta = r + gamma^dt V(s') - V(s) (eq. 1.4), dt = ticks / ticks_per_second."""
    net_forward(m.critic_linear, m.critic_w1, m.critic_w2, m.critic_hidden_units, m.s_next,
                m.critic_hidden_next, m.value_next)
    return reward + m.discount[ticks] * m.value_next[0] - m.value[0]


@nb.njit(cache=True, error_model="numpy", inline="always")
def learn_critic(m, delta):
    """w += p delta s (eq. 1.5), back-propagated through tanh with p1 / p2 (3.1.1)."""
    m.value[0] = delta
    net_learn(m.critic_linear, m.critic_w1, m.critic_w2, m.critic_hidden_units, m.s, m.critic_hidden,
              m.value, m.p1, m.p2)


@nb.njit(cache=True, error_model="numpy", inline="always")
def learn_actor(m):
    """The actor's step with the per-logit gradients in m.grad (alpha1 / alpha2)."""
    net_learn(m.actor_linear, m.actor_w1, m.actor_w2, m.actor_hidden_units, m.s, m.hidden, m.grad,
              m.alpha1, m.alpha2)


@nb.njit(cache=True, error_model="numpy", inline="always")
def advance_state(m):
    """s <- s' (an explicit loop: slice assignment costs more than the copy)."""
    for i in range(m.s.shape[0]):
        m.s[i] = m.s_next[i]
