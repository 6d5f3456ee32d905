"""Foot-bot differential-drive kinematics exactly as ARGoS3's dynamics2d engine integrates them.

ARGoS fixes the body velocity once per tick from the heading at the start of the tick, but its physics
library moves bodies before applying the new velocity, so the first of the substeps still uses the
previous tick's velocity (golden/argos/README.md):

    x[k+1]  = x[k]  + h v[k-1] cos(th[k-1]) + (n-1) h v[k] cos(th[k])
    th[k+1] = th[k] + h w[k-1]              + (n-1) h w[k]

with v = (vr + vl)/2, w = (vr - vl)/B, h = tick / n. The yaw is kept in (-pi, pi], as ARGoS reports
it. The body is any numba record with fields x, y, heading, cos_h, sin_h, trig_stale, prev_vx,
prev_vy, prev_w. cos_h and sin_h are recomputed lazily (`ensure_trig`) when something reads them:
a pure rotation (SEARCH) needs no trigonometry until the robot senses or drives.
"""

import math

import numba as nb

from baldwin.sim.sensing import wrap_angle


@nb.njit(cache=True, error_model="numpy", inline="always")
def ensure_trig(body):
    """Bring cos_h, sin_h up to date with the heading."""
    if body.trig_stale:
        body.cos_h = math.cos(body.heading)
        body.sin_h = math.sin(body.heading)
        body.trig_stale = False


@nb.njit(cache=True, error_model="numpy", inline="always")
def footbot_step(body, v_left_m_s, v_right_m_s, p):
    """Advance one tick under wheel speeds set this tick; walls clamp the body centre."""
    v = (v_right_m_s + v_left_m_s) * 0.5
    w = (v_right_m_s - v_left_m_s) / p.wheel_base_m
    vx = 0.0
    vy = 0.0
    if v != 0.0:
        ensure_trig(body)
        vx = v * body.cos_h
        vy = v * body.sin_h
    x = body.x + p.substep_s * body.prev_vx + p.late_substeps_s * vx
    y = body.y + p.substep_s * body.prev_vy + p.late_substeps_s * vy
    if body.prev_w != 0.0 or w != 0.0:
        body.heading = wrap_angle(body.heading + p.substep_s * body.prev_w + p.late_substeps_s * w)
        body.trig_stale = True
    body.prev_vx = vx
    body.prev_vy = vy
    body.prev_w = w
    # the arena walls stop the body (it slides along them)
    body.x = min(max(x, p.x_min_m), p.x_max_m)
    body.y = min(max(y, p.y_min_m), p.y_max_m)
