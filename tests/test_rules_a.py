"""Rule-by-rule tests of the Scenario A world (thesis 2.1.1, 2.2; sim/scenario_a.py).

Each test builds a world with `start_world_a`, edits its record fields into a targeted situation
(robot pose, which packs are active and where), and runs actions with `step_world_a`.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from baldwin.config import load_scenario, scenario_from_dict
from baldwin.errors import ConfigError
from baldwin.sim.common import lifetime_over
from baldwin.sim.robots import NO_ROBOTS
from baldwin.sim.scenario_a import (
    CAPTURE,
    COUNT_CAPTURE,
    COUNT_CAPTURED,
    COUNT_PENALTY,
    COUNT_SEARCH,
    COUNT_WAIT,
    SEARCH,
    WAIT,
    enter_tick,

    start_world_a,
    params_a,
    sense,
    step_world_a,
)

CFG = load_scenario("a")
NEVER = 10**15  # a reactivation tick that never comes
CAPACITY = 21600.0
GAIN = CFG.packs.capture_gain_units  # [A-gain], calibrated
ENV1, ENV2 = 0, 1
ENV1_PACKS = list(range(8))
ENV2_PACKS = [8, 9]


# --- njit wrappers: sense / enter_tick / lifetime_over take records ---------------------------


@numba.njit
def _resense(worlds, params):
    sense(worlds[0], params[0], params[0])


@numba.njit
def _begin_tick(worlds, params):
    enter_tick(worlds[0], params[0], NO_ROBOTS, 0, params[0])
    sense(worlds[0], params[0], params[0])


@numba.njit
def _over(worlds, params):
    return lifetime_over(worlds[0], params[0])


# --- helpers ------------------------------------------------------------------------------------


def fresh_params(**overrides):
    params = params_a(CFG)
    for name, value in overrides.items():
        params[0][name] = value
    return params


def make_world(x=0.0, y=0.0, heading=0.0, packs=None, tick=None, battery=None, params=None, key=2024):
    """A world with the robot at rest at (x, y, heading) and only `packs` ({index: (x, y)}) active.

    All other packs are inactive and never reactivate. `tick` moves the world to that tick (with the
    phase switch of enter_tick) before the edits.
    """
    params = fresh_params() if params is None else params
    worlds = start_world_a(params, np.uint64(key))
    w = worlds[0]
    if tick is not None:
        w["tick"] = tick
        _begin_tick(worlds, params)
    w["x"] = x
    w["y"] = y
    w["heading"] = heading
    w["trig_stale"] = True
    w["prev_vx"] = 0.0
    w["prev_vy"] = 0.0
    w["prev_w"] = 0.0
    w["pack_active"][:] = 0
    w["pack_ready_tick"][:] = NEVER
    for k, (px, py) in (packs or {}).items():
        w["pack_x"][k] = px
        w["pack_y"][k] = py
        w["pack_active"][k] = 1
    if battery is not None:
        w["battery"] = battery
    _resense(worlds, params)
    return worlds, params


def step(worlds, params, action):
    return int(step_world_a(worlds, params, action))


def snapshot(worlds):
    w = worlds[0]
    return {
        "tick": int(w["tick"]),
        "x": float(w["x"]),
        "y": float(w["y"]),
        "heading": float(w["heading"]),
        "battery": float(w["battery"]),
        "nearest": int(w["nearest"]),
        "nearest_d2": float(w["nearest_d2"]),
        "phase": int(w["phase"]),
        "env": int(w["env"]),
    }


# --- constants ----------------------------------------------------------------------------------


def test_thesis_constants():
    """The built-in config carries the thesis numbers the rules below rely on."""
    a = CFG.actions
    assert CFG.time.ticks_per_second == 2
    assert CFG.time.lifetime_ticks == 43200
    assert CFG.time.phase_ticks == 10800
    assert CFG.time.phases == ["ENV1", "ENV2", "ENV1", "ENV2"]
    assert (a.search_ticks, a.search_cost_per_tick) == (2, 0.75)
    assert (a.wait_max_ticks, a.wait_cost_per_tick) == (20, 0.5)
    assert a.capture_penalty_units == 2.5
    assert CFG.envs["ENV1"].movement_cost_per_m == 4.0
    assert CFG.envs["ENV2"].movement_cost_per_m == 15.0
    assert CFG.envs["ENV1"].reactivation_ticks == 200
    assert CFG.envs["ENV2"].reactivation_ticks == 20
    assert CFG.battery.capacity_units == CAPACITY
    assert CFG.sensor.cone_half_angle_deg == 15.0
    p = params_a(CFG)[0]
    assert p["capacity"] == CAPACITY
    assert p["wheel_base_m"] == float(np.float32(0.14)) != 0.14
    assert p["x_max_m"] == pytest.approx(1.25 - 0.085, abs=1e-15)
    assert p["y_max_m"] == pytest.approx(1.75 - 0.085, abs=1e-15)
    assert list(p["env_packs"][ENV1][: p["env_pack_count"][ENV1]]) == ENV1_PACKS
    assert list(p["env_packs"][ENV2][: p["env_pack_count"][ENV2]]) == ENV2_PACKS


def test_new_world_starts_in_env1_with_its_packs_active():
    params = fresh_params()
    worlds = start_world_a(params, np.uint64(99))
    w = worlds[0]
    assert (w["tick"], w["phase"], w["env"]) == (0, 0, ENV1)
    assert w["battery"] == CFG.battery.initial_fraction * CAPACITY
    assert list(w["pack_active"][:10]) == [1] * 8 + [0] * 2
    assert not w["died"]


# --- SEARCH -------------------------------------------------------------------------------------


def _search_omega():
    """Yaw rate of SEARCH: wheels at -+1.22 cm/s, wheel base float32(0.14) (kinematics.py)."""
    v = CFG.motion.search_wheel_speed_cm_s / 100.0
    assert v == pytest.approx(0.0122, abs=1e-15)
    wheel_base = float(np.float32(CFG.physics.wheel_base_m))
    return (v - (-v)) / wheel_base


def _substeps():
    h = CFG.time.tick_s / CFG.physics.substeps_per_tick
    late = (CFG.physics.substeps_per_tick - 1) * h
    assert h == 0.05 and late == pytest.approx(0.45, abs=1e-15)
    return h, late


def test_search_from_rest_lasts_2_ticks_costs_1_5_and_rotates_ccw():
    h0 = 0.3
    worlds, params = make_world(x=0.2, y=-0.4, heading=h0)
    before = snapshot(worlds)
    assert step(worlds, params, SEARCH) == 2
    after = snapshot(worlds)
    assert after["tick"] == before["tick"] + 2
    assert before["battery"] - after["battery"] == 1.5  # 0.75 per tick, exactly
    # the lagged ARGoS update: tick 1 has only the late substeps, tick 2 the lagged one as well
    h, late = _substeps()
    omega = _search_omega()
    tick1 = h0 + h * 0.0 + late * omega
    tick2 = tick1 + h * omega + late * omega
    assert after["heading"] == pytest.approx(tick2, abs=1e-12)
    assert after["heading"] - h0 == pytest.approx(0.45 * omega + (0.05 * omega + 0.45 * omega), abs=1e-12)
    assert after["heading"] > h0  # counter-clockwise
    # a float64 wheel base of 0.14 would give a heading off by ~7e-10: the float32 matters
    assert abs(after["heading"] - (h0 + 0.95 * 0.0244 / 0.14)) > 1e-11
    # rotation on the spot
    assert (after["x"], after["y"]) == (before["x"], before["y"])
    w = worlds[0]
    assert w["cos_h"] == pytest.approx(math.cos(after["heading"]), abs=1e-15)
    assert w["sin_h"] == pytest.approx(math.sin(after["heading"]), abs=1e-15)
    assert w["counts"][0, COUNT_SEARCH] == 1
    assert w["counts"][0, [COUNT_WAIT, COUNT_CAPTURE, COUNT_CAPTURED, COUNT_PENALTY]].sum() == 0


def test_second_search_carries_the_lagged_substep():
    """Back to back, every tick of the second SEARCH turns by h w + (n-1) h w = 0.5 w."""
    worlds, params = make_world(heading=-1.0)
    step(worlds, params, SEARCH)
    mid = snapshot(worlds)["heading"]
    assert step(worlds, params, SEARCH) == 2
    h, late = _substeps()
    omega = _search_omega()
    expected = mid + h * omega + late * omega
    expected = expected + h * omega + late * omega
    assert worlds[0]["heading"] == pytest.approx(expected, abs=1e-12)


def test_search_heading_wraps_into_minus_pi_pi():
    worlds, params = make_world(heading=math.pi - 0.01)
    step(worlds, params, SEARCH)
    h, late = _substeps()
    omega = _search_omega()
    unwrapped = math.pi - 0.01 + late * omega + h * omega + late * omega
    heading = worlds[0]["heading"]
    assert -math.pi < heading <= math.pi
    assert heading == pytest.approx(unwrapped - 2 * math.pi, abs=1e-12)


# --- WAIT ---------------------------------------------------------------------------------------


def test_wait_without_pack_lasts_20_ticks_at_0_5_per_tick():
    worlds, params = make_world(x=0.1, y=0.1, heading=1.0)
    before = snapshot(worlds)
    assert before["nearest"] == -1
    assert step(worlds, params, WAIT) == 20
    after = snapshot(worlds)
    assert after["tick"] == before["tick"] + 20
    assert before["battery"] - after["battery"] == 10.0
    assert (after["x"], after["y"], after["heading"]) == (before["x"], before["y"], before["heading"])
    assert worlds[0]["counts"][0, COUNT_WAIT] == 1


def test_wait_with_pack_in_view_lasts_one_tick():
    worlds, params = make_world(packs={0: (0.5, 0.0)})
    before = snapshot(worlds)
    assert before["nearest"] == 0
    assert step(worlds, params, WAIT) == 1
    after = snapshot(worlds)
    assert after["tick"] == before["tick"] + 1
    assert before["battery"] - after["battery"] == 0.5


def test_wait_ends_on_the_tick_a_reactivated_pack_is_in_view():
    """Pack 0 in front of the robot reactivates at t0 + 5: the WAIT's last tick is t0 + 5."""
    worlds, params = make_world(packs={0: (0.5, 0.0)})
    w = worlds[0]
    t0 = int(w["tick"])
    w["pack_active"][0] = 0
    w["pack_ready_tick"][0] = t0 + 5
    _resense(worlds, params)
    assert w["nearest"] == -1
    b0 = float(w["battery"])
    ticks = step(worlds, params, WAIT)
    # ticks t0 .. t0+5 ran: the pack is visible at the start of t0+5, which ends the WAIT
    assert ticks == 6
    assert w["tick"] == t0 + 6
    assert b0 - w["battery"] == 6 * 0.5
    assert w["pack_active"][0] == 1
    assert w["nearest"] == 0


