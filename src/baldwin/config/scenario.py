"""Typed, validated scenario configs: TOML in, one record per concern, clear one-line errors out.

A scenario is named by a built-in id (`a`, `b`) or by a path to a TOML file. A user's TOML may hold
a whole scenario, or `extends = "a"` plus only the keys it changes (deep-merged onto the built-in).
Every field carries its unit in its name; derived values are properties, never stored defaults.

Every number is checked where it enters: finite, of the right kind (an integer where the kernels
count, never a bool or a string) and inside a stated range, and sizes (lifetime, phases, targets)
are bounded, so a lifetime's memory and time are known before it starts.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import sys
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

from pydantic import BaseModel, Field, ValidationError, model_validator

from baldwin.errors import BaldwinError, ConfigError, brief
from baldwin.store.files import read_bounded
from baldwin.config.ranges import number
from baldwin.config.evolution import EvolutionConfig, GeneRange  # noqa: F401 - re-exported
from baldwin.config.sections import (  # noqa: F401 - re-exported: baldwin.config is where users look
    MAX_PHASES, MAX_ENVS, MAX_PACKS, MAX_BOTS, MAX_ACTION_TICKS, COLOURS,
    MAX_LIFETIME_TICKS, MAX_METRES, MAX_UNITS, Positive, NonNegative, PositiveInt,
    Metres, Coordinate, Speed, Name, Section,
    TimeConfig, PhysicsConfig, ArenaConfig, SensorConfig, SensorAConfig,
    BatteryConfig, MotionConfig, ActionTicks, NoiseConfig, FaultConfig, WanderConfig, RobotsConfig, OptionalFeatures,
    RandomPositions, Targets, MazeConfig, MAZE_PASSAGE_BODY_RADII, MOVING_DISC_CLEARANCE_BODY_RADII,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

BUILTIN_SCENARIOS = ("a", "b")
"""The world kinds: the built-in scenarios a user TOML can extend (`extends = "a"`)."""

class ScenarioAActions(Section):
    search_ticks: ActionTicks
    """Duration of SEARCH, ticks."""
    search_cost_per_tick: NonNegative
    """Energy of one SEARCH tick, units."""
    wait_max_ticks: ActionTicks
    """Longest WAIT, ticks."""
    wait_cost_per_tick: NonNegative
    """Energy of one WAIT tick, units."""
    capture_penalty_units: NonNegative
    """Energy lost by a CAPTURE with no battery in view, units."""
    capture_timeout_ticks: ActionTicks
    """Longest CAPTURE approach, ticks."""
    wait_ends_on: Literal["cone", "range"] = "cone"
    """What ends a WAIT early (Alg. 1 l.17, CHECKTIMEOUTORBATTERYSPOTTED): an available pack in the
    forward cone ('cone', hasBattery of READSENSORS) or anywhere within the sensor's range ('range',
    the range-and-bearing receiver hears all around)."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {"wait_ends_on": "cone"}


class EnvironmentA(Section):
    """One environment of Scenario A: a phase names it (time.phases); its packs are those of
    packs.layout whose `env` names it. `extends = "OTHER"` in its TOML section takes every key it does
    not set from environment OTHER."""

    movement_cost_per_m: NonNegative
    """Energy per metre driven during CAPTURE, units/m."""
    reactivation_ticks: PositiveInt
    """Ticks a captured pack stays inactive."""


class PackPlacement(Section):
    env: Name | Annotated[list[Name], Field(min_length=1, max_length=MAX_ENVS)]
    """Environment in which this pack is active, or a list of them."""
    x_m: Coordinate
    """Position of the pack along x, metres from the arena's centre."""
    y_m: Coordinate
    """Position of the pack along y, metres from the arena's centre."""

    @property
    def envs(self) -> tuple[str, ...]:
        """The environments in which this pack is active."""
        return (self.env,) if isinstance(self.env, str) else tuple(self.env)


class PacksConfig(Targets):
    capture_radius_m: Metres
    """Centre-to-centre distance at which a CAPTURE takes the pack, metres."""
    capture_gain_units: NonNegative
    """Battery restored by one capture (clamped at capacity), units."""
    position_jitter_m: number(0, MAX_METRES)
    """Per-seed uniform offset of each pack position, per axis, metres."""
    layout: list[PackPlacement] = Field(min_length=1, max_length=MAX_PACKS)


