"""Reference of several learners in one arena ([robots], sim/robots.py): the companions' streams,
start poses and bodies, in plain Python."""

from __future__ import annotations

from baldwin import rng
from baldwin.reference.common import Robot, SplitMix64, start_pose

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
    """A start pose from `stream`, drawn again (up to MAX_START_DRAWS times) while it overlaps `earlier`."""
    for _ in range(MAX_START_DRAWS):
        robot = start_pose(stream, half_width, half_length)
        if not overlapping(cfg, robot.x, robot.y, earlier):
            break
    return robot