@pytest.mark.parametrize("wait_ends_on, ticks", [("cone", 20), ("range", 1)])
def test_wait_ends_on_a_pack_behind_only_when_read_as_range(wait_ends_on, ticks):
    """[A-wait-end]: a pack 1 m behind the robot is out of the cone but within the 3 m range."""
    params = fresh_params(wait_ends_in_range=wait_ends_on == "range")
    worlds, params = make_world(packs={0: (-1.0, 0.0)}, params=params)
    assert worlds[0]["nearest"] == -1
    assert step(worlds, params, WAIT) == ticks


def test_wait_ends_on_range_needs_the_pack_within_range():
    params = fresh_params(wait_ends_in_range=True, range_sq=0.5**2, range_m=0.5)
    worlds, params = make_world(packs={0: (-1.0, 0.0)}, params=params)
    assert step(worlds, params, WAIT) == 20


@pytest.mark.parametrize("signal, expected", [
    ("change", (7000.0 - 7100.0) / 14.0),  # the battery change / energy_scale_units
    ("level", 7000.0 / 21600.0),  # the battery level at the action's end / capacity
    ("level_duration", 7000.0 / 21600.0 * 10.0),  # that level times the action's 20 ticks = 10 s
])
def test_reward_signal_of_alg_1_line_23(signal, expected):
    from baldwin.sim.scenario_a import reward_a

    cfg = scenario_from_dict({**CFG.model_dump(mode="json"), "reward": {"energy_scale_units": 14.0, "signal": signal}})
    assert reward_a(params_a(cfg)[0], 7100.0, 7000.0, 20) == pytest.approx(expected, rel=1e-15)


