"""The procedural maze (docs/scenarios.md, [obstacles.maze]) as rules: a perfect maze (every cell
reachable, no loop) carved per simulation seed, the same in every run and different across seeds,
extra openings that add loops, every target reachable, the body never inside a wall, and narrow
passages refused. Kernel / reference equivalence of whole lifetimes with a maze is in
tests/test_equivalence_a.py and _b.py (OPTIONS)."""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest

from baldwin import rng
from baldwin.config import load_scenario
from baldwin.errors import ConfigError
from baldwin.evolve.genome import LAYOUT_A, LAYOUT_B
from baldwin.reference import scenario_a as ref_a
from baldwin.reference import scenario_b as ref_b
from baldwin.reference.obstacles import closest_point
from baldwin.sim import scenario_a, scenario_b
from conftest import scenario_with

SLACK_M = 1e-9


def maze_cfg(kind="a", cells=(5, 7), fraction=0.0, **more):
    maze = {"cells_x": cells[0], "cells_y": cells[1], "extra_openings_fraction": fraction}
    return scenario_with(kind, **{"obstacles.maze": maze}, **more)


def kernel_world(cfg, seed):
    """(world record, params record) of the kernel at tick 0; the caller keeps the arrays alive."""
    module, make, new = ((scenario_a, scenario_a.params_a, scenario_a.start_world_a) if cfg.scenario == "a"
                         else (scenario_b, scenario_b.params_b, scenario_b.start_world_b))
    params = make(cfg)
    worlds = new(params, np.uint64(rng.stream_key(seed, rng.STREAM_ARENA)))
    return worlds, params


def walls_of(worlds) -> list[tuple[float, float, float, float]]:
    w = worlds[0]
    n = int(w["n_walls"])
    return list(zip(*(w[f][:n].tolist() for f in ("wall_x0", "wall_y0", "wall_x1", "wall_y1"))))


def targets_of(cfg, worlds) -> list[tuple[float, float]]:
    w = worlds[0]
    if cfg.scenario == "a":
        n = len(cfg.packs.layout)
        return list(zip(w["pack_x"][:n].tolist(), w["pack_y"][:n].tolist()))
    n = len(cfg.bots.layout)
    return list(zip(w["bot_x"][:n].tolist(), w["bot_y"][:n].tolist()))


def cell_graph(cfg, walls):
    """Neighbouring cells joined unless a wall lies on their shared side: {cell: set of cells}."""
    maze = cfg.obstacles.maze
    nx, ny = maze.cells_x, maze.cells_y
    cw, cl = maze.cell_size_m(cfg.arena.width_m, cfg.arena.length_m)
    hw, hl = cfg.arena.width_m / 2, cfg.arena.length_m / 2
    blocked = set()
    for x0, y0, x1, y1 in walls:
        mx, my = (x0 + x1) / 2, (y0 + y1) / 2
        if x0 == x1:  # on the side between (i - 1, j) and (i, j)
            i, j = round((x0 + hw) / cw), math.floor((my + hl) / cl)
            blocked.add(((i - 1, j), (i, j)))
        else:
            i, j = math.floor((mx + hw) / cw), round((y0 + hl) / cl)
            blocked.add(((i, j - 1), (i, j)))
    graph = {(i, j): set() for i in range(nx) for j in range(ny)}
    for i in range(nx):
        for j in range(ny):
            for a, b in (((i, j), (i + 1, j)), ((i, j), (i, j + 1))):
                if b in graph and (a, b) not in blocked:
                    graph[a].add(b)
                    graph[b].add(a)
    return graph, blocked


def reachable(graph, start=(0, 0)) -> set:
    seen, queue = {start}, deque([start])
    while queue:
        for nxt in graph[queue.popleft()]:
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return seen


SIZES = [("a", (5, 7)), ("a", (2, 3)), ("a", (9, 13)), ("a", (1, 6)), ("b", (6, 6)), ("b", (15, 15))]


