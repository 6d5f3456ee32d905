"""Moving disc obstacles (docs/scenarios.md [obstacles], `speed_cm_s` of a disc) as rules: the discs
move, stay inside their bounds, never cross a wall or enter another disc, repeat per seed and differ
across seeds, move the same in the kernel and the reference; the body never ends a tick inside a
disc unless wedged, a disc walking into a standing robot shoves it; speed 0 is the static world bit
for bit; bad values are refused in one line. Kernel / reference equivalence of whole lifetimes is in
tests/test_equivalence_a.py, _b.py (OPTIONS) and tests/test_robots.py ([robots] count = 3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baldwin import rng
from baldwin.config import config_digest, load_scenario
from baldwin.errors import ConfigError
from baldwin.evolve.genome import LAYOUT_A, LAYOUT_B
from baldwin.reference import scenario_a as ref_a
from baldwin.reference import scenario_b as ref_b
from baldwin.reference.obstacles import Obstacles, closest_point
from baldwin.sim import scenario_a, scenario_b
from conftest import scenario_with
from test_options import outcome, same, short

SLACK_M = 1e-9
MOVING = [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.15, "speed_cm_s": 4.0, "turn_deg_s": 30.0},
          {"x_m": 0.5, "y_m": 1.0, "radius_m": 0.2, "speed_cm_s": 3.0, "turn_deg_s": 90.0},
          {"x_m": -0.6, "y_m": -0.9, "radius_m": 0.12}]  # a static pillar among them
MOVING_B = [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.2, "speed_cm_s": 4.0, "turn_deg_s": 30.0},
            {"x_m": 1.0, "y_m": -1.0, "radius_m": 0.15, "speed_cm_s": 2.0, "turn_deg_s": 60.0}]
REFERENCE = {"a": ref_a, "b": ref_b}
LAYOUTS = {"a": LAYOUT_A, "b": LAYOUT_B}


def moving(kind="a", discs=None, **more):
    return short(kind, **{"obstacles.discs": discs or (MOVING if kind == "a" else MOVING_B)}, **more)


class Track:
    """A recorder of the body and of every disc after each tick."""

    def __init__(self):
        self.poses, self.discs = [], []

    def tick(self, world):
        self.poses.append((world.robot.x, world.robot.y))
        self.discs.append([(d.x, d.y) for d in world.options.obstacles.discs])

    def decision(self, *_):
        pass

    def learned(self, *_):
        pass


def tracks(cfg, n=4):
    run = REFERENCE[cfg.scenario].run_lifetime
    out = []
    for i, genome in enumerate(LAYOUTS[cfg.scenario].random(rng.derive_key("moving", 1, cfg.scenario), n)):
        track = Track()
        run(cfg, genome, seed=i, recorder=track)
        out.append(track)
    return out


@pytest.mark.parametrize("kind", ["a", "b"])
def test_discs_move_and_stay_inside_their_bounds(kind):
    cfg = moving(kind)
    r_body = cfg.physics.body_radius_m
    for track in tracks(cfg):
        path = np.array(track.discs)  # ticks x discs x 2
        for i, d in enumerate(cfg.obstacles.discs):
            x_max = cfg.arena.width_m / 2 - d.radius_m - 2 * r_body
            y_max = cfg.arena.length_m / 2 - d.radius_m - 2 * r_body
            assert np.all(np.abs(path[:, i, 0]) <= x_max) and np.all(np.abs(path[:, i, 1]) <= y_max)
            steps = np.hypot(*np.diff(path[:, i], axis=0).T)
            if d.moving:  # a step a tick (or none, or shorter, at a wall): it walks about
                assert np.all(steps <= d.speed_cm_s / 100 * cfg.time.tick_s + 1e-12)
                assert np.ptp(path[:, i, 0]) > 0.3 or np.ptp(path[:, i, 1]) > 0.3
            else:
                assert np.all(steps == 0.0)


def test_discs_move_the_same_per_seed_differ_across_seeds_and_in_the_kernel():
    """The discs' walk depends on the arena key and the tick alone: the kernel's world record holds the
    reference's positions bit for bit after every action, and the learner's actions do not change it."""
    cfg = moving("a")
    params = scenario_a.params_a(cfg)
    ends = []
    for seed in range(4):
        worlds = scenario_a.start_world_a(params, np.uint64(rng.stream_key(seed, rng.STREAM_ARENA)))
        world = ref_a.World(cfg, seed)
        actions = [scenario_a.SEARCH, scenario_a.CAPTURE, scenario_a.WAIT]
        while not world.over:
            action = actions[world.tick % 3]
            scenario_a.step_world_a(worlds, params, action)
            world.run_action(action)
            assert worlds[0]["tick"] == world.tick
            assert worlds[0]["disc_x"][:3].tolist() == [d.x for d in world.options.obstacles.discs]
            assert worlds[0]["disc_y"][:3].tolist() == [d.y for d in world.options.obstacles.discs]
            assert (worlds[0]["x"], worlds[0]["y"]) == (world.robot.x, world.robot.y)
        alone = Obstacles(cfg, rng.stream_key(seed, rng.STREAM_ARENA))  # no robot: the same walk
        for tick in range(world.tick):
            alone.move(tick)
        assert [(d.x, d.y) for d in alone.discs] == [(d.x, d.y) for d in world.options.obstacles.discs]
        ends.append(tuple(worlds[0]["disc_x"][:2].tolist()))
    assert len(set(ends)) == 4


def distance_to_walls(walls, x, y) -> float:
    return min((math.hypot(x - q[0], y - q[1]) for q in (closest_point(w, x, y) for w in walls)), default=math.inf)


@pytest.mark.parametrize("kind, more", [
    ("a", {"obstacles.maze": {"cells_x": 3, "cells_y": 4, "extra_openings_fraction": 0.3}}),
    ("a", {"obstacles.walls": [{"x0_m": -0.9, "y0_m": 0.4, "x1_m": 0.9, "y1_m": 0.4}]}),
    ("b", {"obstacles.maze": {"cells_x": 4, "cells_y": 4}})])
def test_a_moving_disc_keeps_a_body_diameter_from_every_wall_and_disc(kind, more):
    """So it never crosses a wall or enters another disc, and the robot always fits between."""
    cfg = moving(kind, **more)
    discs = cfg.obstacles.discs
    room = 2 * cfg.physics.body_radius_m
    nearest = math.inf
    for seed, track in enumerate(tracks(cfg, 3)):
        walls = REFERENCE[kind].World(cfg, seed).options.obstacles.walls
        for placed in track.discs:
            for i, (x, y) in enumerate(placed):
                if not discs[i].moving:
                    continue
                gap = distance_to_walls(walls, x, y) - discs[i].radius_m - room
                assert gap >= -SLACK_M
                nearest = min(nearest, gap)
                for j, (u, v) in enumerate(placed):
                    if j != i:
                        assert math.hypot(x - u, y - v) - discs[i].radius_m - discs[j].radius_m - room >= -SLACK_M
    assert nearest < 0.01  # they do come to the walls


@pytest.mark.parametrize("kind, more", [("a", {}), ("b", {}), ("a", {"obstacles.maze": {"cells_x": 3, "cells_y": 4}}),
                                        ("a", {"obstacles.occlude_sensor": False}),
                                        ("a", {"obstacles.walls": [{"x0_m": -0.9, "y0_m": 0.4, "x1_m": 0.9, "y1_m": 0.4}]})])
def test_the_body_never_ends_a_tick_inside_a_disc(kind, more):
    """Moving or not: a moving disc keeps a body diameter from every other obstacle, so the shove out
    along its centre line never wedges a lone learner; and the body does touch the discs."""
    cfg = moving(kind, **more)
    r = cfg.physics.body_radius_m
    closest = {True: math.inf, False: math.inf}
    for track in tracks(cfg):
        for (x, y), placed in zip(track.poses, track.discs):
            for (u, v), d in zip(placed, cfg.obstacles.discs):
                gap = math.hypot(x - u, y - v) - d.radius_m - r
                assert gap >= -SLACK_M, (x, y, u, v)
                closest[d.moving] = min(closest[d.moving], gap)
    assert closest[True] < 1e-6


def test_a_disc_walking_into_a_standing_robot_shoves_it():
    """A robot that only WAITs never moves by itself: every change of its place is a disc's shove, and it
    ends every tick clear of the disc; the kernel shoves it the same."""
    big = [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.5, "speed_cm_s": 5.0, "turn_deg_s": 20.0}]
    cfg = moving("a", big, **{"packs.layout": [{"env": "ENV1", "x_m": 1.2, "y_m": 1.7}], "obstacles.occlude_sensor": False})
    params = scenario_a.params_a(cfg)
    shoved = 0
    for seed in range(6):
        world = ref_a.World(cfg, seed)
        worlds = scenario_a.start_world_a(params, np.uint64(rng.stream_key(seed, rng.STREAM_ARENA)))
        start = (world.robot.x, world.robot.y)
        while world.tick < 2000:
            world.run_action(ref_a.WAIT)
            scenario_a.step_world_a(worlds, params, scenario_a.WAIT)
            disc = world.options.obstacles.discs[0]
            assert math.hypot(world.robot.x - disc.x, world.robot.y - disc.y) >= 0.5 + 0.085 - SLACK_M
            assert (worlds[0]["x"], worlds[0]["y"]) == (world.robot.x, world.robot.y)
        shoved += (world.robot.x, world.robot.y) != start
    assert shoved >= 2


@pytest.mark.parametrize("kind", ["a", "b"])
def test_speed_zero_is_the_static_world_bit_for_bit(kind):
    static = [{"x_m": 0.3, "y_m": -0.4, "radius_m": 0.2}, {"x_m": -0.5, "y_m": 0.6, "radius_m": 0.15}]
    zero = [{**d, "speed_cm_s": 0.0, "turn_deg_s": 45.0 * i} for i, d in enumerate(static)]
    a, b = short(kind, **{"obstacles.discs": zero}), short(kind, **{"obstacles.discs": static})
    assert same(outcome(a), outcome(b))  # a turn without a speed changes nothing
    plain_zero = short(kind, **{"obstacles.discs": [{**d, "speed_cm_s": 0.0} for d in static]})
    assert config_digest(plain_zero) == config_digest(b)  # speed 0 is stored as a static disc
    assert not same(outcome(moving(kind)), outcome(short(kind, **{"obstacles.discs": [
        {k: v for k, v in d.items() if k not in ("speed_cm_s", "turn_deg_s")} for d in (MOVING if kind == "a" else MOVING_B)]})))


def test_a_static_disc_is_stored_as_before():
    dumped = load_scenario("a_obstacles").model_dump()["obstacles"]["discs"]
    assert all(set(d) == {"x_m", "y_m", "radius_m"} for d in dumped)
    assert set(load_scenario("a_moving_obstacles").model_dump()["obstacles"]["discs"][0]) >= {"speed_cm_s", "turn_deg_s"}


@pytest.mark.parametrize("disc, expected", [
    ({"speed_cm_s": -1.0}, "speed_cm_s"), ({"speed_cm_s": True}, "speed_cm_s"), ({"speed_cm_s": 1001.0}, "speed_cm_s"),
    ({"speed_cm_s": 2.0, "turn_deg_s": 4000.0}, "turn_deg_s"), ({"speed_cm_s": 2.0, "turn_deg_s": "fast"}, "turn_deg_s"),
    ({"speed_cm_s": 2.0, "x_m": 1.0}, "(0.32 m) inside every wall"),  # 1.25 - 0.15 - 0.17 = 0.93
    ({"speed_cm_s": 2.0, "y_m": -1.5}, "(0.32 m) inside every wall"),
    ({"speed_cm_s": 30.0}, "not shorter than the disc's radius"),  # 15 cm a tick, radius 15 cm
    ({"speed_cm_s": 2.0, "heading_deg": 90.0}, "heading_deg"),
    ({"speed_cm_s": 2.0, "more": {"obstacles.walls": [{"x0_m": -1.0, "y0_m": 0.3, "x1_m": 1.0, "y1_m": 0.3}]}},
     "nearer obstacles.walls[0]"),
    ({"speed_cm_s": 2.0, "more": {"obstacles.maze": {"cells_x": 5, "cells_y": 7}}}, "at least 0.64 m a side"),
    ({"speed_cm_s": 2.0, "beside": {"x_m": 0.4, "y_m": 0.0, "radius_m": 0.1}}, "nearer obstacles.discs[1]")])
def test_bad_moving_disc_values_are_refused_in_one_line(disc, expected):
    disc = dict(disc)
    more, beside = disc.pop("more", {}), disc.pop("beside", None)
    discs = [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.15, **disc}] + ([beside] if beside else [])
    with pytest.raises(ConfigError) as err:
        scenario_with("a", **{"obstacles.discs": discs}, **more)
    message = str(err.value)
    assert "\n" not in message and "obstacles.discs" in message and expected in message, message


def test_the_shipped_task_runs_in_both_tools():
    cfg = load_scenario("a_moving_obstacles")
    assert cfg.obstacles.moving and cfg.obstacles.occlude_sensor
    kind = scenario_b if cfg.scenario == "b" else scenario_a
    assert kind.params_a(cfg)[0]["discs_move"]