def test_energy_average_accumulates_battery_after_each_tick():
    worlds, params = make_world(battery=1000.0)
    w = worlds[0]
    e0 = float(w["battery_sum"])
    step(worlds, params, WAIT)
    expected = e0 + sum(1000.0 - 0.5 * i for i in range(1, 21))
    assert w["battery_sum"] == pytest.approx(expected, abs=1e-9)


# --- CAPTURE ------------------------------------------------------------------------------------


def test_capture_without_pack_costs_the_penalty_only():
    worlds, params = make_world(x=0.3, y=0.3, heading=2.0)
    before = snapshot(worlds)
    assert before["nearest"] == -1
    assert step(worlds, params, CAPTURE) == 1
    after = snapshot(worlds)
    assert after["tick"] == before["tick"] + 1
    assert before["battery"] - after["battery"] == 2.5
    assert (after["x"], after["y"]) == (before["x"], before["y"])
    counts = worlds[0]["counts"][0]
    assert counts[COUNT_PENALTY] == 1
    assert counts[COUNT_CAPTURE] == 1
    assert counts[COUNT_CAPTURED] == 0


@pytest.mark.parametrize(
    "tick0, k, cost_per_m, reactivation, env",
    [
        (100, 0, 4.0, 200, ENV1),  # phase 0: ENV1
        (12_000, 8, 15.0, 20, ENV2),  # phase 1: ENV2
        (25_000, 3, 4.0, 200, ENV1),  # phase 2: ENV1 again
        (33_000, 9, 15.0, 20, ENV2),  # phase 3: ENV2 again
    ],
)
def test_capture_drives_pays_per_metre_captures_and_reactivates(tick0, k, cost_per_m, reactivation, env):
    target = (0.5, -0.1)
    start = (-0.3, 0.2)
    heading = math.atan2(target[1] - start[1], target[0] - start[0]) + 0.2  # 11.5 deg off, in the cone
    # one-tick CAPTUREs expose every tick; the same world under the default timeout must agree
    params = fresh_params(capture_timeout_ticks=1)
    worlds, params = make_world(*start, heading=heading, packs={k: target}, tick=tick0, params=params)
    w = worlds[0]
    assert (w["env"], w["tick"]) == (env, tick0)
    assert params[0]["movement_cost_per_m"][env] == cost_per_m
    reference = worlds.copy()
    r_sq = CFG.packs.capture_radius_m ** 2
    phase = int(w["phase"])
    capture_tick = None
    travelled = 0.0
    for _ in range(100):
        s0 = snapshot(worlds)
        assert s0["nearest"] == k
        assert step(worlds, params, CAPTURE) == 1
        s1 = snapshot(worlds)
        moved = math.hypot(s1["x"] - s0["x"], s1["y"] - s0["y"])
        travelled += moved
        if w["counts"][phase, COUNT_CAPTURED] == 1:
            capture_tick = s0["tick"]
            assert s0["nearest_d2"] <= r_sq  # captured when within the radius at the tick's start
            expected = min(CAPACITY, s0["battery"] + GAIN) - cost_per_m * moved
            assert s1["battery"] == pytest.approx(expected, abs=1e-9)
            break
        assert s0["nearest_d2"] > r_sq
        assert moved > 0.0
        assert s0["battery"] - s1["battery"] == pytest.approx(cost_per_m * moved, abs=1e-9)
    assert capture_tick is not None, "the pack was never captured"
    assert travelled > 0.5  # it really drove there
    assert w["pack_active"][k] == 0
    assert w["pack_ready_tick"][k] == capture_tick + reactivation

    # the same CAPTURE as one durative action ends in exactly the same state
    ticks = step(reference, fresh_params(), CAPTURE)
    assert ticks == capture_tick - tick0 + 1
    for field in ("tick", "x", "y", "heading", "battery"):
        assert reference[0][field] == w[field], field
    assert reference[0]["counts"][phase, COUNT_CAPTURED] == 1
    assert reference[0]["counts"][phase, COUNT_CAPTURE] == 1

    # reactivation: exactly `reactivation` ticks after the capture tick (one-tick WAITs)
    params[0]["wait_max_ticks"] = 1
    while w["tick"] < capture_tick + reactivation:
        assert w["pack_active"][k] == 0, int(w["tick"])
        assert w["nearest"] != k
        assert step(worlds, params, WAIT) == 1
    assert w["tick"] == capture_tick + reactivation
    assert w["pack_active"][k] == 1
    assert w["nearest"] == k  # in view again, right in front of the robot