@pytest.mark.parametrize("kind, cells", SIZES)
def test_the_maze_is_perfect_every_cell_reachable_and_no_loop(kind, cells):
    cfg = maze_cfg(kind, cells)
    nx, ny = cells
    for seed in range(12):
        worlds, _ = kernel_world(cfg, seed)
        walls = walls_of(worlds)
        graph, blocked = cell_graph(cfg, walls)
        assert len(blocked) == len(walls)  # every wall on its own cell side
        assert reachable(graph) == set(graph)  # connected (BFS over cells) ...
        passages = sum(len(v) for v in graph.values()) // 2
        assert passages == nx * ny - 1 and len(walls) == (nx - 1) * (ny - 1)  # ... with no loop: a tree


@pytest.mark.parametrize("fraction", [0.25, 0.5, 1.0])
def test_extra_openings_add_loops_and_keep_every_cell_reachable(fraction):
    cfg = maze_cfg("a", (5, 7), fraction)
    kept = 4 * 6  # (cells_x - 1) (cells_y - 1) walls of the perfect maze
    for seed in range(8):
        worlds, _ = kernel_world(cfg, seed)
        walls = walls_of(worlds)
        assert len(walls) == kept - int(fraction * kept + 0.5)
        graph, _ = cell_graph(cfg, walls)
        assert reachable(graph) == set(graph)
    perfect, _ = kernel_world(maze_cfg("a", (5, 7)), 3)
    looped, _ = kernel_world(cfg, 3)
    assert set(walls_of(looped)) < set(walls_of(perfect))  # the same maze with some walls taken out


def test_the_maze_is_the_same_per_seed_and_differs_across_seeds():
    cfg = maze_cfg("a", (5, 7))
    mazes = [tuple(walls_of(kernel_world(cfg, seed)[0])) for seed in range(20)]
    assert mazes == [tuple(walls_of(kernel_world(cfg, seed)[0])) for seed in range(20)]
    assert len(set(mazes)) == 20
    reference = [tuple((w.x0_m, w.y0_m, w.x1_m, w.y1_m) for w in ref_a.World(cfg, seed).options.obstacles.walls)
                 for seed in range(20)]
    assert reference == mazes  # the reference carves the same walls, bit for bit


def test_the_config_walls_come_first_then_the_maze():
    static = [{"x0_m": -0.9, "y0_m": 0.1, "x1_m": 0.9, "y1_m": 0.1}, {"x0_m": 0.3, "y0_m": -1.0, "x1_m": 0.3, "y1_m": -0.2}]
    cfg = maze_cfg("a", (5, 7), **{"obstacles.walls": static})
    walls = walls_of(kernel_world(cfg, 4)[0])
    assert walls[:2] == [(-0.9, 0.1, 0.9, 0.1), (0.3, -1.0, 0.3, -0.2)]
    assert walls[2:] == walls_of(kernel_world(maze_cfg("a", (5, 7)), 4)[0])


def distance_to_walls(walls, x, y) -> float:
    best = math.inf
    for wall in walls:
        qx, qy = closest_point(wall, x, y)
        best = min(best, math.hypot(x - qx, y - qy))
    return best


@pytest.mark.parametrize("kind, cells, more", [
    ("a", (5, 7), {}), ("a", (4, 5), {}), ("a", (9, 13), {}),  # 4 x 5: cell sides on the packs' x = 0 and +-0.625
    ("a", (6, 9), {"packs.random_positions": {"min_spacing_m": 0.4, "wall_clearance_m": 0.2, "max_attempts": 1000}}),
    ("b", (6, 6), {}), ("b", (15, 15), {})])
