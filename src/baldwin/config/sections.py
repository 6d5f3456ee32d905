"""The sections every scenario shares, with the bounds of the kernels' fixed-size records: the base
`Section` (strict, finite, frozen), the numeric kinds, the schedule (`TimeConfig`), physics, arena,
sensor, battery and motion. `baldwin.config` builds the two worlds' configs from them."""

from __future__ import annotations

import bisect
import functools
import itertools
import math
from typing import Annotated, Any, ClassVar, Literal

from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, StrictBool, StringConstraints, model_serializer,
                      model_validator)

from baldwin.errors import brief
from baldwin.config.ranges import number

# Capacities of the kernels' fixed-size records (sim/scenario_a.py, learn/model_a.py).
MAX_PHASES = 64
MAX_ENVS = 8
MAX_PACKS = 32
MAX_BOTS = 32
MAX_ACTION_TICKS = 256
COLOURS = ("YELLOW", "RED", "GREEN")

MAX_LIFETIME_TICKS = 1_000_000
"""Longest lifetime (23 x the thesis's 43,200 ticks): bounds a lifetime's time and a trace's memory."""
MAX_METRES = 1000.0
MAX_UNITS = 1e9
"""Largest energy (battery capacity, costs, gains), units."""


Positive = number(0, MAX_UNITS, low_open=True)
NonNegative = number(0, MAX_UNITS)
PositiveInt = number(1, MAX_LIFETIME_TICKS, integer=True)
Metres = number(0, MAX_METRES, low_open=True)
"""A length, metres."""
Coordinate = number(-MAX_METRES, MAX_METRES)
Speed = number(0, 1000, low_open=True)
"""cm/s."""
Name = Annotated[str, StringConstraints(min_length=1, max_length=64)]


class Section(BaseModel):
    # strict: no bool or string for a number, no float for an integer, in any field (also one without
    # a `number` range); no NaN or infinity in any float field
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    LEFT_OUT: ClassVar[dict[str, Any]] = {}
    """Keys serialised only when they differ from the value given here: a key added after runs were
    stored leaves their stored config (and its hash) as it was while it keeps that value."""

    @model_serializer(mode="wrap")
    def _without_left_out(self, handler) -> dict:
        data = handler(self)
        return {k: v for k, v in data.items() if not (k in self.LEFT_OUT and v == self.LEFT_OUT[k])}


def _check_phase_ticks(value):
    """One phase length for all phases, or one per phase; each an integer number of ticks."""
    if isinstance(value, list):
        if not 1 <= len(value) <= MAX_PHASES:
            raise ValueError(f"time.phase_ticks: a list of phase lengths must have 1 to {MAX_PHASES} entries")
        for i, ticks in enumerate(value):
            try:
                _check_tick_count(ticks)
            except ValueError as err:
                raise ValueError(f"time.phase_ticks[{i}] = {brief(repr(ticks))}: {err}") from None
        return value
    return _check_tick_count(value)


def _check_tick_count(value):
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_LIFETIME_TICKS:
        raise ValueError(f"must be an integer in [1, {MAX_LIFETIME_TICKS}]")
    return value


@functools.lru_cache(maxsize=256)
def _starts(declared: tuple[int, ...]) -> tuple[int, ...]:
    """The first tick of each phase of these lengths (remembered: the reference asks every tick)."""
    return tuple(itertools.accumulate(declared[:-1], initial=0))


