"""What a learner is, said once: one frozen record per learner, as sim/registry.py records a world.

A learner is its state vector (the inputs its world writes each decision), its networks (the genome
layout that holds their initial weights and its meta-genes), its action heads and the numba record
it lives in during a lifetime. Its update is the model module's (model_a.py: select_action_a and
learn_a; model_b.py: select_b and learn_b), which are generic in the record's sizes. The world kind
that runs it records its kernels for it (sim/registry.py: WorldKind.learners); a scenario picks its
learner with `[learner] model` (docs/howto/new-learner.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baldwin.config.genome import LAYOUT_A, LAYOUT_A_BEARING, LAYOUT_B, GenomeLayout
from baldwin.learn.model_a import LEARNER_A, LEARNER_A_BEARING
from baldwin.learn.model_b import LEARNER_B


@dataclass(frozen=True)
class LearnerKind:
    """One learner: its inputs, heads, genome layout and record."""

    id: str
    """The learner's id: `[learner] model` and a genome file's "scenario" key."""
    title: str
    """Its name in reports."""
    world: str
    """The world kind whose kernels run it."""
    state_names: tuple[str, ...]
    """Its inputs, in the state vector's order."""
    heads: tuple[tuple[str, ...], ...]
    """The choices of each action head (one softmax each, eq. 3.1)."""
    layout: GenomeLayout
    """The genome layout of its meta-genes and initial weights (Table 4.5)."""
    record: np.dtype
    """The numba record of a living learner (learn/learner.py: learner_fields)."""
    reference: str
    """Its class in the world's plain-Python reference (`LEARNERS` of that module)."""

    @property
    def n_state(self) -> int:
        return len(self.state_names)

    @property
    def n_actor_out(self) -> int:
        return sum(len(head) for head in self.heads)

    def check(self) -> None:
        """The record, the layout and the names tell the same sizes."""
        fields = self.record.fields
        assert self.layout.n_state == self.n_state == fields["s"][0].shape[0], self.id
        assert self.layout.n_actor_out == self.n_actor_out == fields["logits"][0].shape[0], self.id


MODEL_A = LearnerKind(
    "a", "Model A: energy-modulated actor-critic (3.1)", "a", ("bias", "energy", "distance"),
    (("SEARCH", "WAIT", "CAPTURE"),), LAYOUT_A, LEARNER_A, "LearnerA")
MODEL_A_BEARING = LearnerKind(
    "a_bearing", "Model A with the bearing of the nearest pack in view", "a", ("bias", "energy", "distance", "bearing"),
    (("SEARCH", "WAIT", "CAPTURE"),), LAYOUT_A_BEARING, LEARNER_A_BEARING, "LearnerABearing")
MODEL_B = LearnerKind(
    "b", "Model B: multi-head actor-critic, performance-modulated (3.2)", "b",
    ("bias", "average_reward", "yellow_proximity", "red_proximity", "green_proximity"),
    (("SEARCH", "CAPTURE"), ("YELLOW", "RED", "GREEN")),
    LAYOUT_B, LEARNER_B, "LearnerB")

LEARNERS: dict[str, LearnerKind] = {k.id: k for k in (MODEL_A, MODEL_A_BEARING, MODEL_B)}
for _kind in LEARNERS.values():
    _kind.check()
