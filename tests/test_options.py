"""The optional world features (docs/scenarios.md: [noise], [fault], [wander], [obstacles]) as rules: off they
change nothing bit for bit, on they do what they say, deterministically per seed. Their kernel /
reference equivalence is in tests/test_equivalence_a.py and test_equivalence_b.py (OPTIONS)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baldwin import rng
from baldwin.errors import ConfigError
from baldwin.evolve.genome import LAYOUT_A, LAYOUT_B
from baldwin.config import config_digest, load_scenario
from baldwin.sim import scenario_a, scenario_b
from baldwin.simulate import run_population
from conftest import scenario_with

SHORT = {"time.lifetime_ticks": 2400, "time.phase_ticks": 600}
SHORT_B = {"time.lifetime_ticks": 3000, "time.phase_ticks": 1000}


def short(kind, **options):
    return scenario_with(kind, **(SHORT if kind == "a" else SHORT_B), **options)
GENOMES = {"a": LAYOUT_A.random(rng.derive_key("options", 1), 24), "b": LAYOUT_B.random(rng.derive_key("options", 2), 24)}


def outcome(cfg):
    r = run_population(cfg, GENOMES[cfg.scenario], np.arange(len(GENOMES[cfg.scenario])))
    return r.ticks, r.counts, r.fitness, r.mean_energy


def same(x, y) -> bool:
    return all(np.array_equal(a, b) for a, b in zip(x, y))


ZERO = [{"noise.distance_sd_m": 0.0, "noise.bearing_sd_deg": 0.0, "noise.dropout_probability": 0.0},
        {"fault.speed_loss_fraction": 0.0, "fault.start_tick": 5}, {"wander.speed_cm_s": 0.0, "wander.turn_deg_s": 90.0},
        {"obstacles.discs": [], "obstacles.walls": [], "obstacles.occlude_sensor": True}]


@pytest.mark.parametrize("kind", ["a", "b"])
@pytest.mark.parametrize("zero", ZERO, ids=["noise", "fault", "wander", "obstacles"])
def test_zero_strength_is_the_plain_world_bit_for_bit(kind, zero):
    assert same(outcome(short(kind, **zero)), outcome(short(kind)))


@pytest.mark.parametrize("kind", ["a", "b"])
@pytest.mark.parametrize("on", [{"noise.distance_sd_m": 0.05}, {"noise.dropout_probability": 0.2},
                                {"fault.speed_loss_fraction": 0.5}, {"wander.speed_cm_s": 2.0},
                                {"obstacles.discs": [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.4}]},
                                {"obstacles.maze": {"cells_x": 4, "cells_y": 5}},
                                {"obstacles.discs": [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.4, "speed_cm_s": 3.0}]}],
                         ids=["distance", "dropout", "fault", "wander", "obstacles", "maze", "moving-discs"])
def test_an_option_on_changes_the_lives_and_repeats_per_seed(kind, on):
    cfg = short(kind, **on)
    first = outcome(cfg)
    assert same(first, outcome(cfg))
    assert not same(first, outcome(short(kind)))


def test_absent_sections_keep_the_stored_config_and_its_hash():
    cfg = load_scenario("a")
    assert not {"noise", "fault", "wander"} & set(cfg.model_dump())
    assert config_digest(cfg) == config_digest(scenario_with("a"))
    assert "noise" in scenario_with("a", **{"noise.distance_sd_m": 0.1}).model_dump()
    # the keys added since (a fault's environments, a maze) are not stored when unset
    assert "envs" not in load_scenario("a_fault").model_dump()["fault"]
    assert "maze" not in load_scenario("a_obstacles").model_dump()["obstacles"]


@pytest.mark.parametrize("key, value", [("noise.dropout_probability", 1.5), ("noise.distance_sd_m", -0.1),
                                        ("fault.wheel", "middle"), ("fault.speed_loss_fraction", 2),
                                        ("fault.duration_ticks", 0), ("wander.speed_cm_s", True),
                                        ("noise.distance_sd", 0.1), ("fault.envs", []), ("fault.envs", "ENV2"),
                                        ("fault.envs", ["ENV3"])])
def test_bad_option_values_are_refused_in_one_line(key, value):
    with pytest.raises(ConfigError) as err:
        scenario_with("a", **{key: value})
    assert "\n" not in str(err.value) and key.split(".")[0] in str(err.value)


def a_world(**options):
    cfg = scenario_with("a", **options)
    params = scenario_a.params_a(cfg)
    return params, scenario_a.start_world_a(params, np.uint64(rng.stream_key(5, rng.STREAM_ARENA)))


@pytest.mark.parametrize("wheel", ["left", "right"])
def test_a_stopped_wheel_turns_the_robot_around_it(wheel):
    """SEARCH spins on the spot; with one wheel stopped the body pivots about that wheel: the
    heading still turns full circles and the centre stays on a circle of radius wheel_base / 2."""
    params, worlds = a_world(**{"fault.wheel": wheel, "fault.speed_loss_fraction": 1.0})
    plain, plain_worlds = a_world()
    w, x0, y0 = worlds[0], worlds[0]["x"], worlds[0]["y"]
    plain_start = (plain_worlds[0]["x"], plain_worlds[0]["y"])
    turned, far = 0.0, 0.0
    for _ in range(400):
        h = w["heading"]
        scenario_a.step_world_a(worlds, params, scenario_a.SEARCH)
        scenario_a.step_world_a(plain_worlds, plain, scenario_a.SEARCH)
        turned += abs(math.remainder(w["heading"] - h, 2 * math.pi))
        far = max(far, math.hypot(w["x"] - x0, w["y"] - y0))
    assert turned > 2 * math.pi  # it turns
    assert 0.05 < far <= 0.14 * 1.01  # about its stopped wheel: about a wheel base from the start at most
    assert (plain_worlds[0]["x"], plain_worlds[0]["y"]) == plain_start  # a healthy SEARCH spins on the spot
    assert turned < 400 * 2 * 10 * math.pi / 180  # half the healthy rate (10 deg/s, 2 ticks a SEARCH)


def test_a_fault_window_and_its_random_start_per_seed():
    cfg = scenario_with("a", **{"fault.speed_loss_fraction": 0.5, "fault.start_tick": 100,
                                "fault.start_spread_ticks": 1000, "fault.duration_ticks": 50})
    params = scenario_a.params_a(cfg)
    starts = []
    for seed in range(20):
        w = scenario_a.start_world_a(params, np.uint64(rng.stream_key(seed, rng.STREAM_ARENA)))[0]
        assert 100 <= w["fault_from_tick"] <= 1100 and w["fault_until_tick"] == w["fault_from_tick"] + 50
        starts.append(int(w["fault_from_tick"]))
    assert len(set(starts)) > 10


FIRST_ENVS = {"a": ("ENV1", "ENV2"), "b": ("TYPE1", "TYPE2")}


def three_phases(kind, **options):
    """A lifetime of three 600-tick phases: first env, second env, first env again."""
    first, second = FIRST_ENVS[kind]
    return scenario_with(kind, **{"time.lifetime_ticks": 1800, "time.phase_ticks": 600,
                                  "time.phases": [first, second, first]}, **options)


@pytest.mark.parametrize("kind", ["a", "b"])
def test_a_fault_of_zero_in_named_phases_changes_nothing(kind):
    envs = [FIRST_ENVS[kind][1]]
    plain = outcome(three_phases(kind))
    assert same(outcome(three_phases(kind, **{"fault.speed_loss_fraction": 0.0, "fault.envs": envs})), plain)


@pytest.mark.parametrize("kind", ["a", "b"])
def test_a_fault_in_a_phase_is_the_tick_window_of_that_phase(kind):
    """Faulty in the second environment's phase (ticks 600-1199) is, bit for bit, the fault of the
    tick window [600, 1200); and not the plain world."""
    by_phase = outcome(three_phases(kind, **{"fault.speed_loss_fraction": 0.6, "fault.envs": [FIRST_ENVS[kind][1]]}))
    by_ticks = outcome(three_phases(kind, **{"fault.speed_loss_fraction": 0.6, "fault.start_tick": 600,
                                             "fault.duration_ticks": 600}))
    assert same(by_phase, by_ticks)
    assert not same(by_phase, outcome(three_phases(kind)))


def test_the_wheel_is_faulty_only_in_the_named_phases():
    """SEARCH with the left wheel stopped in ENV2 only: the body spins on the spot in the ENV1
    phases and pivots about the wheel in the ENV2 phase (and in the ENV1 tick right after it, whose
    first physics substep still carries the last ENV2 velocity, as in ARGoS)."""
    from baldwin.reference.scenario_a import SEARCH, World

    cfg = three_phases("a", **{"fault.speed_loss_fraction": 1.0, "fault.envs": ["ENV2"],
                               "battery.initial_fraction": 1.0})
    world = World(cfg, 2)
    world.recorder = track = Track()
    while not world.over:
        world.run_action(SEARCH)
    poses = track.poses  # poses[t]: after tick t
    moved = [t for t in range(1, len(poses)) if poses[t] != poses[t - 1]]  # tick t moved the body
    assert moved and min(moved) == 600 and max(moved) == 1200
    assert len(moved) > 500


def test_the_shipped_fault_phase_task_is_faulty_in_its_third_phase_only():
    cfg = load_scenario("a_fault_phase")
    assert cfg.time.phases == ["ENV1", "ENV2", "ENV1_FAULTY", "ENV2"] and cfg.fault.envs == ["ENV1_FAULTY"]
    assert cfg.envs["ENV1_FAULTY"] == cfg.envs["ENV1"]  # ENV1 in all but the fault
    assert scenario_a.params_a(cfg)[0]["fault_in_env"][:3].tolist() == [0, 0, 1]
    packs = cfg.packs.layout
    assert [p.envs for p in packs[:8]] == [("ENV1", "ENV1_FAULTY")] * 8 and packs[8].envs == ("ENV2",)


def test_full_dropout_blinds_the_robot():
    """Every detection lost: WAIT always runs its 20 ticks, every CAPTURE is a penalty, no capture."""
    r = run_population(scenario_with("a", **SHORT, **{"noise.dropout_probability": 1.0}), GENOMES["a"], np.arange(24))
    counts = r.counts.sum(axis=(0, 1))
    names = list(r.count_names)
    assert counts[names.index("CAPTURED")] == 0
    assert counts[names.index("PENALTY")] == counts[names.index("CAPTURE")]
    waits = counts[names.index("WAIT")]
    assert 20 * waits - 20 * len(r.ticks) <= counts[names.index("TICKS_WAIT")] <= 20 * waits  # the last may be cut short


def test_wandering_colorbots_move_and_stay_in_the_arena():
    cfg = scenario_with("b", **{"wander.speed_cm_s": 10.0, "wander.turn_deg_s": 60.0, "wander.wall_margin_m": 0.2})
    params = scenario_b.params_b(cfg)
    worlds = scenario_b.start_world_b(params, np.uint64(rng.stream_key(3, rng.STREAM_ARENA)))
    w, n = worlds[0], int(params[0]["n_bots"])
    x0 = w["bot_x"][:n].copy()
    for _ in range(300):
        scenario_b.step_world_b(worlds, params, scenario_b.SEARCH, 0)
    moved = np.abs(w["bot_x"][:n] - x0)
    assert moved.min() > 0.0 and moved.max() > 0.1
    assert np.all(np.abs(w["bot_x"][:n]) <= cfg.arena.width_m / 2 - 0.2)
    assert np.all(np.abs(w["bot_y"][:n]) <= cfg.arena.length_m / 2 - 0.2)


def test_bench_reports_the_cost_of_each_option():
    from baldwin.experiments.bench import run_option_bench
    from baldwin.errors import BaldwinError

    costs = run_option_bench(load_scenario("a"), {"a_noise": load_scenario("a_noise")}, population=4, repeats=1)
    assert costs[0].option == "a_noise" and costs[0].kernel_ticks_per_s > 0
    assert costs[0].relative_throughput == pytest.approx(costs[0].kernel_ticks_per_s / costs[0].plain_ticks_per_s)
    with pytest.raises(BaldwinError, match="Scenario B task"):
        run_option_bench(load_scenario("a"), {"b_moving": load_scenario("b_moving")}, population=4)


WALL = {"x0_m": -0.9, "y0_m": 0.0, "x1_m": 0.9, "y1_m": 0.0}


@pytest.mark.parametrize("occlude", [True, False])
def test_a_wall_hides_the_pack_behind_it(occlude):
    from baldwin.reference.scenario_a import World

    world = World(scenario_with("a", **{"obstacles.walls": [WALL], "obstacles.occlude_sensor": occlude}), 1)
    for i, pack in enumerate(world.packs):
        pack.x, pack.y = (0.0, 0.6) if i == 0 else (1.2, -1.7)  # one pack ahead, the others out of view
    world.robot.x, world.robot.y, world.robot.heading = 0.0, -0.6, math.pi / 2
    world.start_tick()
    assert (world.sighting is None) == occlude


class Track:
    def __init__(self):
        self.poses = []

    def tick(self, world):
        self.poses.append((world.robot.x, world.robot.y))


def test_the_body_never_enters_an_obstacle_and_stops_at_contact():
    """CAPTURE towards a pack behind a disc that does not hide it: the robot drives into the disc,
    is held at contact (until the steering slides it round) and never overlaps it."""
    from baldwin.reference.scenario_a import CAPTURE, World

    cfg = scenario_with("a", **{"obstacles.discs": [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.2}],
                                "obstacles.occlude_sensor": False})
    world = World(cfg, 1)
    for i, pack in enumerate(world.packs):
        pack.x, pack.y = (0.0, 0.6) if i == 0 else (1.2, -1.7)
    world.robot.x, world.robot.y, world.robot.heading = 0.0, -0.6, math.pi / 2
    world.start_tick()
    world.recorder = track = Track()
    for _ in range(3):
        world.run_action(CAPTURE)
    contact = 0.2 + cfg.physics.body_radius_m
    distances = [math.hypot(x, y) for x, y in track.poses]
    assert len(distances) > 100 and min(distances) >= contact - 1e-9
    assert sum(abs(d - contact) < 1e-6 for d in distances) > 100  # pressed against it for a CAPTURE's length
