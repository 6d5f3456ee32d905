"""The `.argos` experiment of one lifetime: the arena, the learner's start pose and the targets'
positions from the project's own world for the scenario and seed (so both simulators start
identical), the learner's genome and constants, and the world's schedule and economy."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable
from xml.sax.saxutils import quoteattr

import numpy as np

from baldwin.config import COLOURS, ScenarioConfig
from baldwin.errors import BaldwinError
from baldwin.sim.registry import world as world_kind

WALL_M = 0.1
"""Thickness of the arena's walls; their inner faces stand on the arena's edges."""
WALL_HEIGHT_M = 0.5
PARKING_GAP_M = 0.25
"""Spacing of A's packs where they wait, outside the walls, before the loop functions move them in."""
PAYLOAD_BYTES = 4
FOOT_BOT = {"wheel_base_m": 0.14, "body_radius_m": 0.085}
"""The foot-bot's geometry as the project's configs give it; ARGoS3's foot-bot has no other."""
POSE_EVERY_TICKS = 100
"""The loop functions sample the learner's pose this often (scripts/argos_divergence.py reads it)."""


def default_occlusions(cfg: ScenarioConfig) -> bool:
    """Whether bodies block range-and-bearing messages unless told otherwise (ArgosWorld.occlusions)."""
    return argos_world(cfg).occlusions


def check_supported(cfg: ScenarioConfig) -> None:
    """Refuse a scenario the ARGoS3 worlds do not model: they are the thesis's two worlds."""
    kind = argos_world(cfg)
    extras = cfg.present_options
    if getattr(cfg, kind.targets).random_positions is not None:
        extras.append(f"{kind.targets}.random_positions")
    if extras:
        raise BaldwinError(f"ARGoS3 runs the thesis's worlds only; this scenario adds [{', '.join(extras)}]: "
                           f"use a scenario without them (for example '{cfg.scenario}')")
    if cfg.learner.model != world_kind(cfg).learners[0].learner.id:
        raise BaldwinError(f"ARGoS3's learner core is the thesis's Model {cfg.scenario.upper()}; this scenario's learner is "
                           f"{cfg.learner.model!r}: use a scenario without [learner] model")
    for key, value in FOOT_BOT.items():
        if getattr(cfg.physics, key) != value:
            raise BaldwinError(f"physics.{key} = {getattr(cfg.physics, key)}, but ARGoS3's foot-bot has {value}: "
                               "ARGoS3 runs foot-bots only")


def _number(value: float) -> str:
    return repr(float(value))


