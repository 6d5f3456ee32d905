"""Range-and-bearing perception filtered to the forward cone, by dot products and squared distances.

ARGoS's RAB sensor reports a message only when the centre-to-centre distance is strictly below the
range; the thesis's controller keeps those whose bearing lies within +-cone_half_angle of the heading
(2.2.1). With d the vector to the target and f the unit heading, |bearing| <= a  <=>  d.f >= 0 and
(d.f)^2 >= cos^2(a) |d|^2, so no trigonometry is needed.
"""

import math

import numba as nb


@nb.njit(cache=True, error_model="numpy", inline="always")
def visible_d2(dx, dy, cos_h, sin_h, range_sq, cone_cos_sq):
    """Squared distance to a target at offset (dx, dy) if it is received and in the cone, else -1."""
    d2 = dx * dx + dy * dy
    ahead = dx * cos_h + dy * sin_h
    # all three tests, then one branch: the outcome is hard to predict, a mispredicted branch costs more
    visible = (d2 < range_sq) & (ahead > 0.0) & (ahead * ahead >= cone_cos_sq * d2)
    return d2 if visible else -1.0


@nb.njit(cache=True, error_model="numpy", inline="always")
def wrap_angle(a):
    """Angle in (-pi, pi], by whole turns (inputs here are within a turn or two of the range)."""
    while a > math.pi:
        a -= 2.0 * math.pi
    while a <= -math.pi:
        a += 2.0 * math.pi
    return a


@nb.njit(cache=True, error_model="numpy", inline="always")
def bearing(dx, dy, heading):
    """Bearing of offset (dx, dy) in the robot frame, counter-clockwise positive, in (-pi, pi].

    Computed as ARGoS's RAB sensor reports it: world-frame atan2 minus the robot's yaw (in (-pi, pi]).
    """
    return wrap_angle(math.atan2(dy, dx) - heading)