class StartConfig(Section):
    wall_margin_m: number(0, MAX_METRES)
    """Clearance between the start position and every wall, metres."""


class RewardConfig(Section):
    energy_scale_units: Positive
    """The critic's reward is the battery change over an action divided by this, units."""
    action_duration: Literal["ticks_run", "step_counter"] = "ticks_run"
    """Delta t of eq. 1.4: 'ticks_run' is the ticks the action ran / ticks_per_second (a one-tick
    action lasts 0.5 s); 'step_counter' is (stepCounter - start_step) / TICKS_PER_SEC as Alg. 1 l.22
    and Alg. 2 l.25 compute it within the control step that ends the action: one tick less (0 s
    for an action that ends in the tick it was chosen)."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {"action_duration": "ticks_run"}


class RewardAConfig(RewardConfig):
    signal: Literal["change", "level", "level_duration"] = "change"
    """What REGISTERREWARDANDUPDATEAGENT(duration, batteryLevel) of Alg. 1 l.23 rewards: the battery
    change over the action / energy_scale_units ('change'), the battery level / capacity at the
    action's end ('level'), or that level times the action's duration in seconds ('level_duration')."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {**RewardConfig.LEFT_OUT, "signal": "change"}



def _distance_to_segment(x: float, y: float, wall) -> float:
    """Distance from (x, y) to a wall segment of the config, m."""
    ex, ey = wall.x1_m - wall.x0_m, wall.y1_m - wall.y0_m
    length2 = ex * ex + ey * ey
    t = 0.0 if length2 == 0.0 else min(max(((x - wall.x0_m) * ex + (y - wall.y0_m) * ey) / length2, 0.0), 1.0)
    return math.hypot(x - wall.x0_m - t * ex, y - wall.y0_m - t * ey)