class TimeConfig(Section):
    """`[time]`: the clock, the lifetime and the non-stationary schedule."""

    ticks_per_second: number(1, 100, integer=True)
    """Simulation ticks per simulated second."""
    lifetime_ticks: PositiveInt
    """Length of one lifetime in ticks (MAX_STEPS)."""
    phase_ticks: Annotated[int | list[int], BeforeValidator(_check_phase_ticks)]
    """Length of the phases, ticks: one integer (every phase this long; `phases` has
    ceil(lifetime_ticks / phase_ticks) entries and the last one ends with the lifetime), or a list of
    one length per phase, summing to lifetime_ticks exactly."""
    phases: list[Name] = Field(min_length=1, max_length=MAX_PHASES)
    """Environment name of each phase, in order."""

    @property
    def tick_s(self) -> float:
        return 1.0 / self.ticks_per_second

    @property
    def declared_phase_ticks(self) -> tuple[int, ...]:
        """`phase_ticks` as one length per phase (the last may reach past the lifetime)."""
        if isinstance(self.phase_ticks, int):
            return (self.phase_ticks,) * len(self.phases)
        return tuple(self.phase_ticks)

    @property
    def phase_starts(self) -> tuple[int, ...]:
        """First tick of each phase."""
        return _starts(self.declared_phase_ticks)

    @property
    def phase_lengths(self) -> tuple[int, ...]:
        """Ticks of each phase inside the lifetime (with one `phase_ticks`, the last may be shorter)."""
        ends = self.phase_starts[1:] + (self.lifetime_ticks,)
        return tuple(max(0, min(end, self.lifetime_ticks) - start) for start, end in zip(self.phase_starts, ends))

    def phase_at(self, tick: int) -> int:
        """The phase that tick `tick` belongs to (the last one for ticks at or after its start)."""
        return max(0, bisect.bisect_right(self.phase_starts, tick) - 1)

    @model_validator(mode="after")
    def _phases_cover_lifetime(self) -> TimeConfig:
        if isinstance(self.phase_ticks, int):
            needed = math.ceil(self.lifetime_ticks / self.phase_ticks)
            if len(self.phases) != needed:
                raise ValueError(
                    f"time.phases has {len(self.phases)} entries but lifetime_ticks / phase_ticks "
                    f"needs {needed}"
                )
            return self
        if len(self.phase_ticks) != len(self.phases):
            raise ValueError(f"time.phase_ticks has {len(self.phase_ticks)} lengths but time.phases has "
                             f"{len(self.phases)} entries: give one length per phase")
        if sum(self.phase_ticks) != self.lifetime_ticks:
            raise ValueError(f"time.phase_ticks sums to {sum(self.phase_ticks)} ticks but time.lifetime_ticks is "
                             f"{self.lifetime_ticks}: the phases must cover the lifetime exactly")
        return self


class PhysicsConfig(Section):
    substeps_per_tick: number(1, 1000, integer=True)
    """Physics-engine iterations per tick (ARGoS dynamics2d: 10)."""
    wheel_base_m: number(0.01, 10)
    """Distance between the wheels, metres."""
    body_radius_m: number(0.01, 10)
    """Robot body radius, metres."""


class ArenaConfig(Section):
    width_m: number(0.1, MAX_METRES)
    """Arena extent along x, metres (origin at the centre)."""
    length_m: number(0.1, MAX_METRES)
    """Arena extent along y, metres."""


class SensorConfig(Section):
    range_m: number(0.01, MAX_METRES)
    """Range-and-bearing reception range, metres (strictly-less-than test)."""
    cone_half_angle_deg: number(0, 90, low_open=True, high_open=True)
    """Half-angle of the forward field of view, degrees."""


class SensorAConfig(SensorConfig):
    recharging_packs_in_distance: StrictBool
    """Whether the distance input s2 (3.1) also sees a recharging pack of the current environment
    (it stands where it was; only its availability, hasBattery, waits for the reactivation). WAIT's
    early end and CAPTURE's target always need an available pack (Alg. 1 l.11, l.17)."""


class BatteryConfig(Section):
    capacity_units: Positive
    """Battery capacity MAX_BATTERY, energy units."""
    initial_fraction: number(0, 1, low_open=True)
    """Battery at birth as a fraction of capacity."""


class MotionConfig(Section):
    search_wheel_speed_cm_s: Speed
    """Wheel speed while rotating in SEARCH (left backwards, right forwards), cm/s."""
    forward_speed_cm_s: Speed
    """Forward wheel speed during CAPTURE, cm/s."""
    steering_gain_cm_s_per_rad: number(0, 1000)
    """Differential wheel-speed term per radian of target bearing during CAPTURE, cm/s/rad."""


ActionTicks = number(1, MAX_ACTION_TICKS, integer=True)


# --- optional world features (the thesis's future work, 5): each section absent = off -----------

class NoiseConfig(Section):
    """Sensor noise (docs/scenarios.md): every reading of a tick is perturbed, or lost."""

    distance_sd_m: number(0, MAX_METRES) = 0.0
    """Standard deviation of the Gaussian error added to a perceived distance, metres (the result is
    clamped to [0, sensor.range_m])."""
    bearing_sd_deg: number(0, 180) = 0.0
    """Standard deviation of the Gaussian error added to a perceived bearing, degrees."""
    dropout_probability: number(0, 1) = 0.0
    """Probability that a tick's whole detection is lost (nothing seen that tick)."""

    @property
    def on(self) -> bool:
        return self.distance_sd_m > 0 or self.bearing_sd_deg > 0 or self.dropout_probability > 0


