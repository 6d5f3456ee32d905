"""The ARGoS integration's learner core (integrations/argos3/core/learner.hpp, plain C++17) against
the Python reference learner, step by step.

The ARGoS controllers learn with the C++ core, so it has to compute what the reference computes.
Learning steps are recorded from reference lifetimes of both models, with linear and hidden actors
and critics, then replayed through the core (integrations/argos3/tests/check_learner.cpp) and
through a fresh reference actor-critic: beta, the probabilities, V(s) before the update, the TD
error and every weight after it agree to 1e-12 at every step. The core's random stream (stream keys
and draws, integrations/argos3/tests/check_stream.cpp) agrees exactly. A genome perturbed by 1e-9
on the C++ side only shows that the comparison can fail.
"""

from __future__ import annotations

import functools
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from baldwin import rng
from baldwin.config import genome as g
from baldwin.config import load_scenario
from baldwin.reference import scenario_a, scenario_b
from baldwin.reference.common import SplitMix64, run_lone

ARGOS = Path(__file__).resolve().parents[1] / "integrations" / "argos3"
STEPS = 400
"""Learning steps compared per model and architecture."""
ARCHITECTURES = [(0, 0), (3, 5), (0, 4), (5, 0)]
"""(actor, critic) hidden units, 0 for a linear map: every path of both networks."""
TOLERANCE = {"rtol": 1e-12, "atol": 1e-12}


def compile_harness(tmp_path_factory, name: str) -> Path:
    gxx = shutil.which("g++")
    if gxx is None:
        pytest.skip(f"g++ not found: {name}.cpp and the C++ learner core cannot be compiled here")
    exe = tmp_path_factory.mktemp(name) / name
    done = subprocess.run([gxx, "-std=c++17", "-O2", "-ffp-contract=off", "-I", str(ARGOS),
                           str(ARGOS / "tests" / f"{name}.cpp"), "-o", str(exe)],
                          check=False, capture_output=True, text=True)
    assert done.returncode == 0, f"{name}.cpp does not compile:\n{done.stderr}"
    return exe


@pytest.fixture(scope="module")
def check_learner(tmp_path_factory) -> Path:
    return compile_harness(tmp_path_factory, "check_learner")


@pytest.fixture(scope="module")
def check_stream(tmp_path_factory) -> Path:
    return compile_harness(tmp_path_factory, "check_stream")


# --- recording learning steps from reference lifetimes -----------------------------------------


@dataclass
class Step:
    """One learning step of a lifetime: what the learner saw, chose and was told."""

    beta_x: float  # the beta schedule's input at decide time (A: the battery input s[1])
    s: list[float]
    action: int
    target: int  # B's target colour (-1 in A)
    reward: float
    duration_s: float
    s_next: list[float]
    probs: list[float]  # as the lifetime's policy computed them


class RecordedA(scenario_a.ActorCriticA):
    def __init__(self, genome, steps: list[Step]):
        super().__init__(genome)
        self.steps = steps

    def learn(self, s, action, probs, hidden, reward, duration_s, s_next) -> bool:
        self.steps.append(Step(s[1], list(s), action, -1, reward, duration_s, list(s_next), list(probs)))
        return super().learn(s, action, probs, hidden, reward, duration_s, s_next)


class RecordedB(scenario_b.ActorCriticB):
    def __init__(self, genome, steps: list[Step]):
        super().__init__(genome)
        self.steps = steps
        self.beta_x = 0.0

    def learn(self, s, action, target, p_action, p_target, hidden, reward, duration_s, s_next) -> bool:
        self.steps.append(Step(self.beta_x, list(s), action, target, reward, duration_s, list(s_next),
                               p_action + p_target))
        return super().learn(s, action, target, p_action, p_target, hidden, reward, duration_s, s_next)


class LearnerA(scenario_a.LearnerA):
    """The reference learner, recording its learning steps and stopping after STEPS of them."""

    def __init__(self, steps, genome, policy_key, world, recorder=None):
        super().__init__(genome, policy_key, world, recorder)
        self.agent = RecordedA(genome, steps)

    def decide(self, world):
        return None if len(self.agent.steps) == STEPS else super().decide(world)


class LearnerB(scenario_b.LearnerB):
    """The reference learner, recording its learning steps (and beta's input at each decision)."""

    def __init__(self, steps, genome, policy_key, world, recorder=None):
        super().__init__(genome, policy_key, world, recorder)
        self.agent = RecordedB(genome, steps)

    def decide(self, world):
        if len(self.agent.steps) == STEPS:
            return None
        self.agent.beta_x = scenario_b.beta_input(world.cfg, world, self.average)
        return super().decide(world)


MODELS = {"a": (g.LAYOUT_A, scenario_a.World, LearnerA, scenario_a.ActorCriticA),
          "b": (g.LAYOUT_B, scenario_b.World, LearnerB, scenario_b.ActorCriticB)}


@functools.cache
def recorded(model: str, hidden: tuple[int, int]) -> tuple[np.ndarray, list[Step]]:
    """A genome with `hidden` (actor, critic) units and STEPS learning steps of its lifetime: the
    first of a fixed draw of random genomes (genome i living seed i) that learns that often (most
    random B learners die within about 200 decisions)."""
    layout, world, learner, _ = MODELS[model]
    cfg = load_scenario(model)
    for seed, genome in enumerate(layout.random(rng.derive_key("argos learner", model), 40)):
        genome[[g.ACTOR_HIDDEN, g.CRITIC_HIDDEN]] = hidden
        steps: list[Step] = []
        run_lone(world, functools.partial(learner, steps), cfg, genome, seed)
        if len(steps) == STEPS:
            return genome, steps
    raise AssertionError(f"no {model} learner with hidden units {hidden} lived {STEPS} learning steps")


