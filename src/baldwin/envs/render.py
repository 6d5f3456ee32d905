"""`render_mode="rgb_array"`: one uint8 (H, W, 3) frame of the arena, drawn with numpy alone.

Walls, targets (A: the current environment's battery packs, green when active and pale while they
recharge; B: the ColorBots in their colours, pale while their LEDs are off), the obstacles of
[obstacles] (the world's walls, the config's and its maze's, and the discs where they stand), the
sensor cone of the range-and-bearing sensor (±cone half-angle, range) and the robot with a heading
mark. About a
millisecond a frame at the default 240 pixels on the arena's longer side.
"""

from __future__ import annotations

import math

import numpy as np

from baldwin.sim.registry import world

PIXELS = 240
MARGIN_PX = 6
BACKGROUND, WALL, CONE, ROBOT, HEADING = (250, 250, 245), (60, 60, 60), (120, 170, 230), (30, 80, 200), (255, 255, 255)
TARGET_RGB = {"pack": (40, 160, 60), "YELLOW": (230, 184, 0), "RED": (214, 39, 40), "GREEN": (44, 160, 44)}
PALE = 0.25  # an inactive target: this share of its colour over the background
OBSTACLE = (150, 150, 150)
WALL_HALF_WIDTH_PX = 1.5


class ArenaPainter:
    """Frames of one scenario's arena; the pixel grid and the walls are computed once."""

    def __init__(self, cfg, pixels: int = PIXELS):
        self.cfg = cfg
        width, length = cfg.arena.width_m, cfg.arena.length_m
        self.px_per_m = (pixels - 2 * MARGIN_PX) / max(width, length)
        self.shape = (int(round(length * self.px_per_m)) + 2 * MARGIN_PX, int(round(width * self.px_per_m)) + 2 * MARGIN_PX)
        rows, cols = np.mgrid[0 : self.shape[0], 0 : self.shape[1]]
        self.x = (cols + 0.5 - self.shape[1] / 2) / self.px_per_m  # metres; y grows upwards
        self.y = (self.shape[0] / 2 - rows - 0.5) / self.px_per_m
        self.base = np.empty((*self.shape, 3), dtype=np.uint8)
        self.base[:] = WALL
        self.inside = (np.abs(self.x) <= width / 2) & (np.abs(self.y) <= length / 2)
        self.base[self.inside] = BACKGROUND
        self.target_radius_m = world(cfg).drawn_target_radius_m(cfg)
        self.cone_cos = math.cos(math.radians(cfg.sensor.cone_half_angle_deg))

    def _box(self, x: float, y: float, radius: float) -> tuple[slice, slice]:
        """The pixel rows and columns of a square around (x, y) in metres."""
        r = int(math.ceil(radius * self.px_per_m)) + 1
        col = int((x * self.px_per_m) + self.shape[1] / 2)
        row = int(self.shape[0] / 2 - y * self.px_per_m)
        return slice(max(row - r, 0), max(row + r + 1, 0)), slice(max(col - r, 0), max(col + r + 1, 0))

    def _disc(self, frame, x, y, radius, rgb, share=1.0):
        rows, cols = self._box(x, y, radius)
        inside = (self.x[rows, cols] - x) ** 2 + (self.y[rows, cols] - y) ** 2 <= radius**2
        patch = frame[rows, cols]
        patch[inside] = (share * np.asarray(rgb) + (1 - share) * patch[inside]).astype(np.uint8)

    def _segment(self, frame, x0, y0, x1, y1):
        half = WALL_HALF_WIDTH_PX / self.px_per_m
        rows, cols = self._box((x0 + x1) / 2, (y0 + y1) / 2, math.hypot(x1 - x0, y1 - y0) / 2 + half)
        px, py = self.x[rows, cols] - x0, self.y[rows, cols] - y0
        ex, ey = x1 - x0, y1 - y0
        t = np.clip((px * ex + py * ey) / max(ex * ex + ey * ey, 1e-12), 0.0, 1.0)
        frame[rows, cols][(px - t * ex) ** 2 + (py - t * ey) ** 2 <= half * half] = WALL

    def frame(self, x: float, y: float, heading: float, targets, walls=(), discs=()) -> np.ndarray:
        """`targets`: (x, y, kind, active) with kind "pack" or a colour name; `walls`: (x0, y0, x1, y1)
        segments; `discs`: (x, y, radius) obstacles, metres."""
        frame = self.base.copy()
        for cx, cy, radius in discs:
            self._disc(frame, cx, cy, radius, OBSTACLE)
        for wall in walls:
            self._segment(frame, *wall)
        reach = self.cfg.sensor.range_m
        rows, cols = self._box(x, y, reach)
        dx, dy = self.x[rows, cols] - x, self.y[rows, cols] - y
        d = np.sqrt(dx * dx + dy * dy)
        cone = self.inside[rows, cols] & (d < reach) & (dx * math.cos(heading) + dy * math.sin(heading) >= d * self.cone_cos)
        patch = frame[rows, cols]
        patch[cone] = (0.35 * np.asarray(CONE) + 0.65 * patch[cone]).astype(np.uint8)
        for tx, ty, kind, active in targets:
            self._disc(frame, tx, ty, self.target_radius_m, TARGET_RGB[kind], 1.0 if active else PALE)
        body = self.cfg.physics.body_radius_m
        self._disc(frame, x, y, body, ROBOT)
        self._disc(frame, x + 0.6 * body * math.cos(heading), y + 0.6 * body * math.sin(heading), 0.3 * body, HEADING)
        return frame