def _attributes(values: dict[str, object]) -> str:
    def text(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return _number(v)
        if isinstance(v, (list, tuple)):
            return " ".join(text(x) for x in v)
        return str(v)
    return " ".join(f"{key}={quoteattr(text(value))}" for key, value in values.items())


def learner_params(cfg: ScenarioConfig, genome: np.ndarray, seed: int) -> dict[str, object]:
    """The learner controller's <params>: its genome, seed and the scenario's constants."""
    a = cfg.actions
    params: dict[str, object] = {
        "scenario": cfg.scenario, "seed": int(seed), "genome": [float(g) for g in genome],
        "phases": len(cfg.time.phases), "ticks_per_second": float(cfg.time.ticks_per_second),
        "action_duration": cfg.reward.action_duration, "range_m": cfg.sensor.range_m,
        "cone_half_angle_deg": cfg.sensor.cone_half_angle_deg, "capacity_units": cfg.battery.capacity_units,
        "search_wheel_speed_cm_s": cfg.motion.search_wheel_speed_cm_s,
        "forward_speed_cm_s": cfg.motion.forward_speed_cm_s,
        "steering_gain_cm_s_per_rad": cfg.motion.steering_gain_cm_s_per_rad,
        "capture_timeout_ticks": a.capture_timeout_ticks, "capture_penalty_units": a.capture_penalty_units,
        "energy_scale_units": cfg.reward.energy_scale_units,
    }
    params.update(argos_world(cfg).learner(cfg))
    return params


def world_params(cfg: ScenarioConfig, output: Path) -> dict[str, object]:
    """The loop functions' <world>: schedule, battery and economy, per environment in env_names order."""
    envs = cfg.env_names
    params: dict[str, object] = {
        "scenario": cfg.scenario, "learner": "learner", "medium": "rab", "output": str(output),
        "lifetime_ticks": cfg.time.lifetime_ticks, "phase_starts": list(cfg.time.phase_starts),
        "phase_envs": [envs.index(p) for p in cfg.time.phases], "capacity_units": cfg.battery.capacity_units,
        "initial_units": cfg.battery.initial_fraction * cfg.battery.capacity_units,
        "pose_every_ticks": POSE_EVERY_TICKS,
    }
    params.update(argos_world(cfg).economy(cfg))
    return params


def start_state(cfg: ScenarioConfig, seed: int):
    """(learner pose (x, y, heading), targets [(x, y, env indices, colour index)]) of the project's world."""
    world = world_kind(cfg).reference_module().World(cfg, seed)
    r = world.robot
    return (r.x, r.y, r.heading), argos_world(cfg).start_targets(cfg, world)


def experiment(cfg: ScenarioConfig, genome: np.ndarray, seed: int, library: Path, output: Path,
               occlusions: bool | None = None) -> str:
    """The `.argos` file of one lifetime; the loop functions write its result to `output`. With
    `occlusions` None, the scenario's default (default_occlusions)."""
    check_supported(cfg)
    occlusions = default_occlusions(cfg) if occlusions is None else occlusions
    (x, y, heading), targets = start_state(cfg, seed)
    w, l = cfg.arena.width_m, cfg.arena.length_m
    lib = quoteattr(str(library))
    rab = f'rab_range="{_number(cfg.sensor.range_m)}" rab_data_size="{PAYLOAD_BYTES}"'
    walls = []
    for name, (cx, cy, sx, sy) in {"north": (0, l / 2 + WALL_M / 2, w + 2 * WALL_M, WALL_M),
                                   "south": (0, -l / 2 - WALL_M / 2, w + 2 * WALL_M, WALL_M),
                                   "east": (w / 2 + WALL_M / 2, 0, WALL_M, l),
                                   "west": (-w / 2 - WALL_M / 2, 0, WALL_M, l)}.items():
        walls.append(f'    <box id="wall_{name}" size="{_number(sx)},{_number(sy)},{WALL_HEIGHT_M}" movable="false">'
                     f'<body position="{_number(cx)},{_number(cy)},0" orientation="0,0,0"/></box>')
    bots, loop_targets = [], []
    parked = argos_world(cfg).parked
    per_row = max(1, int((w + 2 * WALL_M) / PARKING_GAP_M))
    for i, (tx, ty, envs, colour) in enumerate(targets):
        if parked:  # A's packs wait outside the learner's engine (ArgosWorld.parked)
            px = -w / 2 + (i % per_row) * PARKING_GAP_M
            py = l / 2 + 3 * WALL_M + PARKING_GAP_M * (1 + i // per_row)
        else:
            px, py = tx, ty
        bots.append(f'    <foot-bot id="target{i}" {rab}><body position="{_number(px)},{_number(py)},0" '
                    f'orientation="0,0,0"/><controller config="target"/></foot-bot>')
        loop_targets.append(f'    <target {_attributes({"id": f"target{i}", "x": float(tx), "y": float(ty), "envs": envs, "colour": colour})}/>')
    margin = 3 * WALL_M
    hx, hy = w / 2 + margin, l / 2 + margin
    park_rows = math.ceil(len(targets) / per_row) if parked else 0
    size_y = l + 2 * (margin + PARKING_GAP_M * (park_rows + 2))
    return f"""<?xml version="1.0"?>
<!-- one lifetime of the project's Scenario {cfg.scenario.upper()}, written by `baldwin argos` (docs/argos.md) -->
<argos-configuration>
  <framework>
    <system threads="0"/>
    <experiment length="0" ticks_per_second="{cfg.time.ticks_per_second}" random_seed="{int(seed) % 2**31 + 1}"/>
  </framework>
  <controllers>
    <baldwin_learner_controller id="learner_controller" library={lib}>
      <actuators><differential_steering implementation="default"/></actuators>
      <sensors><range_and_bearing implementation="medium" medium="rab" show_rays="false"/></sensors>
      <params {_attributes(learner_params(cfg, genome, seed))}/>
    </baldwin_learner_controller>
    <baldwin_target_controller id="target" library={lib}>
      <actuators/><sensors/><params/>
    </baldwin_target_controller>
  </controllers>
  <loop_functions library={lib} label="baldwin_world_loop_functions">
    <world {_attributes(world_params(cfg, output))}/>
{chr(10).join(loop_targets)}
  </loop_functions>
  <arena size="{_number(w + 2 * margin + 1)},{_number(size_y)},1" center="0,0,0.5">
{chr(10).join(walls)}
    <foot-bot id="learner" {rab}>
      <body position="{_number(x)},{_number(y)},0" orientation="{_number(math.degrees(heading))},0,0"/>
      <controller config="learner_controller"/>
    </foot-bot>
{chr(10).join(bots)}
  </arena>
  <physics_engines>
    <!-- the learner, the walls and B's ColorBots; A's packs stand in an engine of their own, so the
         learner drives over them as it does in the project's world (they never move: one iteration) -->
    <dynamics2d id="bodies" iterations="{cfg.physics.substeps_per_tick}">
      <boundaries><top height="1"/><bottom height="0"/><sides>
        <vertex point="{_number(-hx)},{_number(-hy)}"/><vertex point="{_number(hx)},{_number(-hy)}"/>
        <vertex point="{_number(hx)},{_number(hy)}"/><vertex point="{_number(-hx)},{_number(hy)}"/>
      </sides></boundaries>
    </dynamics2d>
    <dynamics2d id="packs" iterations="1"/>
  </physics_engines>
  <media>
    <range_and_bearing id="rab" index="dummy" check_occlusions="{'true' if occlusions else 'false'}"/>
  </media>
</argos-configuration>
"""


# ---- what each world kind brings to an ARGoS3 experiment


@dataclass(frozen=True)
class ArgosWorld:
    """A world kind's part of the `.argos` file: its targets, its constants and how it starts."""

    targets: str
    """The scenario section of its targets (`packs`, `bots`)."""
    occlusions: bool
    """Whether bodies block range-and-bearing messages by default: in B, where the ColorBots are
    robots standing between the learner and each other; not in A, whose packs are objects on the
    floor that ARGoS3 can only represent by foot-bot bodies (docs/argos.md)."""
    parked: bool
    """Whether the targets wait outside the walls until the loop functions move them in: A's packs,
    which the learner drives over, so they cannot stand in its physics engine."""
    learner: Callable[[ScenarioConfig], dict]
    """The learner controller's own <params>."""
    economy: Callable[[ScenarioConfig], dict]
    """The loop functions' own <world> attributes: what captures give and movement costs."""
    start_targets: Callable[[ScenarioConfig, object], list]
    """[(x, y, env indices, colour index)] of the reference world's targets."""


def _learner_a(cfg: ScenarioConfig) -> dict:
    a = cfg.actions
    return dict(capture_radius_m=cfg.packs.capture_radius_m, search_ticks=a.search_ticks,
                search_cost_per_tick=a.search_cost_per_tick, wait_max_ticks=a.wait_max_ticks,
                wait_cost_per_tick=a.wait_cost_per_tick, wait_ends_on=a.wait_ends_on,
                recharging_packs_in_distance=cfg.sensor.recharging_packs_in_distance,
                reward_signal=cfg.reward.signal)


def _learner_b(cfg: ScenarioConfig) -> dict:
    a = cfg.actions
    return dict(capture_radius_m=cfg.bots.capture_radius_m, search_cost_units=a.search_cost_units,
                search_cost_per=a.search_cost_per, search_ends=a.search_ends,
                search_timeout_ticks=a.search_timeout_ticks, capture_rule=a.capture_rule,
                reward_mode=cfg.reward.mode, average_rate=cfg.reward.average_rate,
                beta_input=cfg.learner.beta_input)


def _economy_a(cfg: ScenarioConfig) -> dict:
    envs = cfg.env_names
    return dict(capture_gain_units=cfg.packs.capture_gain_units,
                movement_cost_per_m=[cfg.envs[e].movement_cost_per_m for e in envs],
                reactivation_ticks=[cfg.envs[e].reactivation_ticks for e in envs])


def _economy_b(cfg: ScenarioConfig) -> dict:
    envs = cfg.env_names
    units = [cfg.capture_units(e) for e in envs]
    return dict(movement_cost_per_m=cfg.actions.movement_cost_per_m,
                reactivation_ticks=cfg.bots.reactivation_ticks, correct_units=[u[0] for u in units],
                wrong_units=[u[1] for u in units],
                rewarded_colour=[COLOURS.index(cfg.envs[e].rewarded_colour) for e in envs])


def _start_packs(cfg: ScenarioConfig, world) -> list:
    envs = cfg.env_names
    return [(p.x, p.y, [envs.index(e) for e in p.envs if e in envs], 0) for p in world.packs]


def _start_bots(cfg: ScenarioConfig, world) -> list:
    return [(b.x, b.y, [], b.colour) for b in world.bots]


ARGOS_WORLDS: dict[str, ArgosWorld] = {
    "a": ArgosWorld("packs", occlusions=False, parked=True, learner=_learner_a, economy=_economy_a,
                    start_targets=_start_packs),
    "b": ArgosWorld("bots", occlusions=True, parked=False, learner=_learner_b, economy=_economy_b,
                    start_targets=_start_bots),
}
"""The world kinds the loop functions and controllers model (integrations/argos3), by kind id."""


def argos_world(cfg: ScenarioConfig) -> ArgosWorld:
    try:
        return ARGOS_WORLDS[cfg.scenario]
    except KeyError:
        raise BaldwinError(f"ARGoS3 models the world kinds {', '.join(ARGOS_WORLDS)} only, not {cfg.scenario!r}: "
                           "run this scenario in the project's simulator") from None
