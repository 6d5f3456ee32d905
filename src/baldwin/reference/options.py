"""Reference of the optional world features (sim/options.py): sensor noise, an actuator fault and
wandering targets, in plain Python, and the obstacles (reference/obstacles.py), whose moving discs
shove the body. Off (section absent or zero), every method is the identity.

Draws are counter-based, as in the kernels: draw i of a stream is `rng.uniform_at(key, i)`; noise
slot j of tick t uses draws 2 (8 t + j) and 2 (8 t + j) + 1.
"""

from __future__ import annotations

import dataclasses
import math

from baldwin import rng
from baldwin.reference.common import bounce_inside, wrap_angle
from baldwin.reference.obstacles import Obstacles
from baldwin.reference.robots import bumps

NOISE_SLOTS = 8


class WorldOptions:
    """The options of one simulation seed; `targets` are the objects (with x, y) that may wander; a
    maze settles them and the `robot` inside their cells."""

    def __init__(self, cfg, seed: int, targets: list, robot, robot_key: int | None = None):
        """`robot_key`: the key of a companion's noise and fault (default: the arena's, learner 0's)."""
        arena_key = rng.stream_key(seed, rng.STREAM_ARENA)
        robot_key = arena_key if robot_key is None else robot_key
        self.cfg = cfg
        self.noise = cfg.noise if cfg.noise is not None and cfg.noise.on else None
        self.fault = cfg.fault if cfg.fault is not None and cfg.fault.on else None
        self.walk = cfg.wander if cfg.wander is not None and cfg.wander.on else None
        self.noise_key = rng.sub_key(robot_key, rng.STREAM_NOISE)
        self.fault_ticks = range(0)
        if self.fault is not None:
            start = self.fault.start_tick
            spread = self.fault.start_spread_ticks
            if spread > 0:
                u = rng.uniform_at(rng.sub_key(robot_key, rng.STREAM_FAULT), 0)
                start += min(int(u * (spread + 1)), spread)
            end = start + self.fault.duration_ticks if self.fault.duration_ticks is not None else math.inf
            self.fault_ticks = (start, end)
        self.obstacles = Obstacles(cfg, arena_key)
        self.obstacles.settle([robot, *targets])
        self.wander_key = rng.sub_key(arena_key, rng.STREAM_WANDER)
        self.headings = [(2.0 * rng.uniform_at(self.wander_key, k) - 1.0) * math.pi for k in range(len(targets))]

    # --- sensor noise ---

    def _normal(self, tick: int, slot: int) -> float:
        i = 2 * (tick * NOISE_SLOTS + slot)
        u1 = 1.0 - rng.uniform_at(self.noise_key, i)
        u2 = rng.uniform_at(self.noise_key, i + 1)
        return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)

    def dropped(self, tick: int) -> bool:
        """Whether the whole detection of this tick is lost."""
        p = self.noise.dropout_probability if self.noise is not None else 0.0
        return p > 0.0 and rng.uniform_at(self.noise_key, 2 * tick * NOISE_SLOTS) < p

    def perceived(self, tick: int, seen, distance_slot: int, bearing_slot: int):
        """A sighting (anything with distance and bearing) as perceived this tick, or None."""
        if self.noise is None or seen is None:
            return seen
        distance, bearing = seen.distance, seen.bearing
        if self.noise.distance_sd_m > 0.0:
            noisy = distance + self.noise.distance_sd_m * self._normal(tick, distance_slot)
            distance = min(max(noisy, 0.0), self.cfg.sensor.range_m)
        if self.noise.bearing_sd_deg > 0.0:
            error = math.radians(self.noise.bearing_sd_deg) * self._normal(tick, bearing_slot)
            if error != 0.0:
                bearing = wrap_angle(bearing + error)
        return dataclasses.replace(seen, distance=distance, bearing=bearing)

    # --- actuator fault ---

    def wheels(self, tick: int, v_left: float, v_right: float) -> tuple[float, float]:
        """The wheel speeds the body gets this tick from the commanded ones."""
        if self.fault is None or not self.fault_ticks[0] <= tick < self.fault_ticks[1]:
            return v_left, v_right
        time = self.cfg.time
        if self.fault.envs is not None and time.phases[time.phase_at(tick)] not in self.fault.envs:
            return v_left, v_right  # a phase of a healthy environment
        keep = 1.0 - self.fault.speed_loss_fraction
        return (v_left, v_right * keep) if self.fault.wheel == "right" else (v_left * keep, v_right)

    # --- moving discs ---

    def shove(self, tick: int, robot, others: list) -> None:
        """After the discs' step of tick `tick` (> 0): a body a moving disc has stepped into is pushed out
        as after its own move; it stays where it is if that would wedge it or overlap another learner."""
        obstacles = self.obstacles
        if tick == 0 or not obstacles.moving or not obstacles.shoved(robot):
            return
        x0, y0 = robot.x, robot.y
        obstacles.collide(robot, x0, y0)
        if others and (robot.x, robot.y) != (x0, y0) and bumps(self.cfg, robot, others):
            robot.x, robot.y = x0, y0

    # --- wandering targets ---

    def wander(self, tick: int, targets: list) -> None:
        """At the start of tick `tick` (> 0): each target turns, steps and bounces off the arena's walls;
        a step across an obstacle wall is not taken and the target turns back ([wander-walls])."""
        if self.walk is None or tick == 0:
            return
        cfg, n = self.cfg, len(targets)
        step = self.walk.speed_cm_s / 100.0 * cfg.time.tick_s
        turn = math.radians(self.walk.turn_deg_s) * cfg.time.tick_s
        x_max = max(0.0, cfg.arena.width_m / 2 - self.walk.wall_margin_m)
        y_max = max(0.0, cfg.arena.length_m / 2 - self.walk.wall_margin_m)
        for k, target in enumerate(targets):
            u = rng.uniform_at(self.wander_key, n * tick + k)
            h = wrap_angle(self.headings[k] + (2.0 * u - 1.0) * turn)
            x, y, h = bounce_inside(target.x + step * math.cos(h), target.y + step * math.sin(h), h, x_max, y_max)
            if self.obstacles.crosses(target.x, target.y, x, y):  # [wander-walls]: it stays and turns back
                self.headings[k] = wrap_angle(h + math.pi)
            else:
                target.x, target.y, self.headings[k] = x, y, h