def targets_a(cfg, w) -> list[tuple]:
    """The packs of the robot's current environment (Scenario A)."""
    members = [i for i, k in enumerate(cfg.packs.layout) if cfg.env_names[int(w["env"])] in k.envs]
    return [(float(w["pack_x"][k]), float(w["pack_y"][k]), "pack", bool(w["pack_active"][k])) for k in members]


def targets_b(cfg, w) -> list[tuple]:
    """Every ColorBot (Scenario B)."""
    return [(float(w["bot_x"][k]), float(w["bot_y"][k]), bot.colour, bool(w["bot_active"][k]))
            for k, bot in enumerate(cfg.bots.layout)]


class ArenaRendering:
    """The rendering part of both environments: `render_mode`, `metadata` and `render()`; a subclass
    names its targets (`targets_a` / `targets_b`) and keeps `cfg` and `_worlds`."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}
    frame_targets = None  # (cfg, world record) -> [(x, y, kind, active)]

    def _set_render_mode(self, render_mode) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r:.60}")
        self.render_mode = render_mode
        self._painter: ArenaPainter | None = None

    def render(self):
        """An RGB frame (uint8, H x W x 3) of the arena when `render_mode="rgb_array"`, else None."""
        if self.render_mode != "rgb_array":
            return None
        if self._worlds is None:
            raise RuntimeError("call reset() before render()")
        self._painter = self._painter or ArenaPainter(self.cfg)
        w = self._worlds[0]
        return self._painter.frame(float(w["x"]), float(w["y"]), float(w["heading"]), self.frame_targets(self.cfg, w),
                                   *obstacles(self.cfg, w))


def obstacles(cfg, w) -> tuple[list[tuple], list[tuple]]:
    """The walls (x0, y0, x1, y1) and discs (x, y, radius) of a world record, metres."""
    o = cfg.obstacles
    if o is None or not o.on:
        return [], []
    walls = [tuple(float(w[f"wall_{c}"][k]) for c in ("x0", "y0", "x1", "y1")) for k in range(int(w["n_walls"]))]
    return walls, [(float(w["disc_x"][i]), float(w["disc_y"][i]), d.radius_m) for i, d in enumerate(o.discs)]


