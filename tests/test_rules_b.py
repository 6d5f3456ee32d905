"""Rule-by-rule tests of the Scenario B world and of Model B's learning rule (thesis 2.1.2, 2.2, 3.2;
sim/scenario_b.py, learn/model_b.py).

Each world test builds a world with `start_world_b`, edits its record fields into a targeted situation
(robot pose, which ColorBots are active and where), and runs (action, target colour) decisions with
`step_world_b`. ColorBot k of the built-in layout has colour k % 3 (YELLOW, RED, GREEN, YELLOW, ...).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from baldwin.config import COLOURS, load_scenario, scenario_from_dict
from baldwin.evolve import genome as g
from baldwin.evolve.genome import LAYOUT_B
from baldwin.learn.model_b import learn_b, new_learner_b, performance_metric, select_b
from baldwin.sim.robots import NO_ROBOTS
from baldwin.sim.scenario_b import (
    CAPTURE,
    COUNT_CAPTURE,
    COUNT_CAPTURED,
    COUNT_NAMES,
    COUNT_PENALTY,
    COUNT_SEARCH,
    COUNT_TARGET,
    COUNT_TICKS,
    GREEN,
    N_COUNTS,
    RED,
    SEARCH,
    YELLOW,
    enter_tick,
    start_world_b,
    observe_b,
    params_b,
    sense,
    step_world_b,
)

CFG = load_scenario("b")
NEVER = 10**15  # a reactivation tick that never comes
CAPACITY = 100.0
PHASE_TICKS = 14_400
CONTACT = 0.17  # 2 x 0.085 m
CAPTURE_RADIUS = 0.25
PENALTY = 0.4  # thesis 2.2.1 / Alg. 2 l.15
MOVE = CFG.actions.movement_cost_per_m  # [B-motion], calibrated: energy per metre driven
FAR = 50.0  # unused ColorBots are parked this far outside the arena: neither seen nor touched
# indices of the built-in layout's ColorBots of each colour
BOTS_OF = {YELLOW: [0, 3, 6, 9], RED: [1, 4, 7, 10], GREEN: [2, 5, 8, 11]}


# --- njit wrappers: sense / enter_tick / observe_b take records ---------------------------------


@numba.njit
def _resense(worlds, params):
    sense(worlds[0], params[0], params[0])


@numba.njit
def _force_resense(worlds, params):
    """A full recomputation, whatever the cache says (a NaN sensed pose never equals the pose)."""
    worlds[0].bots_changed = True
    worlds[0].sensed_x = np.nan
    sense(worlds[0], params[0], params[0])


@numba.njit
def _begin_tick(worlds, params):
    enter_tick(worlds[0], params[0], NO_ROBOTS, 0, params[0])
    sense(worlds[0], params[0], params[0])


@numba.njit
def _observe(worlds, params, average_reward, s):
    observe_b(worlds[0], params[0], average_reward, s)


@numba.njit
def _select(learners, beta_input, u_action, u_target):
    return select_b(learners[0], beta_input, u_action, u_target)


@numba.njit
def _learn(learners, action, target, reward, ticks):
    return learn_b(learners[0], action, target, reward, ticks)


# --- helpers ------------------------------------------------------------------------------------


def fresh_params(**overrides):
    params = params_b(CFG)
    for name, value in overrides.items():
        params[0][name] = value
    return params


def make_world(x=0.0, y=0.0, heading=0.0, bots=None, inactive=None, tick=None, battery=None, params=None,
               key=2024):
    """A world with the robot at rest at (x, y, heading).

    `bots` ({index: (x, y)}) are the active ColorBots; `inactive` ({index: (x, y)}) are captured
    ColorBots that never reactivate (still solid); all the others are parked far outside the arena,
    inactive. With bots=None the seeded layout is kept as it is (all twelve active). `tick` moves the
    world to that tick (with the phase switch of enter_tick) before the edits.
    """
    params = fresh_params() if params is None else params
    worlds = start_world_b(params, np.uint64(key))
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
    if bots is not None:
        n = int(params[0]["n_bots"])
        w["bot_active"][:] = 0
        w["bot_ready_tick"][:] = NEVER
        w["bot_x"][:n] = FAR + np.arange(n)
        w["bot_y"][:n] = FAR
        for k, (bx, by) in bots.items():
            w["bot_x"][k] = bx
            w["bot_y"][k] = by
            w["bot_active"][k] = 1
            w["bot_ready_tick"][k] = 0
        for k, (bx, by) in (inactive or {}).items():
            w["bot_x"][k] = bx
            w["bot_y"][k] = by
    if battery is not None:
        w["battery"] = battery
    w["bots_changed"] = True
    _resense(worlds, params)
    return worlds, params


def step(worlds, params, action, target):
    return int(step_world_b(worlds, params, action, target))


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
        "colour_d2": w["colour_d2"].copy(),
        "phase": int(w["phase"]),
        "env": int(w["env"]),
    }


def polar(x, y, angle, distance):
    return (x + distance * math.cos(angle), y + distance * math.sin(angle))


def _search_omega():
    """Yaw rate of SEARCH: wheels at -+1.22 cm/s, wheel base float32(0.14)."""
    v = CFG.motion.search_wheel_speed_cm_s / 100.0
    return 2.0 * v / float(np.float32(CFG.physics.wheel_base_m))


H, LATE = 0.05, 0.45  # the first substep (previous tick's velocity) and the other nine


# --- constants ----------------------------------------------------------------------------------


def test_thesis_constants():
    """The built-in config carries the numbers the rules below rely on."""
    a = CFG.actions
    assert CFG.time.ticks_per_second == 2
    assert CFG.time.lifetime_ticks == 43_200
    assert CFG.time.phase_ticks == PHASE_TICKS
    assert CFG.time.phases == ["TYPE1", "TYPE2", "TYPE3"]
    assert [CFG.envs[e].rewarded_colour for e in CFG.time.phases] == ["YELLOW", "RED", "GREEN"]
    assert (a.search_cost_units, a.search_timeout_ticks) == (0.5, 72)
    assert (a.capture_penalty_units, a.capture_timeout_ticks) == (PENALTY, 120)
    assert (a.capture_rule, a.search_cost_per) == ("target", "selection")
    assert (CFG.captures.correct_units, CFG.captures.wrong_units) == (3.0, -0.4)
    assert CFG.battery.capacity_units == CAPACITY and CFG.battery.initial_fraction == 1.0
    assert (CFG.bots.capture_radius_m, CFG.bots.reactivation_ticks) == (CAPTURE_RADIUS, 100)
    assert CFG.sensor.range_m == 3.0 and CFG.sensor.cone_half_angle_deg == 15.0
    assert CFG.physics.body_radius_m == 0.085
    assert [b.colour for b in CFG.bots.layout] == ["YELLOW", "RED", "GREEN"] * 4
    p = params_b(CFG)[0]
    assert p["capacity"] == CAPACITY and p["initial_battery"] == CAPACITY
    assert p["search_cost"] == 0.5 and p["search_timeout_ticks"] == 72
    assert p["capture_penalty"] == PENALTY and p["capture_timeout_ticks"] == 120
    assert p["movement_cost_per_m"] == a.movement_cost_per_m
    assert not p["capture_nearest_only"] and not p["search_cost_every_tick"]
    assert p["capture_radius_sq"] == 0.0625
    assert p["contact_m"] == CONTACT
    assert p["reactivation_ticks"] == 100
    assert p["n_bots"] == 12
    assert list(p["bot_colour"][:12]) == [YELLOW, RED, GREEN] * 4
    assert list(p["env_colour"][:3]) == [YELLOW, RED, GREEN]
    assert list(p["phase_env"][:3]) == [0, 1, 2]
    assert p["x_max_m"] == pytest.approx(2.0 - 0.085, abs=1e-15)
    assert len(COUNT_NAMES) == N_COUNTS == 14


def test_new_world_starts_in_type1_with_every_colorbot_active():
    params = fresh_params()
    worlds = start_world_b(params, np.uint64(99))
    w = worlds[0]
    assert (w["tick"], w["phase"], w["env"]) == (0, 0, 0)
    assert w["next_phase_tick"] == PHASE_TICKS
    assert w["battery"] == CAPACITY
    assert list(w["bot_active"][:12]) == [1] * 12
    assert not w["died"] and not w["bots_changed"]
    assert abs(w["x"]) <= 0.7 and abs(w["y"]) <= 0.7
    x0 = np.array([b.x_m for b in CFG.bots.layout])
    y0 = np.array([b.y_m for b in CFG.bots.layout])
    assert np.all(np.abs(w["bot_x"][:12] - x0) <= 0.1) and np.all(np.abs(w["bot_y"][:12] - y0) <= 0.1)
    assert not np.array_equal(w["bot_x"][:12], x0)  # jittered per seed


# --- SEARCH -------------------------------------------------------------------------------------


def test_search_with_target_in_view_lasts_one_tick_without_rotating():
    worlds, params = make_world(0.1, -0.2, 0.4, bots={1: polar(0.1, -0.2, 0.4 + 0.1, 1.0)})
    before = snapshot(worlds)
    assert before["colour_d2"][RED] == pytest.approx(1.0, abs=1e-12)
    assert step(worlds, params, SEARCH, RED) == 1
    after = snapshot(worlds)
    assert after["tick"] == before["tick"] + 1
    assert before["battery"] - after["battery"] == 0.5
    assert (after["x"], after["y"], after["heading"]) == (before["x"], before["y"], before["heading"])
    counts = worlds[0]["counts"][0]
    assert counts[COUNT_SEARCH] == 1 and counts[COUNT_TARGET + RED] == 1
    assert counts[:COUNT_TICKS].sum() == 2 and counts[COUNT_TICKS + SEARCH] == 1


@pytest.mark.parametrize("target", [YELLOW, RED, GREEN])
def test_search_rotates_until_the_target_colour_enters_the_cone(target):
    """The target sits 60 deg to the left, a nearer ColorBot of another colour 30 deg to the left.

    The SEARCH rotates counter-clockwise past the other colour, pays 0.5 once, and ends on the tick
    at whose start the target is first in the +-15 deg cone; that tick carries only the lagged
    first substep of the previous tick's rotation (the wheels are stopped).
    """
    other = (target + 1) % 3
    k_target, k_other = BOTS_OF[target][0], BOTS_OF[other][1]
    x0, y0, h0 = -0.2, 0.3, -2.0
    bots = {k_target: polar(x0, y0, h0 + math.radians(60), 1.2), k_other: polar(x0, y0, h0 + math.radians(30), 0.6)}
    worlds, params = make_world(x0, y0, h0, bots=bots)
    assert worlds[0]["nearest"] == -1
    t0 = int(worlds[0]["tick"])
    n = step(worlds, params, SEARCH, target)
    end = snapshot(worlds)
    assert 1 < n < 72
    assert end["tick"] == t0 + n
    assert 100.0 - end["battery"] == 0.5  # once per selection, not per tick
    assert end["colour_d2"][target] == pytest.approx(1.44, abs=1e-12)
    assert (end["x"], end["y"]) == (x0, y0)  # rotation on the spot
    # the same rotation cut short by the timeout: the target was not in view at the start of any
    # earlier tick, and is in view at the start of tick t0 + n - 1, the SEARCH's last tick
    omega = _search_omega()
    expected_heading = h0
    saw_other = False
    for j in range(1, n):
        probe, probe_params = make_world(x0, y0, h0, bots=bots, params=fresh_params(search_timeout_ticks=j))
        assert step(probe, probe_params, SEARCH, target) == j
        s = snapshot(probe)
        expected_heading += (LATE if j == 1 else H + LATE) * omega
        assert s["heading"] == pytest.approx(expected_heading, abs=1e-12)
        assert s["battery"] == 99.5
        saw_other |= s["colour_d2"][other] < math.inf
        if j < n - 1:
            assert s["colour_d2"][target] == math.inf, j
        else:
            assert s["colour_d2"][target] < math.inf
            # the last tick: only the lagged first substep turns the body
            assert end["heading"] - s["heading"] == pytest.approx(H * omega, abs=1e-12)
    assert saw_other  # the other colour was passed through the cone and did not end the search
    assert math.degrees(end["heading"] - h0) > 45.0 - 1e-9
    # after it, the robot is at rest: a second SEARCH for the same colour takes one tick, no rotation
    assert worlds[0]["prev_w"] == 0.0
    heading = float(worlds[0]["heading"])
    assert step(worlds, params, SEARCH, target) == 1
    assert worlds[0]["heading"] == heading
    assert worlds[0]["battery"] == 99.0
    assert worlds[0]["counts"][0, COUNT_SEARCH] == 2


@pytest.mark.parametrize("target", [YELLOW, RED, GREEN])
def test_search_times_out_after_72_ticks_when_the_colour_is_never_seen(target):
    """Every ColorBot of the target colour is captured (inactive, ready far in the future); the other
    eight stay active in the seeded layout."""
    params = fresh_params()
    worlds = start_world_b(params, np.uint64(7))
    w = worlds[0]
    for k in BOTS_OF[target]:
        w["bot_active"][k] = 0
        w["bot_ready_tick"][k] = NEVER
    w["bots_changed"] = True
    _resense(worlds, params)
    before = snapshot(worlds)
    assert step(worlds, params, SEARCH, target) == 72
    after = snapshot(worlds)
    assert after["tick"] == before["tick"] + 72
    assert before["battery"] - after["battery"] == 0.5
    assert after["colour_d2"][target] == math.inf
    assert (after["x"], after["y"]) == (before["x"], before["y"])
    omega = _search_omega()
    turned = (after["heading"] - before["heading"]) % (2 * math.pi)
    assert turned == pytest.approx((LATE + 71 * (H + LATE)) * omega, abs=1e-10)  # about 359 degrees
    assert list(w["bot_active"][BOTS_OF[target]]) == [0] * 4
    counts = w["counts"][0]
    assert counts[COUNT_SEARCH] == 1 and counts[COUNT_TARGET + target] == 1 and counts[COUNT_PENALTY] == 0


# --- CAPTURE: penalties -------------------------------------------------------------------------


@pytest.mark.parametrize("target", [YELLOW, RED, GREEN])
def test_capture_with_no_colorbot_in_view_pays_the_penalty(target):
    # a ColorBot of the target colour right behind the robot does not count
    worlds, params = make_world(0.3, 0.3, 2.0, bots={BOTS_OF[target][0]: polar(0.3, 0.3, 2.0 + math.pi, 0.5)})
    before = snapshot(worlds)
    assert before["nearest"] == -1
    assert step(worlds, params, CAPTURE, target) == 1
    after = snapshot(worlds)
    assert after["tick"] == before["tick"] + 1
    assert before["battery"] - after["battery"] == pytest.approx(PENALTY, abs=1e-12)
    assert after["battery"] == 100.0 - PENALTY
    assert (after["x"], after["y"], after["heading"]) == (before["x"], before["y"], before["heading"])
    counts = worlds[0]["counts"][0]
    assert counts[COUNT_PENALTY] == 1 and counts[COUNT_CAPTURE] == 1 and counts[COUNT_TARGET + target] == 1
    assert counts[COUNT_CAPTURED : COUNT_CAPTURED + 3].sum() == 0


@pytest.mark.parametrize("nearest_colour", [YELLOW, RED, GREEN])
@pytest.mark.parametrize("offset", [1, 2])
def test_nearest_rule_capture_when_the_nearest_in_view_has_another_colour_pays_the_penalty(nearest_colour, offset):
    """capture_rule "nearest": the target colour is in view too, but farther: the nearest ColorBot decides."""
    target = (nearest_colour + offset) % 3
    bots = {BOTS_OF[nearest_colour][0]: (0.5, 0.05), BOTS_OF[target][1]: (1.0, -0.05)}
    worlds, params = make_world(0.0, 0.0, 0.0, bots=bots, params=fresh_params(capture_nearest_only=True))
    before = snapshot(worlds)
    assert before["nearest"] == BOTS_OF[nearest_colour][0]
    assert before["colour_d2"][target] < math.inf
    assert step(worlds, params, CAPTURE, target) == 1
    after = snapshot(worlds)
    assert before["battery"] - after["battery"] == pytest.approx(PENALTY, abs=1e-12)
    assert (after["x"], after["y"]) == (before["x"], before["y"])
    assert worlds[0]["counts"][0, COUNT_PENALTY] == 1
    assert worlds[0]["counts"][0, COUNT_CAPTURED : COUNT_CAPTURED + 3].sum() == 0
    # the nearest colour itself is driven to, without a penalty
    worlds, params = make_world(0.0, 0.0, 0.0, bots=bots)
    assert step(worlds, fresh_params(capture_nearest_only=True, capture_timeout_ticks=1), CAPTURE, nearest_colour) == 1
    assert worlds[0]["x"] > 0.0
    assert worlds[0]["counts"][0, COUNT_PENALTY] == 0


@pytest.mark.parametrize("nearest_colour", [YELLOW, RED, GREEN])
@pytest.mark.parametrize("offset", [1, 2])
def test_target_rule_capture_drives_to_the_target_colour_past_a_nearer_other(nearest_colour, offset):
    """capture_rule "target" (shipped): a nearer ColorBot of another colour does not matter; the
    robot steers to the nearest one of the target colour (here 0.05 m right of its axis) and takes it."""
    target = (nearest_colour + offset) % 3
    bots = {BOTS_OF[nearest_colour][0]: (0.5, 0.05), BOTS_OF[target][1]: (1.0, -0.05)}
    worlds, params = make_world(0.0, 0.0, 0.0, bots=bots)
    assert snapshot(worlds)["nearest"] == BOTS_OF[nearest_colour][0]
    assert step(worlds, fresh_params(capture_timeout_ticks=1), CAPTURE, target) == 1
    w = worlds[0]
    assert w["x"] > 0.0 and w["heading"] < 0.0  # turning right, towards the target colour at y = -0.05
    assert w["counts"][0, COUNT_PENALTY] == 0
    worlds, params = make_world(0.0, 0.0, 0.0, bots=bots)
    for _ in range(200):
        if worlds[0]["counts"][0, COUNT_CAPTURED + target] or worlds[0]["counts"][0, COUNT_PENALTY]:
            break
        step(worlds, params, CAPTURE, target)
    assert worlds[0]["counts"][0, COUNT_CAPTURED + target] == 1 and worlds[0]["counts"][0, COUNT_PENALTY] == 0
    assert worlds[0]["counts"][0, COUNT_CAPTURED + nearest_colour] == 0


# --- CAPTURE: driving, rewards, reactivation ----------------------------------------------------


@pytest.mark.parametrize("phase, tick0", [(0, 100), (1, PHASE_TICKS + 100), (2, 2 * PHASE_TICKS + 100)])
@pytest.mark.parametrize("target", [YELLOW, RED, GREEN])
def test_capture_drives_pays_per_metre_captures_and_reactivates(phase, tick0, target):
    rewarded = [YELLOW, RED, GREEN][phase]
    gain = 3.0 if target == rewarded else -0.4
    k = BOTS_OF[target][2]
    bot = (0.6, -0.2)
    start = (-0.4, 0.3)
    heading = math.atan2(bot[1] - start[1], bot[0] - start[0]) + 0.2  # 11.5 deg off, in the cone
    # one-tick CAPTUREs expose every tick; the same world under the default timeout must agree
    params = fresh_params(capture_timeout_ticks=1)
    worlds, params = make_world(*start, heading=heading, bots={k: bot}, tick=tick0, battery=50.0, params=params)
    w = worlds[0]
    assert (w["tick"], w["phase"], w["env"]) == (tick0, phase, phase)
    assert params[0]["env_colour"][w["env"]] == rewarded
    reference = worlds.copy()
    capture_tick = None
    travelled = 0.0
    for _ in range(100):
        s0 = snapshot(worlds)
        assert s0["nearest"] == k
        assert step(worlds, params, CAPTURE, target) == 1
        s1 = snapshot(worlds)
        moved = math.hypot(s1["x"] - s0["x"], s1["y"] - s0["y"])
        travelled += moved
        if w["counts"][phase, COUNT_CAPTURED + target] == 1:
            capture_tick = s0["tick"]
            assert s0["nearest_d2"] <= CAPTURE_RADIUS**2  # within 0.25 m at the tick's start
            assert moved > 0.0  # the lagged substep still moves the body on the capture tick ...
            # ... and is paid for
            assert s1["battery"] == pytest.approx(s0["battery"] + gain - MOVE * moved, abs=1e-12)
            break
        assert s0["nearest_d2"] > CAPTURE_RADIUS**2
        assert moved > 0.0
        assert s0["battery"] - s1["battery"] == pytest.approx(MOVE * moved, abs=1e-12)
    assert capture_tick is not None, "the ColorBot was never captured"
    assert travelled > 0.5  # it really drove there (0.72 m to the centre, 0.47 m to the capture radius)
    assert w["bot_active"][k] == 0
    assert w["bot_ready_tick"][k] == capture_tick + 100
    assert w["nearest"] == -1 and w["colour_d2"][target] == math.inf
    assert w["battery"] == pytest.approx(50.0 + gain - MOVE * travelled, abs=1e-9)
    counts = w["counts"][phase]
    assert counts[COUNT_CAPTURED + target] == 1
    assert counts[COUNT_CAPTURED : COUNT_CAPTURED + 3].sum() == 1
    assert counts[COUNT_PENALTY] == 0
    assert w["counts"][[i for i in range(3) if i != phase]].sum() == 0  # other phases untouched

    # the same CAPTURE as one durative action ends in exactly the same state
    ticks = step(reference, fresh_params(), CAPTURE, target)
    assert ticks == capture_tick - tick0 + 1
    for field in ("tick", "x", "y", "heading", "battery"):
        assert reference[0][field] == w[field], field
    assert reference[0]["counts"][phase, COUNT_CAPTURED + target] == 1
    assert reference[0]["counts"][phase, COUNT_CAPTURE] == 1

    # inactive for exactly 100 ticks: one-tick penalty CAPTUREs (another colour) while at rest
    other = (target + 1) % 3
    pose = (float(w["x"]), float(w["y"]), float(w["heading"]))
    while w["tick"] < capture_tick + 100:
        assert w["bot_active"][k] == 0, int(w["tick"])
        assert w["nearest"] != k
        assert step(worlds, params, CAPTURE, other) == 1
        assert (float(w["x"]), float(w["y"]), float(w["heading"])) == pose
    assert w["tick"] == capture_tick + 100
    assert w["bot_active"][k] == 1
    assert w["nearest"] == k  # visible again, right in front of the robot
    assert w["colour_d2"][target] == w["nearest_d2"] <= CAPTURE_RADIUS**2
    assert w["counts"][phase, COUNT_PENALTY] == capture_tick + 100 - (capture_tick + 1)


@pytest.mark.parametrize(
    "tick0, target, battery, expected",
    [
        (0, YELLOW, 99.0, 100.0),  # +3 clamped at the capacity
        (0, YELLOW, 100.0, 100.0),
        (0, YELLOW, 97.0, 100.0),
        (0, YELLOW, 90.0, 93.0),
        (0, RED, 100.0, 99.6),  # -0.4 from a full battery
        (0, GREEN, 50.0, 49.6),
        (PHASE_TICKS, RED, 99.5, 100.0),
        (PHASE_TICKS, YELLOW, 50.0, 49.6),
        (2 * PHASE_TICKS, GREEN, 98.0, 100.0),
        (2 * PHASE_TICKS, RED, 50.0, 49.6),
    ],
)
def test_capture_gain_at_rest_and_clamp(tick0, target, battery, expected):
    k = BOTS_OF[target][0]
    worlds, params = make_world(bots={k: (0.2, 0.0)}, battery=battery, tick=tick0)
    assert worlds[0]["nearest"] == k
    assert step(worlds, params, CAPTURE, target) == 1
    w = worlds[0]
    assert w["battery"] == pytest.approx(expected, abs=1e-12)  # at rest: no movement, no cost
    assert w["battery"] <= CAPACITY
    phase = tick0 // PHASE_TICKS
    assert COUNT_NAMES[COUNT_CAPTURED + target] == f"CAPTURED_{COLOURS[target]}"
    assert w["counts"][phase, COUNT_CAPTURED + target] == 1
    assert w["counts"][phase, COUNT_CAPTURED : COUNT_CAPTURED + 3].sum() == 1
    assert w["counts"][phase, COUNT_PENALTY] == 0
    # captured at rest (the pose did not change): the sensing still drops the ColorBot
    assert w["bot_active"][k] == 0 and w["nearest"] == -1 and w["colour_d2"][target] == math.inf


def test_capture_radius_is_inclusive():
    assert CAPTURE_RADIUS**2 == 0.0625
    worlds, params = make_world(bots={0: (CAPTURE_RADIUS, 0.0)})
    assert worlds[0]["nearest_d2"] == 0.0625
    assert step(worlds, fresh_params(capture_timeout_ticks=1), CAPTURE, YELLOW) == 1
    assert worlds[0]["counts"][0, COUNT_CAPTURED + YELLOW] == 1
    assert worlds[0]["battery"] == 100.0

    worlds, params = make_world(bots={0: (CAPTURE_RADIUS + 1e-9, 0.0)}, battery=50.0)
    step(worlds, fresh_params(capture_timeout_ticks=1), CAPTURE, YELLOW)
    assert worlds[0]["counts"][0, COUNT_CAPTURED + YELLOW] == 0
    assert worlds[0]["x"] > 0.0
    assert 50.0 - worlds[0]["battery"] == pytest.approx(MOVE * worlds[0]["x"], abs=1e-12)


def test_capture_times_out_after_120_ticks():
    # a ColorBot beyond the wall can never be reached
    worlds, params = make_world(bots={0: (2.5, 0.0)})
    assert step(worlds, params, CAPTURE, YELLOW) == 120
    w = worlds[0]
    assert w["x"] == pytest.approx(2.0 - 0.085, abs=1e-12)
    assert 100.0 - w["battery"] == pytest.approx(MOVE * w["x"], abs=1e-9)  # metres driven, not ticks
    assert w["counts"][0, COUNT_CAPTURED : COUNT_CAPTURED + 3].sum() == 0
    assert w["counts"][0, COUNT_PENALTY] == 0


# --- the reward schedule ------------------------------------------------------------------------


def _bot_state(w):
    return {f: w[f].copy() for f in ("bot_x", "bot_y", "bot_active", "bot_ready_tick")}


def test_rewarded_colour_switches_at_14400_and_28800_and_bots_are_untouched():
    params = fresh_params(search_timeout_ticks=1)  # one-tick SEARCHes step the clock
    worlds = start_world_b(params, np.uint64(5))
    w = worlds[0]
    w["bot_active"][4] = 0  # a captured ColorBot still waiting at the first switch ...
    w["bot_ready_tick"][4] = PHASE_TICKS + 50
    w["bot_active"][8] = 0  # ... and one waiting across both switches
    w["bot_ready_tick"][8] = NEVER
    w["bots_changed"] = True
    _resense(worlds, params)

    def colour():
        return int(params[0]["env_colour"][w["env"]])

    seen = []
    for t0, phase_before, phase_after in [(PHASE_TICKS - 2, 0, 0), (PHASE_TICKS - 1, 0, 1),
                                          (2 * PHASE_TICKS - 1, 1, 2), (3 * PHASE_TICKS - 2, 2, 2)]:
        w["tick"] = t0
        w["bot_ready_tick"][4] = t0 + 50  # still waiting at this switch
        assert w["phase"] == phase_before
        bots = _bot_state(w)
        assert step(worlds, params, SEARCH, YELLOW) == 1
        assert (w["tick"], w["phase"], w["env"]) == (t0 + 1, phase_after, phase_after)
        seen.append(colour())
        after = _bot_state(w)
        for field, value in bots.items():
            np.testing.assert_array_equal(after[field], value, err_msg=field)
    assert seen == [YELLOW, RED, GREEN, GREEN]
    assert w["next_phase_tick"] == 3 * PHASE_TICKS
    assert w["bot_active"][4] == 0 and w["bot_active"][8] == 0


@pytest.mark.parametrize(
    "tick0, target, gain",
    [
        (PHASE_TICKS - 1, YELLOW, 3.0),  # the last tick of TYPE1
        (PHASE_TICKS, YELLOW, -0.4),  # the first tick of TYPE2
        (PHASE_TICKS, RED, 3.0),
        (2 * PHASE_TICKS - 1, RED, 3.0),
        (2 * PHASE_TICKS - 1, GREEN, -0.4),
        (2 * PHASE_TICKS, GREEN, 3.0),
        (2 * PHASE_TICKS, RED, -0.4),
    ],
)
def test_capture_reward_follows_the_phase_of_the_capture_tick(tick0, target, gain):
    worlds, params = make_world(bots={BOTS_OF[target][1]: (0.2, 0.0)}, tick=tick0, battery=50.0)
    assert step(worlds, params, CAPTURE, target) == 1
    assert worlds[0]["battery"] == pytest.approx(50.0 + gain, abs=1e-12)
    assert worlds[0]["counts"][tick0 // PHASE_TICKS, COUNT_CAPTURED + target] == 1


def test_a_durative_action_crossing_the_switch_is_counted_in_its_start_phase():
    worlds, params = make_world(bots={}, tick=PHASE_TICKS - 10)
    assert step(worlds, params, SEARCH, GREEN) == 72
    w = worlds[0]
    assert w["tick"] == PHASE_TICKS + 62 and w["phase"] == 1
    assert w["counts"][0, COUNT_SEARCH] == 1 and w["counts"][1].sum() == 0
    # the battery average of each phase takes the ticks lived in it
    assert w["phase_battery_sum"][1] == pytest.approx(62 * 99.5, abs=1e-9)


# --- ColorBots are solid ------------------------------------------------------------------------


def _min_bot_distance(w, n=12):
    return float(np.min(np.hypot(w["bot_x"][:n] - w["x"], w["bot_y"][:n] - w["y"])))


@pytest.mark.parametrize("lateral", [0.0, 0.01, -0.03])
def test_robot_driven_into_a_captured_colorbot_stops_at_contact(lateral):
    """A captured (inactive, unseen) ColorBot stands between the robot and its target."""
    params = fresh_params(capture_timeout_ticks=1)
    worlds, params = make_world(-0.6, lateral, 0.0, bots={1: (0.6, 0.0)}, inactive={4: (0.0, 0.0)},
                                battery=50.0, params=params)
    w = worlds[0]
    assert w["nearest"] == 1
    closest = math.inf
    for _ in range(160):
        x0, y0, b0 = float(w["x"]), float(w["y"]), float(w["battery"])
        step(worlds, params, CAPTURE, RED)
        d = math.hypot(w["x"] - 0.0, w["y"] - 0.0)
        assert d >= CONTACT - 1e-12
        closest = min(closest, d)
        moved = math.hypot(w["x"] - x0, w["y"] - y0)
        captured = w["counts"][0, COUNT_CAPTURED + RED] == 1
        gain = -0.4 if captured else 0.0  # RED is not rewarded in TYPE1
        assert w["battery"] - b0 == pytest.approx(gain - MOVE * moved, abs=1e-12)  # metres actually moved
        if captured or w["nearest"] != 1:
            break
    assert closest == pytest.approx(CONTACT, abs=1e-3)  # it did run into it
    if lateral == 0.0:  # dead centre: stuck at contact, pushing for free
        assert (w["x"], w["y"]) == (pytest.approx(-CONTACT, abs=1e-12), 0.0)
        assert w["counts"][0, COUNT_CAPTURED + RED] == 0


def test_robot_driven_straight_into_its_target_never_overlaps_it():
    """With captures switched off (radius 0), CAPTURE drives straight into the ColorBot."""
    params = fresh_params(capture_radius_sq=0.0)
    worlds, params = make_world(-0.5, 0.0, 0.0, bots={2: (0.5, 0.0)}, params=params)
    one_tick = fresh_params(capture_radius_sq=0.0, capture_timeout_ticks=1)
    w = worlds[0]
    for _ in range(120):
        step(worlds, one_tick, CAPTURE, GREEN)
        assert math.hypot(w["x"] - 0.5, w["y"]) >= CONTACT - 1e-12
        assert w["nearest"] == 2
    assert w["x"] == pytest.approx(0.5 - CONTACT, abs=1e-12)
    # a durative CAPTURE from the same start agrees
    worlds, params = make_world(-0.5, 0.0, 0.0, bots={2: (0.5, 0.0)}, params=params)
    assert step(worlds, params, CAPTURE, GREEN) == 120
    assert worlds[0]["x"] == pytest.approx(0.5 - CONTACT, abs=1e-12)


def test_every_tick_of_random_lifetimes_keeps_the_bodies_apart():
    rng = np.random.default_rng(3)
    params = fresh_params(capture_timeout_ticks=1, search_timeout_ticks=1)
    for key in range(3):
        worlds = start_world_b(params, np.uint64(1000 + key))
        w = worlds[0]
        for _ in range(1500):
            w["battery"] = 100.0
            step(worlds, params, int(rng.random() < 0.8), int(rng.integers(0, 3)))
            assert _min_bot_distance(w) >= CONTACT - 1e-12
            assert params[0]["x_min_m"] <= w["x"] <= params[0]["x_max_m"]
            assert params[0]["y_min_m"] <= w["y"] <= params[0]["y_max_m"]


def test_a_colorbot_near_a_wall_cannot_push_the_robot_through_the_wall():
    """A captured ColorBot at (1.8, 0), 0.2 m from the wall (the config accepts any |x| <= 2 m), leaves
    a gap narrower than the robot; a robot driving down along the wall must stay inside it."""
    assert scenario_from_dict({"extends": "b", "bots": {"layout": [{"colour": "RED", "x_m": 1.8, "y_m": 0.0}]}})
    params = fresh_params(capture_timeout_ticks=1)
    worlds, params = make_world(1.9, 0.5, -math.pi / 2, bots={1: (1.9, -0.7)}, inactive={4: (1.8, 0.0)},
                                params=params)
    w = worlds[0]
    widest = -math.inf
    for _ in range(40):
        step(worlds, params, CAPTURE, RED)
        assert math.hypot(w["x"] - 1.8, w["y"]) >= CONTACT - 1e-12
        widest = max(widest, float(w["x"]))
        if w["counts"][0, COUNT_CAPTURED + RED]:
            break
    assert widest <= params[0]["x_max_m"]  # 1.915 m; the robot's centre reaches about 1.97 m


def test_a_stationary_robot_is_never_moved():
    """Overlapping a ColorBot at rest (placed there by hand), the robot stays where it is."""
    bots = {0: (0.1, 0.0), 1: (0.5, 0.0)}  # an overlapping YELLOW right in front, a RED behind it
    worlds, params = make_world(0.0, 0.0, 0.0, bots=bots)
    assert worlds[0]["nearest"] == 0
    step(worlds, params, CAPTURE, GREEN)  # penalty: no GREEN in view
    assert (worlds[0]["x"], worlds[0]["y"]) == (0.0, 0.0)
    assert worlds[0]["counts"][0, COUNT_PENALTY] == 1
    # rotation on the spot while overlapping: no push either
    worlds, params = make_world(0.0, 0.0, math.pi, bots=bots)
    assert step(worlds, params, SEARCH, RED) > 1
    assert (worlds[0]["x"], worlds[0]["y"]) == (0.0, 0.0)
    # an inactive overlapping ColorBot neither
    worlds, params = make_world(0.0, 0.0, 0.0, bots={}, inactive={0: (0.0, 0.12)})
    step(worlds, params, CAPTURE, YELLOW)
    assert (worlds[0]["x"], worlds[0]["y"]) == (0.0, 0.0)


# --- sensing ------------------------------------------------------------------------------------


def test_nearest_of_each_colour_in_the_cone():
    bots = {
        0: (0.5, 0.05),  # YELLOW, 0.5025 m
        3: (1.0, 0.0),  # YELLOW, farther
        1: (0.8, -0.1),  # RED
        4: (2.0, 0.2),  # RED, farther
        2: (0.3, 0.3),  # GREEN, nearer than all but 45 deg off: outside the cone
        5: (-1.0, 0.0),  # GREEN behind
    }
    worlds, params = make_world(0.0, 0.0, 0.0, bots=bots)
    w = worlds[0]
    np.testing.assert_allclose(w["colour_d2"], [0.5**2 + 0.05**2, 0.8**2 + 0.1**2, math.inf], rtol=0, atol=1e-15)
    assert w["nearest"] == 0
    assert w["nearest_d2"] == w["colour_d2"][YELLOW]
    s = np.empty(5)
    _observe(worlds, params, 0.37, s)
    expected = [1.0, 0.37, 1 - math.hypot(0.5, 0.05) / 3.0, 1 - math.hypot(0.8, 0.1) / 3.0, 0.0]
    np.testing.assert_allclose(s, expected, rtol=0, atol=1e-15)
    # nothing in view: only the bias and the average are non-zero
    worlds, params = make_world(0.0, 0.0, math.pi / 2, bots=bots)
    _observe(worlds, params, -0.25, s)
    np.testing.assert_array_equal(s, [1.0, -0.25, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("colour", [YELLOW, RED, GREEN])
@pytest.mark.parametrize("side", [1.0, -1.0])
@pytest.mark.parametrize("bearing_deg, visible", [(14.9, True), (15.1, False), (0.0, True), (170.0, False)])
def test_cone_edges(colour, side, bearing_deg, visible):
    rx, ry, heading = 0.1, -0.2, 0.7
    k = BOTS_OF[colour][3]
    worlds, params = make_world(rx, ry, heading, bots={k: polar(rx, ry, heading + side * math.radians(bearing_deg), 1.0)})
    w = worlds[0]
    s = np.empty(5)
    _observe(worlds, params, 0.0, s)
    if visible:
        assert w["nearest"] == k
        assert w["colour_d2"][colour] == pytest.approx(1.0, abs=1e-12)
        assert s[2 + colour] == pytest.approx(1.0 - 1.0 / 3.0, abs=1e-12)
    else:
        assert w["nearest"] == -1
        assert w["colour_d2"][colour] == math.inf
        assert s[2 + colour] == 0.0


@pytest.mark.parametrize("gap, visible", [(0.0, False), (1e-6, True)])
def test_range_is_strict(gap, visible):
    worlds, params = make_world(0.0, -1.5, math.pi / 2, bots={2: (0.0, 1.5 - gap)})
    w = worlds[0]
    assert bool(w["colour_d2"][GREEN] < math.inf) is visible
    s = np.empty(5)
    _observe(worlds, params, 0.0, s)
    assert s[2 + GREEN] == (pytest.approx(gap / 3.0, abs=1e-12) if visible else 0.0)


def test_inactive_colorbots_are_not_sensed():
    worlds, params = make_world(bots={0: (0.5, 0.0), 1: (1.0, 0.0)})
    w = worlds[0]
    assert w["nearest"] == 0
    w["bot_active"][0] = 0
    w["bot_ready_tick"][0] = NEVER
    w["bots_changed"] = True
    _resense(worlds, params)
    assert w["nearest"] == 1
    assert w["colour_d2"][YELLOW] == math.inf


_SENSED = ("colour_d2", "nearest", "nearest_d2", "bot_active", "next_ready_tick")


def _assert_cache_matches_recomputation(worlds, params, label):
    forced = worlds.copy()
    _force_resense(forced, params)
    for field in _SENSED:
        np.testing.assert_array_equal(worlds[0][field], forced[0][field], err_msg=f"{field} {label}")
    # and the cached world itself, re-sensed through the cache, is unchanged
    again = worlds.copy()
    _resense(again, params)
    for field in _SENSED:
        np.testing.assert_array_equal(worlds[0][field], again[0][field], err_msg=f"{field} {label}")


@pytest.mark.parametrize("key", [11, 12, 13])
def test_sensing_cache_matches_a_forced_recomputation(key):
    """Random decisions, many captures and reactivations: after every decision the cached readings
    equal a full recomputation. Short timeouts make many decisions; CAPTUREs of the nearest colour in
    view (a priori unknown) are favoured so that ColorBots are captured and come back."""
    rng = np.random.default_rng(key)
    params = fresh_params(reactivation_ticks=30)
    short = fresh_params(reactivation_ticks=30, capture_timeout_ticks=5, search_timeout_ticks=5)
    worlds = start_world_b(params, np.uint64(key))
    w = worlds[0]
    _assert_cache_matches_recomputation(worlds, params, "at birth")
    reactivations = 0
    for i in range(3000):
        w["battery"] = 100.0  # a long life (the battery plays no part in sensing)
        was_inactive = w["bot_active"][:12] == 0
        u = rng.random()
        p = short if rng.random() < 0.7 else params
        if u < 0.55 and w["nearest"] >= 0:  # go for the nearest ColorBot in view
            action, target = CAPTURE, int(p[0]["bot_colour"][w["nearest"]])
        else:
            action, target = int(u < 0.75), int(rng.integers(0, 3))
        step(worlds, p, action, target)
        reactivations += int(np.sum(was_inactive & (w["bot_active"][:12] == 1)))
        _assert_cache_matches_recomputation(worlds, params, f"after decision {i}, tick {int(w['tick'])}")
    captures = int(w["counts"][:, COUNT_CAPTURED : COUNT_CAPTURED + 3].sum())
    assert captures >= 10
    assert reactivations >= 5
    assert w["counts"][:, COUNT_PENALTY].sum() >= 10


def test_sensing_cache_sees_a_reactivation_while_standing_still():
    """Standing still (penalties only), the cache must still notice the reactivation tick."""
    worlds, params = make_world(bots={0: (0.6, 0.0)}, battery=50.0)
    w = worlds[0]
    t0 = int(w["tick"])
    w["bot_active"][0] = 0
    w["bot_ready_tick"][0] = t0 + 7
    w["bots_changed"] = True
    _resense(worlds, params)
    assert w["nearest"] == -1 and w["next_ready_tick"] == t0 + 7
    for _ in range(6):
        step(worlds, params, CAPTURE, RED)
        assert w["nearest"] == -1
    step(worlds, params, CAPTURE, RED)
    assert w["tick"] == t0 + 7 and w["nearest"] == 0 and w["bot_active"][0] == 1
    assert w["colour_d2"][YELLOW] == pytest.approx(0.36, abs=1e-15)


# --- Model B: performance metric and learning rule ----------------------------------------------


@pytest.mark.parametrize(
    "average, expected",
    [(-1.0, 0.01), (-0.5, 0.01), (0.0, 0.01 + 9.99 / 6), (1.0, 0.01 + 9.99 / 2), (2.5, 10.0), (4.0, 10.0)],
)
def test_performance_metric_eq_3_2(average, expected):
    assert performance_metric(average) == pytest.approx(expected, abs=1e-12)
    assert 0.01 <= performance_metric(average) <= 10.0


def test_performance_metric_is_monotone_and_clamped():
    values = [performance_metric(a) for a in np.linspace(-2.0, 4.0, 601)]
    assert all(b >= a for a, b in zip(values, values[1:]))
    assert values[0] == pytest.approx(0.01, abs=1e-15) and values[-1] == pytest.approx(10.0, abs=1e-12)


def _learner(actor_hidden=0, critic_hidden=0, key=17):
    genome = LAYOUT_B.random(key, 1)[0]
    genome[g.ACTOR_HIDDEN] = actor_hidden
    genome[g.CRITIC_HIDDEN] = critic_hidden
    genome[g.ALPHA1] = 0.3
    genome[g.ALPHA2] = 0.4
    genome[g.GAMMA] = 0.9
    learners = new_learner_b(genome, 120, 2.0, np.uint64(5))
    m = learners[0]
    m["s"][:] = [1.0, 0.2, 0.5, 0.0, 0.3]
    m["s_next"][:] = [1.0, 0.1, 0.0, 0.6, 0.0]
    return learners


@pytest.mark.parametrize("action", [SEARCH, CAPTURE])
@pytest.mark.parametrize("target", [YELLOW, RED, GREEN])
def test_learn_b_target_head_learns_only_after_capture_linear(action, target):
    learners = _learner()
    m = learners[0]
    _select(learners, 5.0, 0.5, 0.5)
    probs = m["probs"].copy()
    assert probs[0] + probs[1] == pytest.approx(1.0) and probs[2:].sum() == pytest.approx(1.0)
    before = m["actor_linear"].copy()
    reward = 0.7
    v_s = float(m["critic_linear"][0] @ m["s"])
    v_next = float(m["critic_linear"][0] @ m["s_next"])
    delta = reward + 0.9 ** (6 / 2.0) * v_next - v_s
    assert _learn(learners, action, target, reward, 6)
    after = m["actor_linear"]
    s = m["s"]
    # the action head learns in both cases: w += alpha2 delta (I - P) s
    for a in range(2):
        grad = delta * ((1.0 if a == action else 0.0) - probs[a])
        np.testing.assert_allclose(after[a], before[a] + 0.4 * grad * s, rtol=0, atol=1e-12)
    assert not np.array_equal(after[:2], before[:2])
    if action == SEARCH:
        np.testing.assert_array_equal(after[2:5], before[2:5])  # bit for bit
    else:
        for t in range(3):
            grad = delta * ((1.0 if t == target else 0.0) - probs[2 + t])
            np.testing.assert_allclose(after[2 + t], before[2 + t] + 0.4 * grad * s, rtol=0, atol=1e-12)
        assert not np.array_equal(after[2:5], before[2:5])
        assert np.all(after[2:5, 3] == before[2:5, 3])  # s3 = 0: those weights cannot move
        # delta > 0 makes the chosen colour more likely
        assert (delta > 0) == (after[2 + target] @ s > before[2 + target] @ s)


def test_learn_b_target_head_of_a_hidden_actor_learns_only_after_capture():
    for action in (SEARCH, CAPTURE):
        learners = _learner(actor_hidden=3, critic_hidden=2)
        m = learners[0]
        _select(learners, 3.0, 0.2, 0.8)
        w1, w2 = m["actor_w1"].copy(), m["actor_w2"].copy()
        assert _learn(learners, action, GREEN, -0.9, 3)
        changed = not np.array_equal(m["actor_w2"][2:5], w2[2:5])
        assert changed is (action == CAPTURE)
        assert not np.array_equal(m["actor_w2"][:2], w2[:2])
        assert not np.array_equal(m["actor_w1"][:3], w1[:3])
        np.testing.assert_array_equal(m["actor_w1"][3:], w1[3:])  # unused hidden units


def test_select_b_samples_both_heads():
    learners = _learner()
    m = learners[0]
    a, t = _select(learners, 2.0, 0.0, 0.0)
    assert (a, t) == (0, 0)
    a, t = _select(learners, 2.0, 0.999999, 0.999999)
    assert (a, t) == (1, 2)
    p = m["probs"]
    a, t = _select(learners, 2.0, p[0] + 1e-9, p[2] + 1e-9)
    assert (a, t) == (1, 1)