class ScenarioBase(OptionalFeatures):
    """The sections both scenarios have; each adds its actions, environments and targets."""

    time: TimeConfig
    physics: PhysicsConfig
    arena: ArenaConfig
    sensor: SensorConfig
    battery: BatteryConfig
    motion: MotionConfig
    evolution: EvolutionConfig = EvolutionConfig()
    """How learners of this scenario are evolved (the thesis's GA by default)."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {**OptionalFeatures.LEFT_OUT, "evolution": {}}  # evolution at every default

    @model_validator(mode="before")
    @classmethod
    def _resolve_env_extends(cls, data: Any) -> Any:
        """`[envs.NAME] extends = "OTHER"`: the keys NAME does not set come from OTHER (chains allowed)."""
        envs = data.get("envs") if isinstance(data, dict) else None
        if not isinstance(envs, dict) or not any(isinstance(t, dict) and "extends" in t for t in envs.values()):
            return data
        resolved: dict[str, Any] = {}

        def resolve(name: str, chain: tuple[str, ...]) -> Any:
            table = envs[name]
            if name in resolved or not isinstance(table, dict) or "extends" not in table:
                return resolved.setdefault(name, table)
            base = table["extends"]
            if not isinstance(base, str) or base not in envs:
                raise ValueError(f"envs.{name}.extends = {brief(repr(base))}: unknown environment "
                                 f"(known: {', '.join(envs)})")
            if base in chain:
                raise ValueError(f"envs.{name}.extends: environments extend each other in a cycle "
                                 f"({' -> '.join(chain + (base,))})")
            parent = resolve(base, chain + (base,))
            own = {k: v for k, v in table.items() if k != "extends"}
            resolved[name] = {**parent, **own} if isinstance(parent, dict) else own
            return resolved[name]

        for name in envs:
            resolve(name, (name,))
        return {**data, "envs": resolved}

    def _check_phases(self, envs: dict) -> None:
        for i, name in enumerate(self.time.phases):
            if name not in envs:
                raise ValueError(f"time.phases[{i}]: unknown environment {name!r} (known: {', '.join(envs)})")

    def _check_options(self, envs: dict) -> None:
        """A faulty phase names a known environment; a maze's passages are wide enough for the body."""
        if self.fault is not None and self.fault.envs is not None:
            for i, name in enumerate(self.fault.envs):
                if name not in envs:
                    raise ValueError(f"fault.envs[{i}]: unknown environment {name!r} (known: {', '.join(envs)})")
        maze = self.obstacles.maze if self.obstacles is not None else None
        if maze is not None:
            cell_w, cell_l = maze.cell_size_m(self.arena.width_m, self.arena.length_m)
            least = MAZE_PASSAGE_BODY_RADII * self.physics.body_radius_m
            if min(cell_w, cell_l) < least:
                raise ValueError(f"obstacles.maze: cells of {cell_w:g} x {cell_l:g} m are too narrow for the robot: "
                                 f"each side must be at least {MAZE_PASSAGE_BODY_RADII:g} body radii ({least:g} m); "
                                 f"use fewer cells")
        if self.obstacles is not None:
            self._check_moving_discs(self.obstacles.discs)

    def _check_moving_discs(self, discs: list) -> None:
        """A moving disc starts its reach (its radius and a body diameter) clear of the arena walls, the
        config's walls and every other disc, fits with that reach in a maze cell, and steps less than
        its radius a tick (so that it cannot jump across a wall or past a body)."""
        clearance = MOVING_DISC_CLEARANCE_BODY_RADII * self.physics.body_radius_m
        o = self.obstacles
        for i, d in enumerate(discs):
            if not d.moving:
                continue
            what = (f"obstacles.discs[{i}]: a moving disc keeps its radius plus "
                    f"{MOVING_DISC_CLEARANCE_BODY_RADII:g} body radii")
            reach = d.radius_m + clearance
            x_max, y_max = self.arena.width_m / 2 - reach, self.arena.length_m / 2 - reach
            if x_max < 0 or y_max < 0 or abs(d.x_m) > x_max or abs(d.y_m) > y_max:
                raise ValueError(f"{what} ({reach:g} m) inside every wall of the {self.arena.width_m:g} x "
                                 f"{self.arena.length_m:g} m arena: it must start there")
            for j, wall in enumerate(o.walls):
                if _distance_to_segment(d.x_m, d.y_m, wall) < reach:
                    raise ValueError(f"{what} ({reach:g} m) from every wall: it starts nearer obstacles.walls[{j}]")
            for j, other in enumerate(discs):
                if j != i and math.hypot(d.x_m - other.x_m, d.y_m - other.y_m) < reach + other.radius_m:
                    raise ValueError(f"{what} from every other disc's edge: it starts nearer obstacles.discs[{j}]")
            if o.maze is not None and min(o.maze.cell_size_m(self.arena.width_m, self.arena.length_m)) < 2 * reach:
                raise ValueError(f"{what} from every maze wall: maze cells must be at least {2 * reach:g} m a side")
            step_m = d.speed_cm_s / 100.0 / self.time.ticks_per_second
            if step_m >= d.radius_m:
                raise ValueError(f"obstacles.discs[{i}].speed_cm_s = {d.speed_cm_s:g}: a step of {step_m:g} m a tick "
                                 f"is not shorter than the disc's radius ({d.radius_m:g} m)")

    def _check_inside_arena(self, placements: list, what: str) -> None:
        half_w, half_l = self.arena.width_m / 2, self.arena.length_m / 2
        for i, spot in enumerate(placements):
            if abs(spot.x_m) > half_w or abs(spot.y_m) > half_l:
                raise ValueError(f"{what}[{i}] lies outside the {self.arena.width_m} x {self.arena.length_m} m arena")

    def _check_random_positions(self, targets, what: str) -> None:
        if targets.random_positions is not None:
            targets.random_positions.check_feasible(self.arena.width_m, self.arena.length_m, len(targets.layout), what)

    @model_validator(mode="after")
    def _lengths_fit_the_arena(self) -> ScenarioBase:
        """Lengths that are each in range but impossible together: a margin or an extent that leaves a
        moving thing no room in the arena (a wandering target would collapse onto one line)."""
        half = min(self.arena.width_m, self.arena.length_m) / 2
        sizes = f"arena.width_m = {self.arena.width_m}, arena.length_m = {self.arena.length_m}"
        if self.wander is not None and self.wander.wall_margin_m >= half:
            raise ValueError(f"wander.wall_margin_m = {self.wander.wall_margin_m} leaves the targets no room to "
                             f"wander ({sizes}): make it less than {half}")
        start = getattr(self.start, "wall_margin_m", None)
        if start is not None and start + self.physics.body_radius_m >= half:
            raise ValueError(f"start.wall_margin_m = {start} with physics.body_radius_m = {self.physics.body_radius_m} "
                             f"leaves no start position ({sizes}): their sum must be less than {half}")
        extent = getattr(self.start, "half_extent_m", None)
        if extent is not None and extent + self.physics.body_radius_m > half:
            raise ValueError(f"start.half_extent_m = {extent} with physics.body_radius_m = {self.physics.body_radius_m} "
                             f"reaches past the walls ({sizes}): their sum must be at most {half}")
        return self

    @model_validator(mode="after")
    def _robots_fit(self) -> ScenarioBase:
        if self.robots is not None and self.robots.on:
            body = 2 * self.physics.body_radius_m
            room = self.arena.width_m * self.arena.length_m / (4 * body * body)  # a quarter packing, generous
            if self.robots.count > room:
                raise ValueError(f"robots.count = {self.robots.count}: the {self.arena.width_m} x "
                                 f"{self.arena.length_m} m arena holds at most {int(room)} learners")
        return self

    def require_lone_learner(self, what: str) -> None:
        """Refuse `what` (something that shows or drives one learner) in an arena of several."""
        if self.robots is not None and self.robots.on:
            raise BaldwinError(f"{what} runs one lone learner, but this scenario has [robots] count = "
                               f"{self.robots.count}: use a scenario without [robots]")

    @property
    def env_names(self) -> list[str]:
        """Environments in first-appearance order; their index is the kernel's env id."""
        return list(dict.fromkeys(self.time.phases))


