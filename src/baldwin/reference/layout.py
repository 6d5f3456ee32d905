"""Reference twin of sim/layout.py: targets drawn afresh per seed (docs/assumptions.md [layout-random]),
written from the rule, not from the kernel."""

from __future__ import annotations

from baldwin.reference.common import SplitMix64


def drawn_positions(cfg, targets, arena: SplitMix64, start: tuple[float, float]) -> list[tuple[float, float]]:
    """One position per target of `targets.layout`: per target, candidates uniform in the arena less
    the wall clearance until one keeps min_spacing_m from the start and every earlier target; after
    max_attempts candidates, the one whose nearest such neighbour is farthest."""
    rule = targets.random_positions
    half_w, half_l = cfg.arena.width_m / 2, cfg.arena.length_m / 2
    x_lo, x_hi = -half_w + rule.wall_clearance_m, half_w - rule.wall_clearance_m
    y_lo, y_hi = -half_l + rule.wall_clearance_m, half_l - rule.wall_clearance_m
    placed: list[tuple[float, float]] = []
    for _ in targets.layout:
        candidates = []
        for _attempt in range(rule.max_attempts):
            x = x_lo + arena.uniform() * (x_hi - x_lo)
            y = y_lo + arena.uniform() * (y_hi - y_lo)
            gap = min((x - ox) * (x - ox) + (y - oy) * (y - oy) for ox, oy in [start, *placed])
            candidates.append((gap, x, y))
            if gap >= rule.min_spacing_m**2:
                break
        gap, x, y = max(candidates, key=lambda c: c[0])  # max keeps the first of equals
        placed.append((x, y))
    return placed