@pytest.mark.parametrize("battery, expected", [(100.0, 100.0 + GAIN), (CAPACITY - 1.0, CAPACITY), (CAPACITY, CAPACITY)])
def test_capture_gain_is_clamped_at_capacity(battery, expected):
    worlds, params = make_world(packs={2: (0.1, 0.0)}, battery=battery)
    assert worlds[0]["nearest"] == 2
    assert step(worlds, params, CAPTURE) == 1
    assert worlds[0]["battery"] == expected  # at rest: no movement, no movement cost
    assert worlds[0]["counts"][0, COUNT_CAPTURED] == 1
    assert worlds[0]["counts"][0, COUNT_PENALTY] == 0


def test_capture_radius_is_inclusive():
    r = CFG.packs.capture_radius_m
    assert r == 0.15
    worlds, params = make_world(packs={0: (r, 0.0)})
    assert worlds[0]["nearest_d2"] == r * r
    assert step(worlds, fresh_params(capture_timeout_ticks=1), CAPTURE) == 1
    assert worlds[0]["counts"][0, COUNT_CAPTURED] == 1

    worlds, params = make_world(packs={0: (r + 1e-9, 0.0)})
    b0 = float(worlds[0]["battery"])
    step(worlds, fresh_params(capture_timeout_ticks=1), CAPTURE)
    assert worlds[0]["counts"][0, COUNT_CAPTURED] == 0
    assert worlds[0]["x"] > 0.0
    assert b0 - worlds[0]["battery"] == pytest.approx(4.0 * worlds[0]["x"], abs=1e-12)