class FitnessAConfig(Section):
    energy_over: Literal["lived_ticks", "lifetime_ticks"] = "lived_ticks"
    """E_avg_norm of a failure (eq. 2.2): the mean battery / capacity over the ticks lived
    ('lived_ticks'), or over the whole lifetime, the ticks after the death reading 0 ('lifetime_ticks').
    A survivor's mean (eq. 2.1) is the same either way."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {"energy_over": "lived_ticks"}


class LearnerAConfig(Section):
    model: Literal["a", "a_bearing"] = "a"
    """The learner (learn/registry.py): 'a', the thesis's Model A (3.1); 'a_bearing', Model A with a
    fourth input, the bearing of the nearest available pack in view / the cone's half-angle (0 when
    none is; not in the thesis: the how-to's example, docs/howto/new-learner.md)."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {"model": "a"}


class ScenarioAConfig(ScenarioBase):
    scenario: Literal["a"]
    """The world kind: energy-survival foraging (2.1.1)."""
    sensor: SensorAConfig
    actions: ScenarioAActions
    envs: dict[Name, EnvironmentA] = Field(min_length=1, max_length=MAX_ENVS)
    packs: PacksConfig
    start: StartConfig
    reward: RewardAConfig
    fitness: FitnessAConfig = FitnessAConfig()
    learner: LearnerAConfig = LearnerAConfig()

    LEFT_OUT: ClassVar[dict[str, Any]] = {**ScenarioBase.LEFT_OUT, "fitness": {}, "learner": {}}  # at every default

    @model_validator(mode="after")
    def _consistent(self) -> ScenarioAConfig:
        if self.learner.model == "a_bearing":
            for section in ("noise", "robots"):
                if getattr(self, section) is not None:
                    raise ValueError(f"learner.model = 'a_bearing' reads the true bearing of a lone learner: it does "
                                     f"not combine with [{section}]")
        self._check_phases(self.envs)
        self._check_options(self.envs)
        self._check_inside_arena(self.packs.layout, "packs.layout")
        self._check_random_positions(self.packs, "packs.random_positions")
        for i, pack in enumerate(self.packs.layout):
            for name in pack.envs:
                if name not in self.envs:
                    raise ValueError(f"packs.layout[{i}].env: unknown environment {name!r} "
                                     f"(known: {', '.join(self.envs)})")
        return self


