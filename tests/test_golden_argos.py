"""The simulator against recorded ARGoS3 traces (tests/golden/README.md): kinematics and RAB readings."""

from __future__ import annotations

import csv
import math

import numba
import numpy as np
import pytest

from baldwin.reference.common import Robot, wrap_angle
from baldwin.sim import scenario_a
from baldwin.sim.kinematics import footbot_step
from baldwin.sim.sensing import bearing, visible_d2
from conftest import GOLDEN, scenario_with

TRACES = sorted(GOLDEN.glob("kinematics_*.csv"))
# a large arena so that no wall interferes with the 200-tick traces
OPEN_ARENA = {"arena.width_m": 100.0, "arena.length_m": 100.0}


def read_trace(path):
    rows = list(csv.DictReader(path.open()))
    wheels = np.array([[float(r["v_left_cm_s"]), float(r["v_right_cm_s"])] for r in rows]) / 100.0
    poses = np.array([[float(r["x_m"]), float(r["y_m"]), float(r["yaw_rad"])] for r in rows])
    return wheels, poses


@numba.njit
def replay_kernel(worlds, params, wheels):
    w, p = worlds[0], params[0]
    w.x, w.y, w.heading = 0.0, 0.0, 0.0
    w.cos_h, w.sin_h, w.trig_stale = 1.0, 0.0, False
    w.prev_vx, w.prev_vy, w.prev_w = 0.0, 0.0, 0.0
    poses = np.empty((wheels.shape[0], 3))
    for k in range(wheels.shape[0]):  # row k: the pose before the command of row k acts
        poses[k, 0], poses[k, 1], poses[k, 2] = w.x, w.y, w.heading
        footbot_step(w, wheels[k, 0], wheels[k, 1], p)
    return poses


def assert_poses_match(got, want):
    assert np.abs(got[:, :2] - want[:, :2]).max() < 1e-9
    yaw_error = np.array([wrap_angle(a - b) for a, b in zip(got[:, 2], want[:, 2])])
    assert np.abs(yaw_error).max() < 1e-9


def test_all_four_traces_present():
    assert [p.stem for p in TRACES] == [f"kinematics_{n}" for n in ("alternating", "arc", "rotate", "straight")]


@pytest.mark.parametrize("trace", TRACES, ids=lambda p: p.stem)
def test_kernel_kinematics_match_argos(trace):
    wheels, want = read_trace(trace)
    params = scenario_a.params_a(scenario_with(**OPEN_ARENA))
    worlds = scenario_a.start_world_a(params, np.uint64(1))
    assert_poses_match(replay_kernel(worlds, params, wheels), want)


@pytest.mark.parametrize("trace", TRACES, ids=lambda p: p.stem)
def test_reference_kinematics_match_argos(trace):
    wheels, want = read_trace(trace)
    cfg, robot = scenario_with(**OPEN_ARENA), Robot(0.0, 0.0, 0.0)
    got = []
    for v_left, v_right in wheels:
        got.append((robot.x, robot.y, robot.heading))
        robot.drive(cfg, v_left, v_right)
    assert_poses_match(np.array(got), want)


def test_plain_euler_would_fail_the_trace():
    """The one-substep lag matters: forward Euler is 10 % of a tick's motion off (README)."""
    wheels, want = read_trace(GOLDEN / "kinematics_straight.csv")
    x = np.concatenate([[0.0], np.cumsum(wheels[:-1, 0] * 0.5)])
    assert np.abs(x - want[:, 0]).max() > 1e-3


def rab_rows():
    return list(csv.DictReader((GOLDEN / "rab_readings.csv").open()))


@pytest.mark.parametrize("row", rab_rows()[::5], ids=lambda r: f"{r['placement_x_m']},{r['placement_y_m']}")
def test_rab_readings(row):
    """Received iff strictly within range; centre-to-centre range; bearing atan2 in the robot frame."""
    dx, dy = float(row["placement_x_m"]), float(row["placement_y_m"])
    received = row["received"] == "1"
    # kernel: facing the emitter, so only the range test can reject it
    facing = math.atan2(dy, dx)
    d2 = visible_d2(dx, dy, math.cos(facing), math.sin(facing), 3.0**2, 0.0)
    assert (d2 >= 0.0) == received
    # reference: the RAB reading itself, receiver at the origin with yaw 0
    reading = Robot(0.0, 0.0, 0.0).rab_reading(dx, dy, 3.0)
    assert (reading is not None) == received
    if received:
        assert abs(reading[0] * 100.0 - float(row["range_cm"])) < 1e-9
        assert abs(reading[1] - float(row["bearing_rad"])) < 1e-9
        assert abs(math.sqrt(d2) * 100.0 - float(row["range_cm"])) < 1e-9
        assert abs(bearing(dx, dy, 0.0) - float(row["bearing_rad"])) < 1e-9


@pytest.mark.parametrize("degrees, inside", [(0, True), (14, True), (-14, True), (16, False), (-16, False), (90, False), (180, False)])
def test_cone_filter_on_golden_bearings(degrees, inside):
    a = math.radians(degrees)
    dx, dy = math.cos(a), math.sin(a)
    cone_cos_sq = math.cos(math.radians(15.0)) ** 2
    assert (visible_d2(dx, dy, 1.0, 0.0, 9.0, cone_cos_sq) >= 0.0) == inside


def test_bearing_of_180_degrees_is_plus_pi():
    assert bearing(-1.0, 0.0, 0.0) == math.pi