def test_capture_times_out_after_120_ticks():
    # a pack beyond the wall can never be reached
    worlds, params = make_world(packs={0: (2.5, 0.0)})
    assert step(worlds, params, CAPTURE) == 120
    assert worlds[0]["counts"][0, COUNT_CAPTURED] == 0
    assert worlds[0]["counts"][0, COUNT_PENALTY] == 0


# --- phase schedule -----------------------------------------------------------------------------


def test_phase_switches_at_10800_and_21600():
    params = fresh_params(wait_max_ticks=1)
    worlds = start_world_a(params, np.uint64(5))
    w = worlds[0]
    w["tick"] = 10_798
    step(worlds, params, WAIT)
    assert (w["tick"], w["phase"], w["env"]) == (10_799, 0, ENV1)
    w["pack_active"][4] = 0  # a captured ENV1 pack, still waiting at the switch
    w["pack_ready_tick"][4] = 10_900
    step(worlds, params, WAIT)
    assert (w["tick"], w["phase"], w["env"]) == (10_800, 1, ENV2)
    assert list(w["pack_active"][:10]) == [0] * 8 + [1] * 2
    w["pack_active"][9] = 0  # a captured ENV2 pack, never ready before the next switch
    w["pack_ready_tick"][9] = NEVER
    w["tick"] = 21_599
    step(worlds, params, WAIT)
    assert (w["tick"], w["phase"], w["env"]) == (21_600, 2, ENV1)
    assert list(w["pack_active"][:10]) == [1] * 8 + [0] * 2
    w["pack_active"][0] = 0
    w["pack_ready_tick"][0] = NEVER
    w["tick"] = 32_399
    step(worlds, params, WAIT)
    assert (w["tick"], w["phase"], w["env"]) == (32_400, 3, ENV2)
    assert list(w["pack_active"][:10]) == [0] * 8 + [1] * 2