class ScenarioBActions(Section):
    search_cost_units: NonNegative
    """Energy of one SEARCH selection (whatever its length), units."""
    search_timeout_ticks: ActionTicks
    """Longest SEARCH rotation without the prioritised colour in view, ticks."""
    search_cost_per: Literal["selection", "tick"]
    """When SEARCH pays search_cost_units: once per selection (2.2.1) or on every tick it runs
    (APPLYSEARCHCOST inside Alg. 2's per-tick execution, l.11)."""
    search_ends: Literal["in_view", "after_turn"]
    """When SEARCH ends on the prioritised colour: 'in_view' on the first tick that starts with it in
    the cone, standing still (also at once when it is in view at the selection); 'after_turn' every
    tick turns and the SEARCH ends once a turn leaves it in the cone."""
    capture_rule: Literal["target", "nearest"]
    """Alg. 2 l.14 'detectedColor != targetColor': 'target' approaches the nearest ColorBot of the
    target colour in view and is penalised when none is; 'nearest' approaches the nearest ColorBot
    in view and is penalised when its colour is not the target."""
    capture_penalty_units: NonNegative
    """Energy lost by a CAPTURE whose check of Alg. 2 l.14 fails (APPLYPENALTYCOST), units."""
    capture_timeout_ticks: ActionTicks
    """Longest CAPTURE approach, ticks."""
    movement_cost_per_m: NonNegative
    """Energy per metre driven during CAPTURE, units/m."""


class EnvironmentB(Section):
    """One environment of Scenario B: a phase names it (time.phases). `extends = "OTHER"` in its TOML
    section takes every key it does not set from environment OTHER."""

    rewarded_colour: Literal["YELLOW", "RED", "GREEN"]
    """The colour whose capture is rewarded in this environment."""
    correct_units: number(-MAX_UNITS, MAX_UNITS) | None = None
    """Battery change of capturing the rewarded colour here, units (default: captures.correct_units)."""
    wrong_units: number(-MAX_UNITS, MAX_UNITS) | None = None
    """Battery change of capturing another colour here, units (default: captures.wrong_units)."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {"correct_units": None, "wrong_units": None}  # the global amounts


class CaptureRewardsB(Section):
    correct_units: number(-MAX_UNITS, MAX_UNITS)
    """Battery change of capturing the rewarded colour, units."""
    wrong_units: number(-MAX_UNITS, MAX_UNITS)
    """Battery change of capturing another colour, units."""


class BotPlacement(Section):
    colour: Literal["YELLOW", "RED", "GREEN"]
    """The colour of the ColorBot's LEDs."""
    x_m: Coordinate
    """Position of the ColorBot along x, metres from the arena's centre."""
    y_m: Coordinate
    """Position of the ColorBot along y, metres from the arena's centre."""


class BotsConfig(Targets):
    capture_radius_m: Metres
    """Centre-to-centre distance at which a CAPTURE takes the ColorBot, metres."""
    reactivation_ticks: PositiveInt
    """Ticks a captured ColorBot stays inactive (LEDs off; it stays in place as an obstacle)."""
    position_jitter_m: number(0, MAX_METRES)
    """Per-seed uniform offset of each ColorBot position, per axis, metres."""
    layout: list[BotPlacement] = Field(min_length=1, max_length=MAX_BOTS)


class StartRegionConfig(Section):
    half_extent_m: Metres
    """The start position is uniform in the centred square of this half-side, metres."""


class ScenarioBReward(RewardConfig):
    mode: Literal["outcome", "battery"]
    """CALCULATEREWARD of Alg. 2 l.26: 'outcome' sums the decision's energy terms (costs, penalty,
    the capture's +correct / wrong units) unclamped; 'battery' is the battery change, which the
    clamp at capacity makes 0 for a capture on a full battery."""
    average_rate: number(0, 1, low_open=True)
    """Running average of the reward (state s1, performance metric): avg += rate (r - avg)."""