class FaultConfig(Section):
    """An actuator fault (docs/scenarios.md): one wheel loses a fraction of its commanded speed."""

    wheel: Literal["left", "right"] = "left"
    """The faulty wheel."""
    speed_loss_fraction: number(0, 1) = 0.0
    """Fraction of the commanded speed the faulty wheel loses while the fault lasts (1: it stops)."""
    start_tick: number(0, MAX_LIFETIME_TICKS, integer=True) = 0
    """First tick of the fault (with start_spread_ticks: its earliest tick), ticks."""
    start_spread_ticks: number(0, MAX_LIFETIME_TICKS, integer=True) = 0
    """The first tick is uniform in [start_tick, start_tick + start_spread_ticks], per simulation seed."""
    duration_ticks: number(1, MAX_LIFETIME_TICKS, integer=True) | None = None
    """Ticks until the wheel recovers; absent: it never does."""
    envs: Annotated[list[Name], Field(min_length=1, max_length=MAX_ENVS)] | None = None
    """The environments during whose phases the wheel is faulty (inside the tick window above, which
    by default is the whole lifetime); absent: every phase."""

    @property
    def on(self) -> bool:
        return self.speed_loss_fraction > 0

    LEFT_OUT: ClassVar[dict[str, Any]] = {"envs": None}


class WanderConfig(Section):
    """Moving targets (docs/scenarios.md): every target walks at a constant speed with a random turn."""

    speed_cm_s: number(0, 1000) = 0.0
    """Walking speed of every target, cm/s."""
    turn_deg_s: number(0, 3600) = 0.0
    """Largest turn rate: each tick a target's heading changes by a uniform amount in
    +-turn_deg_s / ticks_per_second, degrees per second."""
    wall_margin_m: number(0, MAX_METRES) = 0.1
    """Targets keep this clearance from every wall (they bounce off it), metres."""

    @property
    def on(self) -> bool:
        return self.speed_cm_s > 0


MAX_DISCS = 16
MAX_WALLS = 32


class DiscObstacle(Section):
    """A solid disc; with a speed, a moving one that walks as a wandering target does (docs/scenarios.md)."""

    x_m: Coordinate
    """Centre of the disc along x (a moving disc's at the world's creation), metres."""
    y_m: Coordinate
    """Centre of the disc along y (a moving disc's at the world's creation), metres."""
    radius_m: Metres
    """Radius of the disc, metres."""
    speed_cm_s: number(0, 1000) = 0.0
    """Walking speed of the disc, cm/s; 0: static. Its step per tick must be shorter than its radius."""
    turn_deg_s: number(0, 3600) = 0.0
    """Largest turn rate of a moving disc: each tick its heading changes by a uniform amount in
    +-turn_deg_s / ticks_per_second, degrees per second."""

    @property
    def moving(self) -> bool:
        return self.speed_cm_s > 0

    LEFT_OUT: ClassVar[dict[str, Any]] = {"speed_cm_s": 0, "turn_deg_s": 0}  # a static disc


class WallObstacle(Section):
    """A wall segment from (x0_m, y0_m) to (x1_m, y1_m), metres, of no thickness."""

    x0_m: Coordinate
    """x of the wall's first end, metres."""
    y0_m: Coordinate
    """y of the wall's first end, metres."""
    x1_m: Coordinate
    """x of the wall's second end, metres."""
    y1_m: Coordinate
    """y of the wall's second end, metres."""


MAX_MAZE_CELLS = 16
"""Most maze cells along each side of the arena."""
MAX_MAZE_WALLS = (MAX_MAZE_CELLS - 1) ** 2
"""Interior walls a perfect maze of MAX_MAZE_CELLS x MAX_MAZE_CELLS cells keeps."""
MAZE_PASSAGE_BODY_RADII = 3.0
"""A maze cell's sides must be at least this many body radii: the body's diameter plus one radius of
play, so that a robot can turn a corner (docs/assumptions.md [maze-passage])."""
MOVING_DISC_CLEARANCE_BODY_RADII = 2.0
"""A moving disc's edge keeps this many body radii (the body's diameter) from every arena wall, so that
it never pins the robot against one (docs/assumptions.md [moving-disc-clearance])."""


class MazeConfig(Section):
    """A procedural maze (docs/scenarios.md): a grid of cells over the whole arena, a perfect maze
    carved per simulation seed, its remaining cell sides walls."""

    cells_x: number(1, MAX_MAZE_CELLS, integer=True)
    """Cells along x (the arena's width); each cell is arena.width_m / cells_x wide, metres."""
    cells_y: number(1, MAX_MAZE_CELLS, integer=True)
    """Cells along y (the arena's length); each cell is arena.length_m / cells_y long, metres."""
    extra_openings_fraction: number(0, 1) = 0.0
    """Fraction of the walls the perfect maze keeps that are removed as well, drawn per seed (the count
    rounded to the nearest integer); each removal opens a loop. 0: a perfect maze (one path between
    any two cells), 1: no interior wall."""

    def cell_size_m(self, width_m: float, length_m: float) -> tuple[float, float]:
        """(width, length) of one cell, metres."""
        return width_m / self.cells_x, length_m / self.cells_y