def test_every_target_and_the_start_lie_clear_of_the_walls_in_a_connected_maze(kind, cells, more):
    """The robot can stand on every pack (capture distance 0) and touch every ColorBot from its own
    cell, and every cell is reachable from the start's: every target is reachable."""
    cfg = maze_cfg(kind, cells, **more)
    r = cfg.physics.body_radius_m
    hw, hl = cfg.arena.width_m / 2, cfg.arena.length_m / 2
    reference = ref_a.World if kind == "a" else ref_b.World
    for seed in range(10):
        worlds, _ = kernel_world(cfg, seed)
        walls = reference(cfg, seed).options.obstacles.walls
        assert [(w.x0_m, w.y0_m, w.x1_m, w.y1_m) for w in walls] == walls_of(worlds)
        start = (float(worlds[0]["x"]), float(worlds[0]["y"]))
        for x, y in [start, *targets_of(cfg, worlds)]:
            assert distance_to_walls(walls, x, y) >= r - SLACK_M
            assert abs(x) <= hw - r + SLACK_M and abs(y) <= hl - r + SLACK_M
        graph, _ = cell_graph(cfg, walls_of(worlds))
        assert reachable(graph) == set(graph)


def test_a_pack_on_a_cell_side_is_moved_inside_its_cell():
    """4 x 5 cells of 0.625 x 0.7 m put cell sides through the layout's packs (x = 0, +-0.625): each
    is moved a body radius inside its cell, the same in the kernel and the reference."""
    cfg = maze_cfg("a", (4, 5), **{"packs.position_jitter_m": 0.0})
    worlds, _ = kernel_world(cfg, 0)
    packs = targets_of(cfg, worlds)
    r = cfg.physics.body_radius_m
    assert packs[8][0] == pytest.approx(r) and packs[0][0] == pytest.approx(-0.625 + r)  # x = 0 lies in cell 2
    assert packs == [(p.x, p.y) for p in ref_a.World(cfg, 0).packs]


class Track:
    def __init__(self):
        self.poses = []

    def tick(self, world):
        self.poses.append((world.robot.x, world.robot.y))

    def decision(self, *_):
        pass

    def learned(self, *_):
        pass


@pytest.mark.parametrize("kind", ["a", "b"])
def test_the_body_never_ends_a_tick_inside_a_wall(kind):
    """Whole short lifetimes of random learners (mostly CAPTUREs that drive into walls): after every
    tick the body keeps a body radius from every wall, and it does press against them."""
    short = {"time.lifetime_ticks": 2400, "time.phase_ticks": 600} if kind == "a" else \
        {"time.lifetime_ticks": 3000, "time.phase_ticks": 1000}
    cfg = maze_cfg(kind, (5, 7) if kind == "a" else (7, 7), **short, **{"obstacles.occlude_sensor": False})
    layout = LAYOUT_A if kind == "a" else LAYOUT_B
    run = ref_a.run_lifetime if kind == "a" else ref_b.run_lifetime
    r = cfg.physics.body_radius_m
    closest, moved = math.inf, 0
    for i, genome in enumerate(layout.random(rng.derive_key("maze", 1), 6)):
        track = Track()
        run(cfg, genome, seed=i, recorder=track)
        walls = (ref_a.World if kind == "a" else ref_b.World)(cfg, i).options.obstacles.walls
        for (x0, y0), (x, y) in zip(track.poses, track.poses[1:]):
            d = distance_to_walls(walls, x, y)
            assert d >= r - SLACK_M, (i, x, y, d)
            closest = min(closest, d)
            moved += (x, y) != (x0, y0)
    assert moved > 1000 and closest < r + 1e-6  # it drove, and it was held at contact


@pytest.mark.parametrize("kind, cells, expected", [("a", (10, 7), "0.25 x 0.5 m"), ("b", (16, 2), "0.25 x 2 m")])
def test_passages_narrower_than_the_body_allows_are_refused_in_one_line(kind, cells, expected):
    with pytest.raises(ConfigError) as err:
        maze_cfg(kind, cells)
    message = str(err.value)
    assert "\n" not in message and "obstacles.maze" in message and expected in message and "0.255 m" in message