class LearnerBConfig(Section):
    model: Literal["b"] = "b"
    """The learner (learn/registry.py): 'b', the thesis's multi-head Model B (3.2)."""
    beta_input: Literal["performance", "performance_norm", "energy"]
    """What the thresholds en1, en2 of the beta schedule compare with: the performance metric
    P in [0.01, 10] of eq. 3.2 ('performance', literally), the normalised performance in [0, 1]
    that eq. 3.2 maps to P ('performance_norm'), or the normalised battery as in Model A ('energy')."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {"model": "b"}


class FitnessBConfig(Section):
    phase_energy_over: Literal["lived_ticks", "phase_ticks"]
    """E_avg_norm (eqs. 2.3, 2.4) is the mean over the phases of each phase's mean battery / capacity,
    taken over the ticks lived in it ('lived_ticks') or over all its ticks, a dead robot's reading 0
    ('phase_ticks'). Both give 0 for a phase never reached."""
    no_capture_score: number(-1, 1)
    """S_total_norm of a lifetime without any capture."""
    score_over: Literal["captures", "max_captures"] = "captures"
    """What S_total_norm divides the score (correct - wrong captures) by: the lifetime's captures
    ('captures', a ratio in [-1, 1]) or the most correct captures the schedule allows
    ('max_captures': per phase, the rewarded ColorBots x the phase's ticks / reactivation_ticks)."""

    LEFT_OUT: ClassVar[dict[str, Any]] = {"score_over": "captures"}


class ScenarioBConfig(ScenarioBase):
    scenario: Literal["b"]
    """The world kind: the multi-colour contextual task (2.1.2)."""
    actions: ScenarioBActions
    captures: CaptureRewardsB
    envs: dict[Name, EnvironmentB] = Field(min_length=1, max_length=MAX_ENVS)
    bots: BotsConfig
    start: StartRegionConfig
    reward: ScenarioBReward
    learner: LearnerBConfig
    fitness: FitnessBConfig

    def capture_units(self, env: str) -> tuple[float, float]:
        """(correct, wrong) battery change of a capture in environment `env`, units."""
        e = self.envs[env]
        correct = self.captures.correct_units if e.correct_units is None else e.correct_units
        wrong = self.captures.wrong_units if e.wrong_units is None else e.wrong_units
        return correct, wrong

    @model_validator(mode="after")
    def _consistent(self) -> ScenarioBConfig:
        self._check_phases(self.envs)
        self._check_options(self.envs)
        self._check_inside_arena(self.bots.layout, "bots.layout")
        self._check_random_positions(self.bots, "bots.random_positions")
        if self.bots.capture_radius_m <= 2 * self.physics.body_radius_m:
            raise ValueError(f"bots.capture_radius_m = {self.bots.capture_radius_m} must exceed two body radii "
                             f"(physics.body_radius_m = {self.physics.body_radius_m}): ColorBots are solid robots")
        return self


ScenarioConfig = ScenarioAConfig | ScenarioBConfig


# ---------------------------------------------------------------------------------------------


def _builtin_text(scenario_id: str) -> str:
    return resources.files("baldwin.scenarios").joinpath(f"{scenario_id}.toml").read_text("utf-8")


def _deep_merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    merged = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged


MAX_TOML_BYTES = 1_000_000


def _format_validation_error(source: str, err: ValidationError) -> str:
    first = err.errors()[0]
    parts = [p for p in first["loc"] if not str(p).startswith("function-after")]
    loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in parts).lstrip(".")
    value = first.get("input")
    msg = first["msg"].removeprefix("Value error, ")
    shown = "" if isinstance(value, dict) or value is None else f" = {brief(repr(value))}"
    where = f"{loc}{shown}: " if loc and not msg.startswith(loc) else ""  # a message may name its own field
    more = f" (and {err.error_count() - 1} more)" if err.error_count() > 1 else ""
    return f"{source}: {where}{msg}{more}"