class ObstaclesConfig(Section):
    """Obstacles, static or moving discs, walls, and a procedural maze (docs/scenarios.md): they stop
    the learner and may hide targets."""

    discs: list[DiscObstacle] = Field(default=[], max_length=MAX_DISCS)
    walls: list[WallObstacle] = Field(default=[], max_length=MAX_WALLS)
    maze: MazeConfig | None = None
    """A maze generated per simulation seed, its walls added to `walls`; absent: none."""
    occlude_sensor: StrictBool = True
    """Whether an obstacle between the robot and a target hides the target."""

    @property
    def on(self) -> bool:
        return bool(self.discs or self.walls) or self.maze is not None

    @property
    def moving(self) -> bool:
        """Whether a disc moves."""
        return any(d.moving for d in self.discs)

    LEFT_OUT: ClassVar[dict[str, Any]] = {"maze": None}


MAX_ROBOTS = 8


class RobotsConfig(Section):
    """Several learners in one arena (docs/scenarios.md): the evaluated learner shares the targets
    with companions and bumps into them."""

    count: number(1, MAX_ROBOTS, integer=True) = 1
    """Learners in the arena, the evaluated one included."""
    companions: Literal["clones", "population"] = "clones"
    """Who the other learners are in training: clones of the evaluated genome, or members of its
    generation drawn at random (the test protocol always uses clones)."""

    @property
    def on(self) -> bool:
        return self.count > 1


OPTION_SECTIONS = ("noise", "fault", "wander", "obstacles", "robots")
"""The optional sections of a scenario; absent (None) they are off and not serialised."""


class OptionalFeatures(Section):
    """The optional sections every scenario may have (the base of a scenario's config)."""

    noise: NoiseConfig | None = None
    fault: FaultConfig | None = None
    wander: WanderConfig | None = None
    obstacles: ObstaclesConfig | None = None
    robots: RobotsConfig | None = None

    LEFT_OUT: ClassVar[dict[str, Any]] = {name: None for name in OPTION_SECTIONS}  # an absent option

    @property
    def present_options(self) -> list[str]:
        """The optional sections this scenario has, in OPTION_SECTIONS order."""
        return [name for name in OPTION_SECTIONS if getattr(self, name) is not None]


MAX_PLACEMENT_ATTEMPTS = 100_000
HEX_PACKING = math.pi / (2 * math.sqrt(3))
"""Density of the densest packing of equal discs in the plane (about 0.9069)."""


class RandomPositions(Section):
    """`[packs.random_positions]` / `[bots.random_positions]`: each seed draws every target's
    position afresh, uniform in the arena, instead of jittering the layout (docs/scenarios.md)."""

    min_spacing_m: number(0, MAX_METRES)
    """Least centre distance between two targets, and between a target and the start position, metres."""
    wall_clearance_m: number(0, MAX_METRES)
    """Least distance between a target's centre and every wall, metres."""
    max_attempts: number(1, MAX_PLACEMENT_ATTEMPTS, integer=True)
    """Candidate positions drawn per target before the best-spaced one is kept (docs/assumptions.md [layout-random])."""

    def check_feasible(self, width_m: float, length_m: float, n_targets: int, what: str) -> None:
        """Refuse a spacing that no placement can meet: n discs of diameter min_spacing_m centred in the
        clearance box would exceed the densest packing of discs (Thue / Fejes Toth)."""
        w, l = width_m - 2 * self.wall_clearance_m, length_m - 2 * self.wall_clearance_m
        if w <= 0 or l <= 0:
            raise ValueError(f"{what}.wall_clearance_m = {self.wall_clearance_m} leaves no room in the "
                             f"{width_m} x {length_m} m arena")
        s = self.min_spacing_m
        if n_targets * math.pi * s * s / 4 > HEX_PACKING * (w + s) * (l + s):
            raise ValueError(f"{what}.min_spacing_m = {s}: {n_targets} targets cannot keep "
                             f"{s} m apart in the {w:g} x {l:g} m free area; choose a smaller spacing or clearance")


class Targets(Section):
    """The base of `packs` and `bots`: targets placed by a layout, jittered, or drawn afresh per seed."""

    random_positions: RandomPositions | None = None
    """When set, each seed draws every target's position afresh (each keeps its environments or its
    colour) instead of jittering `layout`; unset: the layout, jittered."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {"random_positions": None}