# --- replaying them -----------------------------------------------------------------------------


def number(x) -> str:
    return repr(float(x))  # the shortest text that reads back as the same double


def run_core(exe: Path, model: str, genome, steps: list[Step]) -> list[list[float] | None]:
    """check_learner's rows (None for "nonfinite") for `steps` learned by `genome`."""
    words = [model, str(len(genome)), *map(number, genome), str(len(steps))]
    for step in steps:
        words += [number(step.beta_x)] if model == "b" else []
        words += [*map(number, step.s), str(step.action)]
        words += [str(step.target)] if model == "b" else []
        words += [number(step.reward), number(step.duration_s), *map(number, step.s_next)]
    done = subprocess.run([str(exe)], input=" ".join(words), check=False, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return [None if line == "nonfinite" else [float(v) for v in line.split()] for line in done.stdout.splitlines()]


def weights(net) -> list[float]:
    return [w for block in (net.linear, net.w1, net.w2) for row in block for w in row]


def run_reference(model: str, genome, steps: list[Step]) -> list[list[float] | None]:
    """The same rows from a fresh reference actor-critic, called as the reference learners call it."""
    agent = MODELS[model][3](genome)
    rows: list[list[float] | None] = []
    for i, step in enumerate(steps):
        beta = agent.beta(step.s[1] if model == "a" else step.beta_x)
        value = agent.value(step.s)
        chosen = agent.policy(step.s) if model == "a" else agent.policy(step.s, beta)
        if chosen is None:
            rows.append(None)
            break
        if model == "a":
            probs, hidden = chosen
            learned = agent.learn(step.s, step.action, probs, hidden, step.reward, step.duration_s, step.s_next)
        else:
            p_action, p_target, hidden = chosen
            probs = p_action + p_target
            learned = agent.learn(step.s, step.action, step.target, p_action, p_target, hidden, step.reward,
                                  step.duration_s, step.s_next)
        assert probs == step.probs, f"step {i}: the replay's policy is not the lifetime's"
        if not learned:
            rows.append(None)
            break
        rows.append([beta, *probs, value, agent.last_delta, *weights(agent.actor), *weights(agent.critic)])
    return rows


def quantities(model: str) -> list[tuple[str, int]]:
    """(name, width) of the fields of a row."""
    layout = MODELS[model][0]
    n_s, n_out, h = layout.n_state, layout.n_actor_out, g.MAX_HIDDEN
    return [("beta", 1), ("probabilities", n_out), ("V(s)", 1), ("delta", 1),
            ("actor weights", n_out * n_s + h * n_s + n_out * h), ("critic weights", n_s + h * n_s + h)]


def assert_same_steps(model: str, core: list, reference: list) -> None:
    """Every row of the core within TOLERANCE of the reference's; the first that is not is named by
    step and quantity."""
    assert len(core) == len(reference), f"the core replayed {len(core)} steps, the reference {len(reference)}"
    for i, (c, r) in enumerate(zip(core, reference)):
        assert (c is None) == (r is None), f"step {i}: non-finite in {'the core' if c is None else 'the reference'} only"
        if c is None:
            continue
        assert len(c) == len(r), f"step {i}: the core printed {len(c)} values, the reference has {len(r)}"
        if np.allclose(c, r, equal_nan=True, **TOLERANCE):
            continue
        start = 0
        for name, width in quantities(model):
            np.testing.assert_allclose(c[start : start + width], r[start : start + width], **TOLERANCE,
                                       err_msg=f"step {i}: {name}")
            start += width


# --- tests --------------------------------------------------------------------------------------


@pytest.mark.parametrize("model", ["a", "b"])
@pytest.mark.parametrize("hidden", ARCHITECTURES, ids=lambda h: f"actor{h[0]}-critic{h[1]}")
def test_core_learns_as_the_reference(check_learner, model, hidden):
    genome, steps = recorded(model, hidden)
    reference = run_reference(model, genome, steps)
    assert reference[-1] is not None and len(reference) == STEPS
    if model == "b":  # both heads learn: CAPTURE decisions train the target head too (eq. 3.3)
        assert {step.action for step in steps} == {scenario_b.SEARCH, scenario_b.CAPTURE}
    assert_same_steps(model, run_core(check_learner, model, genome, steps), reference)


@pytest.mark.parametrize("block, quantity", [("actor_w1", "probabilities"), ("critic_w2", "V(s)")])
def test_a_perturbed_weight_is_detected(check_learner, block, quantity):
    """One used weight 1e-9 off on the C++ side only: the comparison names the first step."""
    genome, steps = recorded("a", (3, 5))
    perturbed = genome.copy()
    perturbed[g.LAYOUT_A.offset(block)] += 1e-9
    with pytest.raises(AssertionError, match=re.escape(f"step 0: {quantity}")):
        assert_same_steps("a", run_core(check_learner, "a", perturbed, steps), run_reference("a", genome, steps))


@pytest.mark.parametrize("seed", [0, 1, 1000, 1029, 2**63 - 1, 2**64 - 1])
def test_random_stream(check_stream, seed):
    n = 1000
    done = subprocess.run([str(check_stream)], input=f"{seed} {n}", check=False, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    out = done.stdout.split()
    policy = rng.stream_key(seed, rng.STREAM_POLICY)
    assert [int(out[0]), int(out[1])] == [policy, rng.stream_key(seed, rng.STREAM_ARENA)]
    stream = SplitMix64(policy)
    assert [float(u) for u in out[2:]] == [stream.uniform() for _ in range(n)]
