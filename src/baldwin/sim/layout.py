"""Targets drawn afresh per seed (`random_positions` of `packs` / `bots`, docs/assumptions.md
[layout-random]): the kernel constants and the placement, shared by both worlds' `new_world`.

Placement on the arena stream, after the start pose: for each target in layout order, up to
`max_attempts` candidates uniform in the clearance box (x then y per candidate); the first one at
least `min_spacing_m` from the start position and from every target placed before it is kept, else
the candidate whose nearest such neighbour is farthest (the first of equals). Kernels cannot raise,
so the fallback is deterministic; the config refuses a spacing no placement could meet.
"""

from __future__ import annotations

import numba as nb

from baldwin import rng

LAYOUT_PARAM_FIELDS = [
    ("random_layout", "?"),  # targets drawn afresh, else the layout jittered
    ("layout_x_lo_m", "f8"),  # the clearance box of a drawn target's centre
    ("layout_x_hi_m", "f8"),
    ("layout_y_lo_m", "f8"),
    ("layout_y_hi_m", "f8"),
    ("layout_spacing_sq", "f8"),  # min_spacing_m squared
    ("layout_attempts", "i8"),
]


def fill_layout_params(p, cfg, targets) -> None:
    """Set LAYOUT_PARAM_FIELDS of record `p` from the `packs` or `bots` section `targets`."""
    chosen = targets.random_positions
    p["random_layout"] = chosen is not None
    if chosen is None:
        return
    half_w, half_l = cfg.arena.width_m / 2, cfg.arena.length_m / 2
    c = chosen.wall_clearance_m
    p["layout_x_lo_m"], p["layout_x_hi_m"] = -half_w + c, half_w - c
    p["layout_y_lo_m"], p["layout_y_hi_m"] = -half_l + c, half_l - c
    p["layout_spacing_sq"] = chosen.min_spacing_m**2
    p["layout_attempts"] = chosen.max_attempts


@nb.njit(cache=True, error_model="numpy")
def place_targets(xs, ys, n, p, state, start_x, start_y):
    """Draw the positions of targets 0..n-1 into xs, ys (see the module docstring)."""
    for k in range(n):
        best_x, best_y, best_d2 = 0.0, 0.0, -1.0
        for _ in range(p.layout_attempts):
            x = p.layout_x_lo_m + rng.next_uniform(state) * (p.layout_x_hi_m - p.layout_x_lo_m)
            y = p.layout_y_lo_m + rng.next_uniform(state) * (p.layout_y_hi_m - p.layout_y_lo_m)
            d2 = (x - start_x) * (x - start_x) + (y - start_y) * (y - start_y)
            for j in range(k):
                e2 = (x - xs[j]) * (x - xs[j]) + (y - ys[j]) * (y - ys[j])
                if e2 < d2:
                    d2 = e2
            if d2 > best_d2:
                best_x, best_y, best_d2 = x, y, d2
            if d2 >= p.layout_spacing_sq:
                break
        xs[k] = best_x
        ys[k] = best_y