def test_switch_inside_a_durative_action():
    """A WAIT running across tick 10,800 already sees the ENV2 world at its end."""
    worlds, params = make_world(tick=10_790)
    w = worlds[0]
    assert w["nearest"] == -1
    step(worlds, params, WAIT)
    assert w["tick"] > 10_800
    assert (w["phase"], w["env"]) == (1, ENV2)
    assert list(w["pack_active"][:10]) == [0] * 8 + [1] * 2
    assert w["counts"][0, COUNT_WAIT] == 1  # counted in the phase it started in


# --- sensing ------------------------------------------------------------------------------------


@pytest.mark.parametrize("side", [1.0, -1.0])
@pytest.mark.parametrize("bearing_deg, visible", [(14.9, True), (15.1, False), (0.0, True), (170.0, False)])
def test_cone_edges(side, bearing_deg, visible):
    rx, ry, heading = 0.1, -0.2, 0.7
    angle = heading + side * math.radians(bearing_deg)
    pack = (rx + math.cos(angle), ry + math.sin(angle))  # 1 m away
    worlds, _ = make_world(rx, ry, heading, packs={5: pack})
    w = worlds[0]
    if visible:
        assert w["nearest"] == 5
        assert w["nearest_d2"] == pytest.approx(1.0, abs=1e-12)
    else:
        assert w["nearest"] == -1
        assert w["nearest_d2"] == math.inf


@pytest.mark.parametrize("gap, visible", [(0.0, False), (1e-6, True)])
def test_range_is_strict(gap, visible):
    rng_m = CFG.sensor.range_m
    assert rng_m == 3.0
    worlds, _ = make_world(0.0, -1.5, math.pi / 2, packs={1: (0.0, 1.5 - gap)})
    w = worlds[0]
    assert (w["pack_y"][1] - w["y"]) == pytest.approx(rng_m - gap, abs=1e-15)
    assert bool(w["nearest"] == 1) is visible


def test_nearest_of_several_visible_packs_is_reported():
    worlds, _ = make_world(0.0, 0.0, 0.0, packs={0: (1.0, 0.05), 1: (0.6, -0.05), 2: (0.4, 0.5)})
    w = worlds[0]
    assert w["nearest"] == 1  # pack 2 is nearer but outside the cone
    assert w["nearest_d2"] == pytest.approx(0.6**2 + 0.05**2, abs=1e-15)


def test_inactive_and_other_env_packs_are_not_sensed():
    worlds, params = make_world(packs={0: (0.5, 0.0)})
    w = worlds[0]
    w["pack_x"][8], w["pack_y"][8] = 0.3, 0.0  # an ENV2 pack in front, active flag set by hand
    w["pack_active"][8] = 1
    w["pack_active"][0] = 0
    _resense(worlds, params)
    assert w["nearest"] == -1