def scenario_from_dict(data: dict[str, Any], source: str = "config") -> ScenarioConfig:
    """Validate a scenario mapping, as a parsed TOML file holds it.

    Args:
        data: the scenario's tables (`{"scenario": "a", "time": {...}, ...}`), or, with an
            `extends = "a"` (or `"b"`) key, only the keys that differ from that shipped scenario.
        source: what the mapping came from, named in a refusal (a path, "config").

    Returns:
        The validated record: a `ScenarioAConfig` or a `ScenarioBConfig`, by its `scenario` key.

    Raises:
        ConfigError: one line naming the first wrong field, its value and what it must be.
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a scenario must be a table of sections, got {brief(repr(data))}")
    if "extends" in data:
        base_id = data["extends"]
        if not isinstance(base_id, str) or base_id not in BUILTIN_SCENARIOS:
            raise ConfigError(f"{source}: extends = {brief(repr(base_id))}: must be one of {', '.join(BUILTIN_SCENARIOS)}")
        override = {k: v for k, v in data.items() if k != "extends"}
        if "scenario" in override and override["scenario"] != base_id:
            raise ConfigError(f"{source}: extends = {base_id!r} conflicts with scenario = {brief(repr(override['scenario']))}: "
                              f"a file extending {base_id!r} is Scenario {base_id.upper()}; drop one of the two keys")
        data = _deep_merge(tomllib.loads(_builtin_text(base_id)), override)
    kind = data.get("scenario")
    models = {"a": ScenarioAConfig, "b": ScenarioBConfig}
    if not isinstance(kind, str) or kind not in models:
        raise ConfigError(f"{source}: scenario = {brief(repr(kind))}: must be one of {', '.join(sorted(models))}")
    try:
        return models[kind].model_validate(data)
    except ValidationError as err:
        raise ConfigError(_format_validation_error(source, err)) from None


def packaged_scenarios() -> list[str]:
    """The names `load_scenario` takes for the shipped scenario files.

    Returns:
        `a` and `b` first, then the tasks built on them (`a_irregular`, `b_return`, ...) sorted;
        read from the installed package, so they hold outside a checkout.
    """
    files = resources.files("baldwin.scenarios").iterdir()
    names = sorted(f.name.removesuffix(".toml") for f in files if f.name.endswith(".toml"))
    return [*BUILTIN_SCENARIOS, *(n for n in names if n not in BUILTIN_SCENARIOS)]


def load_scenario(spec: str) -> ScenarioConfig:
    """Read and validate a scenario: a shipped one by name, or a TOML file.

    Args:
        spec: a shipped scenario's name (`a`, `b`, `a_irregular`, `b_return`, ...; see
            `packaged_scenarios`) or the path of a scenario `.toml` file.

    Returns:
        The validated record: a `ScenarioAConfig` or a `ScenarioBConfig`.

    Raises:
        ConfigError: an unknown name, a missing or unreadable file, malformed TOML, or a value out
            of its range (one line naming the field).
    """
    if not isinstance(spec, (str, Path)):
        raise ConfigError(f"scenario must be an id ({', '.join(BUILTIN_SCENARIOS)}) or a path to a .toml file, "
                          f"got {brief(repr(spec))}")
    if isinstance(spec, str) and spec in packaged_scenarios():
        text, source = _builtin_text(spec), f"scenario {spec}"
    else:
        path = Path(spec)
        if path.suffix == ".toml" and not path.is_file():
            raise ConfigError(f"{path}: {'is a directory' if path.is_dir() else 'no such file'}: give the path of a "
                              f"scenario .toml file, or a shipped scenario ({', '.join(packaged_scenarios())})")
        if not path.suffix == ".toml":
            raise ConfigError(
                f"unknown scenario {str(spec)!r}: use one of {', '.join(packaged_scenarios())} or a path to a "
                f"scenario .toml file"
            )
        text, source = _read_toml_text(path), str(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{source}: malformed TOML: {err}") from None
    except RecursionError:
        raise ConfigError(f"{source}: malformed TOML: nested too deeply") from None
    return scenario_from_dict(data, source)


def _read_toml_text(path: Path) -> str:
    raw = read_bounded(path, MAX_TOML_BYTES, "scenario", ConfigError)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ConfigError(f"{path}: not UTF-8 text (byte {err.start}); save the scenario as UTF-8") from None


def with_schedule(cfg: ScenarioConfig, phases: list[str], phase_ticks: int | None = None) -> ScenarioConfig:
    """The same world with another schedule.

    Args:
        cfg: the scenario whose world is kept.
        phases: the environment of each phase, in order (names of `cfg.envs`).
        phase_ticks: with a value, phases of this many ticks and a lifetime of their sum; without,
            the lifetime and phase length of `cfg`.

    Returns:
        The new record, validated like any scenario.

    Raises:
        ConfigError: an unknown environment, or a schedule the lifetime cannot hold.
    """
    data = cfg.model_dump(mode="json")
    data["time"]["phases"] = list(phases)
    if phase_ticks is not None:
        data["time"].update(lifetime_ticks=phase_ticks * len(phases), phase_ticks=phase_ticks)
    return scenario_from_dict(data, f"{cfg.scenario} with phases {phases}")


def config_digest(cfg: BaseModel) -> str:
    """Stable hash of a resolved config (canonical JSON), for run directories and caches."""
    canonical = json.dumps(cfg.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()[:16]
