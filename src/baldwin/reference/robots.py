"""Reference of several learners in one arena ([robots], sim/robots.py): the companions' streams,
start poses and bodies, in plain Python."""

from __future__ import annotations

from baldwin import rng
from baldwin.reference.common import Robot, SplitMix64, start_pose
from baldwin.reference.obstacles import settle_in_cell

MAX_START_DRAWS = 1000


def companion_key(key: int, j: int) -> int:
    """Companion j's stream key derived from an arena or a policy key."""
    return rng.sub_key(rng.sub_key(key, rng.STREAM_COMPANIONS), j)


def overlapping(cfg, x: float, y: float, others: list[Robot]) -> bool:
    contact = 2.0 * cfg.physics.body_radius_m
    return any((x - o.x) * (x - o.x) + (y - o.y) * (y - o.y) < contact * contact for o in others)


def bumps(cfg, robot: Robot, others: list[Robot]) -> bool:
    """Whether `robot`'s body overlaps another learner's."""
    return overlapping(cfg, robot.x, robot.y, others)


def companion_pose(cfg, stream: SplitMix64, earlier: list[Robot], half_width: float, half_length: float) -> Robot:
    """A start pose from `stream`, drawn again (up to MAX_START_DRAWS times) while it overlaps `earlier`;
    in a maze each pose drawn is first settled in its cell."""
    for _ in range(MAX_START_DRAWS):
        robot = start_pose(stream, half_width, half_length)
        settle_in_cell(cfg, robot)
        if not overlapping(cfg, robot.x, robot.y, earlier):
            break
    return robot


def run_arena(world_type, learner_type, cfg, genomes, seed: int, recorder=None) -> list:
    """The lifetimes of len(genomes) learners sharing one arena (sim/arena_a.py, arena_b.py), tick by
    tick: every living learner acts and closes its tick, then the targets and the discs step, the
    moving discs shove the bodies and the robots start the next tick, then the learners whose action ended learn and choose again. `world_type` and
    `learner_type` are a scenario's World and Learner; a `recorder` is told every learner's ticks."""
    worlds: list = []
    for _ in genomes:
        worlds.append(world_type(cfg, seed, worlds) if worlds else world_type(cfg, seed))
    for w in worlds:
        w.others = [o.robot for o in worlds if o is not w]
        w.recorder = recorder
    policy_key = rng.stream_key(seed, rng.STREAM_POLICY)
    learners = [learner_type(g, policy_key if j == 0 else companion_key(policy_key, j), w)
                for j, (g, w) in enumerate(zip(genomes, worlds))]
    alive = [begin(w, learner) for w, learner in zip(worlds, learners)]
    while any(alive):
        ended = {}
        for j, w in enumerate(worlds):
            if alive[j]:
                ended[j] = w.act()
                if w.end_tick():
                    w.finish_action()
                    alive[j] = False
        living = [j for j in range(len(worlds)) if alive[j]]
        if living:
            worlds[0].advance_targets(worlds[living[0]].tick)
        for j in living:  # in row order: a shoved body keeps clear of the bodies as they stand
            worlds[j].options.shove(worlds[j].tick, worlds[j].robot, worlds[j].others)
        for j in living:
            worlds[j].sense()
        for j in living:
            w, learner = worlds[j], learners[j]
            if w.action_done(ended[j]):
                alive[j] = learner.learn(w, w.finish_action()) and begin(w, learner)
    return [learner.result(w) for learner, w in zip(learners, worlds)]


def begin(world, learner) -> bool:
    """The learner's next decision, begun in its world; False when its policy is not finite."""
    chosen = learner.decide(world)
    if chosen is None:
        return False
    world.begin_action(*chosen)
    return True