@pytest.mark.parametrize("maze", [{"cells_x": 0, "cells_y": 3}, {"cells_x": 17, "cells_y": 3},
                                  {"cells_x": 2.0, "cells_y": 3}, {"cells_x": True, "cells_y": 3},
                                  {"cells_x": 3, "cells_y": 3, "extra_openings_fraction": 1.5},
                                  {"cells_x": 3}, {"cells_x": 3, "cells_y": 3, "cells_z": 1}])
def test_bad_maze_values_are_refused_in_one_line(maze):
    with pytest.raises(ConfigError) as err:
        scenario_with("a", **{"obstacles.maze": maze})
    assert "\n" not in str(err.value) and "obstacles.maze" in str(err.value)


def test_a_maze_hides_packs_behind_its_walls():
    """With occlusion, a maze lets the robot see fewer packs from the same lives than without it."""
    short = {"time.lifetime_ticks": 2400, "time.phase_ticks": 600}
    seen = {}
    for occlude in (True, False):
        cfg = maze_cfg("a", (5, 7), **short, **{"obstacles.occlude_sensor": occlude})
        total = 0
        for seed in range(6):
            world = ref_a.World(cfg, seed)
            for _ in range(180):  # a full turn of SEARCHes
                world.run_action(ref_a.SEARCH)
                total += world.sighting is not None
        seen[occlude] = total
    assert seen[True] < seen[False]


def test_the_shipped_maze_task_runs_alike_in_kernel_and_reference():
    from test_equivalence_a import MANY, assert_same_lifetime

    cfg = load_scenario("a_maze")
    assert len(walls_of(kernel_world(cfg, 1000)[0])) == 4 * 6 - 5  # a fifth of the 24 walls opened again
    short = scenario_with("a_maze", **{"time.lifetime_ticks": 3000, "time.phase_ticks": 750})
    for i, genome in enumerate(MANY[:3]):
        assert_same_lifetime(short, genome, seed=1000 + i)


@pytest.mark.parametrize("kind", ["a", "b"])
def test_every_learner_of_an_arena_starts_clear_of_the_maze_walls(kind):
    """[robots]: each companion's start pose is settled in its cell too (the kernel's arena equals the
    reference's with a maze: tests/test_robots.py)."""
    cfg = maze_cfg(kind, (5, 7) if kind == "a" else (7, 7), **{"robots.count": 6})
    reference = ref_a.World if kind == "a" else ref_b.World
    for seed in range(5):
        worlds = [reference(cfg, seed)]
        for _ in range(5):
            worlds.append(reference(cfg, seed, worlds))
        walls = worlds[0].options.obstacles.walls
        for w in worlds:
            assert w.options.obstacles.walls == walls  # one maze per arena
            assert distance_to_walls(walls, w.robot.x, w.robot.y) >= cfg.physics.body_radius_m - SLACK_M


def test_wandering_colorbots_do_not_pass_through_walls():
    """[wander-walls]: a wall across the whole arena keeps every wanderer on its side, in the kernel
    (through the env's world record) as in the reference."""
    import gymnasium as gym

    cfg = scenario_with("b", **{"wander.speed_cm_s": 6.0, "wander.turn_deg_s": 40.0,
                               "obstacles.walls": [{"x0_m": -2.0, "y0_m": 0.05, "x1_m": 2.0, "y1_m": 0.05}]})
    world = ref_b.World(cfg, 5)
    sides = [b.y > 0.05 for b in world.bots]
    for tick in range(1, 4001):
        world.options.wander(tick, world.bots)
        assert [b.y > 0.05 for b in world.bots] == sides, f"a ColorBot crossed the wall at tick {tick}"
    env = gym.make("baldwin/ColorsB-v0", scenario=cfg)
    env.reset(seed=5)
    w = env.unwrapped._worlds[0]
    kernel_sides = [bool(y > 0.05) for y in w["bot_y"][: len(cfg.bots.layout)]]
    for _ in range(200):
        *_, done, truncated, _ = env.step(env.action_space.sample())
        assert [bool(y > 0.05) for y in w["bot_y"][: len(cfg.bots.layout)]] == kernel_sides
        if done or truncated:
            break