# --- walls --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "heading, pack, axis, limit",
    [
        (0.0, (2.5, 0.0), "x", 1.25 - 0.085),
        (math.pi, (-2.5, 0.0), "x", -(1.25 - 0.085)),
        (math.pi / 2, (0.0, 2.9), "y", 1.75 - 0.085),
        (-math.pi / 2, (0.0, -2.9), "y", -(1.75 - 0.085)),
    ],
)
def test_walls_stop_the_body(heading, pack, axis, limit):
    params = fresh_params(capture_timeout_ticks=1)
    worlds, params = make_world(0.0, 0.0, heading, packs={0: pack}, params=params)
    w = worlds[0]
    b0 = float(w["battery"])
    travelled = 0.0
    for _ in range(60):  # 30 s at 10 cm/s: 3 m, far more than the 1.165 / 1.665 m to the wall
        x0, y0 = float(w["x"]), float(w["y"])
        assert step(worlds, params, CAPTURE) == 1
        travelled += math.hypot(w["x"] - x0, w["y"] - y0)
        assert abs(w[axis]) <= abs(limit) + 1e-15
    assert w[axis] == pytest.approx(limit, abs=1e-12)
    assert abs(w[axis]) == params[0][f"{axis}_max_m"]
    # only the metres actually driven are paid for, not the time spent pushing against the wall
    assert travelled == pytest.approx(abs(limit), abs=1e-9)
    assert b0 - w["battery"] == pytest.approx(4.0 * travelled, abs=1e-9)
    assert w["counts"][0, COUNT_CAPTURED] == 0


# --- death and the end of a lifetime ------------------------------------------------------------


def test_battery_reaching_exactly_zero_kills_and_ends_the_wait():
    worlds, params = make_world(battery=1.0)
    w = worlds[0]
    t0 = int(w["tick"])
    e0 = float(w["battery_sum"])
    assert step(worlds, params, WAIT) == 2  # 1.0 -> 0.5 -> 0.0 (not the 20 ticks of a WAIT)
    assert w["died"]
    assert w["battery"] == 0.0
    assert w["tick"] == t0 + 2
    assert w["battery_sum"] == pytest.approx(e0 + 0.5, abs=1e-12)  # the death tick adds nothing
    assert _over(worlds, params)


def test_battery_below_zero_is_clamped_to_zero():
    worlds, params = make_world(battery=1.0)
    assert step(worlds, params, SEARCH) == 2  # 1.0 -> 0.25 -> -0.5
    assert worlds[0]["died"] and worlds[0]["battery"] == 0.0

    worlds, params = make_world(battery=2.0)
    assert step(worlds, params, CAPTURE) == 1  # penalty 2.5 > 2.0
    assert worlds[0]["died"] and worlds[0]["battery"] == 0.0


def test_alive_world_is_not_over():
    worlds, params = make_world()
    assert not _over(worlds, params)


def test_lifetime_end_cuts_the_action():
    worlds, params = make_world(tick=43_197)
    w = worlds[0]
    assert step(worlds, params, WAIT) == 3
    assert w["tick"] == 43_200
    assert not w["died"]
    assert _over(worlds, params)


# --- config limits ------------------------------------------------------------------------------


def test_action_durations_beyond_the_discount_table_are_rejected():
    with pytest.raises(ConfigError):
        scenario_from_dict({"extends": "a", "actions": {"capture_timeout_ticks": 300}})


def test_learner_rng_survives_the_longest_allowed_action():
    from baldwin.evolve.genome import LAYOUT_A
    from baldwin.learn.model_a import TEMPLATE_A, new_learner_a

    genome = LAYOUT_A.random(7, 1)[0]
    learners = new_learner_a(genome, 257, 2.0, np.uint64(12345), TEMPLATE_A)
    assert learners[0]["rng"][0] == 12345
