"""Reference Scenario A lifetime: plain Python, one object per thing, written for reading.

Same semantics as the compiled kernel (sim/scenario_a.py, sim/lifetime_a.py), written independently:
the robot senses like ARGoS's range-and-bearing sensor (centre-to-centre range, bearing from atan2
in the robot frame) and applies the +-15 degree cone to the bearing; the kernel uses dot products.
Where both evaluate the same formula they do so in the same order, so whole lifetimes agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from baldwin import rng
from baldwin.config import ScenarioAConfig
from baldwin.config.genome import LAYOUT_A, LAYOUT_A_BEARING
from baldwin.reference.common import (ActorCritic, LifetimeClock, SplitMix64, action_duration_s, run_lone, sample, softmax,
                                     start_pose)
from baldwin.reference.options import WorldOptions
from baldwin.reference import robots
from baldwin.reference.robots import bumps, companion_key, companion_pose
from baldwin.reference.layout import drawn_positions

SEARCH, WAIT, CAPTURE = 0, 1, 2
ACTION_NAMES = ("SEARCH", "WAIT", "CAPTURE")


@dataclass
class Pack:
    x: float
    y: float
    envs: tuple[str, ...]  # the environments in which it is active
    active: bool = False
    ready_tick: int = 0


@dataclass
class Sighting:
    pack: Pack
    distance: float
    bearing: float


class World(LifetimeClock):
    """The arena, the packs, the robot and the environment schedule of one simulation seed.

    With `arena` (the worlds of learners 0 .. j-1 of an arena of several learners, [robots]) the
    world is companion j's: it shares learner 0's packs, and draws its start pose (again while its
    body would overlap an earlier one), its noise and its fault from its own stream."""

    def __init__(self, cfg: ScenarioAConfig, seed: int, arena: list[World] | None = None):
        super().__init__(cfg)
        arena_key = rng.stream_key(seed, rng.STREAM_ARENA)
        stream = SplitMix64(arena_key)
        half_w, half_l = cfg.arena.width_m / 2, cfg.arena.length_m / 2
        jitter = cfg.packs.position_jitter_m
        margin = cfg.physics.body_radius_m + cfg.start.wall_margin_m
        self.packs = []
        if arena:
            self.packs = arena[0].packs
            key = companion_key(arena_key, len(arena))
            self.robot = companion_pose(cfg, SplitMix64(key), [w.robot for w in arena], half_w - margin, half_l - margin)
        elif cfg.packs.random_positions is not None:  # [layout-random]: the start pose first, then the packs
            self.robot = start_pose(stream, half_w - margin, half_l - margin)
            spots = drawn_positions(cfg, cfg.packs, stream, (self.robot.x, self.robot.y))
            self.packs = [Pack(x, y, spot.envs) for (x, y), spot in zip(spots, cfg.packs.layout)]
        else:
            for spot in cfg.packs.layout:
                x = spot.x_m + (2.0 * stream.uniform() - 1.0) * jitter
                y = spot.y_m + (2.0 * stream.uniform() - 1.0) * jitter
                self.packs.append(Pack(min(max(x, -half_w), half_w), min(max(y, -half_l), half_l), spot.envs))
            self.robot = start_pose(stream, half_w - margin, half_l - margin)
        self.phase = -1
        self.packs_phase = -1
        self.env = ""
        n_phases = len(cfg.time.phases)
        names = ["SEARCH", "WAIT", "CAPTURE", "CAPTURED", "PENALTY", "TICKS_SEARCH", "TICKS_WAIT", "TICKS_CAPTURE",
                 "BETA_BELOW_EN1", "BETA_EN1_EN2", "BETA_ABOVE_EN2"]
        self.counts = {name: [0] * n_phases for name in names}
        self.open_world(WorldOptions(cfg, seed, self.packs, self.robot, key if arena else None), arena)

    def target_marks(self) -> list[tuple[float, float, int]]:
        """(x, y, kind) of every pack for a replay: kind is the index of its environment (-1: none)."""
        envs = self.cfg.env_names
        return [(p.x, p.y, next((envs.index(e) for e in p.envs if e in envs), -1)) for p in self.packs]

    # --- sensing ---------------------------------------------------------------------------

    def rab_reading(self, pack: Pack) -> tuple[float, float] | None:
        """(range, bearing) as ARGoS's RAB sensor reports an active pack, or None out of range."""
        return self.robot.rab_reading(pack.x, pack.y, self.cfg.sensor.range_m)

    def nearest_visible(self, recharging_too: bool = False) -> Sighting | None:
        """The nearest available pack in view; with `recharging_too` also the current environment's
        recharging packs (they stand where they were)."""
        best = None
        for pack in self.packs:
            seen = pack.active or (recharging_too and self.env in pack.envs)
            reading = self.robot.sees(pack.x, pack.y, self.cfg) if seen else None
            if reading is not None and self.options.obstacles.hides(self.robot.x, self.robot.y, pack.x, pack.y):
                reading = None  # [obstacles]: hidden behind one
            if reading is not None and (best is None or reading[0] < best.distance):
                best = Sighting(pack, *reading)
        return best

    def start_tick(self) -> None:
        """Wandering, moving discs, phase switch, reactivation and sensing at the start of self.tick."""
        self.advance_targets(self.tick)
        self.options.shove(self.tick, self.robot, self.others)
        self.sense()

    def advance_targets(self, tick: int) -> None:
        """The packs' and discs' part of the start of `tick`: wandering, the discs' step, the phase
        switch, reactivation (once per tick in an arena of several learners, by learner 0's world)."""
        self.options.wander(tick, self.packs)
        self.options.obstacles.move(tick)
        phase = self.cfg.time.phase_at(tick)
        env = self.cfg.time.phases[phase]
        if phase != self.packs_phase:
            self.packs_phase = phase
            for pack in self.packs:
                pack.active = env in pack.envs
                pack.ready_tick = 0
        for pack in self.packs:
            if not pack.active and env in pack.envs and pack.ready_tick <= tick:
                pack.active = True

    def sense(self) -> None:
        """The robot's phase and readings at the start of self.tick."""
        self.phase = self.cfg.time.phase_at(self.tick)
        self.env = self.cfg.time.phases[self.phase]
        self.sighting = self.nearest_visible()  # hasBattery, distance and angle of Alg. 1 l.2
        self.pack_in_range = self.cfg.actions.wait_ends_on == "range" and any(
            pack.active and self.rab_reading(pack) is not None
            and not self.options.obstacles.hides(self.robot.x, self.robot.y, pack.x, pack.y) for pack in self.packs)
        recharging = self.cfg.sensor.recharging_packs_in_distance
        self.distance_sighting = self.nearest_visible(True) if recharging else self.sighting
        if self.options.dropped(self.tick):  # [noise]: this tick's detection is lost
            self.sighting = self.distance_sighting = None
            self.pack_in_range = False
        else:  # one distance error for both readings (slot 1), the bearing's (slot 4)
            self.sighting = self.options.perceived(self.tick, self.sighting, 1, 4)
            self.distance_sighting = self.options.perceived(self.tick, self.distance_sighting, 1, 4)

    def observation(self) -> list[float]:
        """bias, battery / MAX, distance to the nearest pack in view / range, 1.0 if none (3.1)."""
        seen = self.distance_sighting
        distance = 1.0 if seen is None else seen.distance / self.cfg.sensor.range_m
        return [1.0, self.battery / self.cfg.battery.capacity_units, distance]

    # --- actions (Alg. 1 phase 2) ----------------------------------------------------------

    def run_action(self, action: int) -> int:
        """Run one action to its end; returns its duration in ticks."""
        self.begin_action(action)
        while True:
            ended = self.act()
            over = self.end_tick()
            if not over:
                self.start_tick()
            if over or ended:
                return self.finish_action()

    def begin_action(self, action: int) -> None:
        self.action, self.action_phase, self.action_ticks = action, self.phase, 0
        self.counts[ACTION_NAMES[action]][self.phase] += 1
        self.current = (action, -1)

    def finish_action(self) -> int:
        self.counts[f"TICKS_{ACTION_NAMES[self.action]}"][self.action_phase] += self.action_ticks
        return self.action_ticks

    def action_done(self, ended: bool) -> bool:
        """Whether the action is over once the next tick has been sensed (it is when act said so)."""
        return ended

    def act(self) -> bool:
        """One tick of the current action: controller, motion, energy. True when the action ended."""
        cfg, a, action = self.cfg, self.cfg.actions, self.action
        self.action_ticks += 1
        ticks = self.action_ticks
        env = cfg.envs[self.env]
        seen = self.sighting
        if seen is not None and not seen.pack.active:
            seen = None  # another learner captured it earlier in this tick
        v_left = v_right = 0.0
        if action == SEARCH:
            speed = cfg.motion.search_wheel_speed_cm_s / 100.0
            v_left, v_right = -speed, speed
            self.battery -= a.search_cost_per_tick
            ended = ticks >= a.search_ticks
        elif action == WAIT:
            self.battery -= a.wait_cost_per_tick
            ended = seen is not None or self.pack_in_range or ticks >= a.wait_max_ticks
        else:
            if seen is None:
                if ticks == 1:
                    self.battery -= a.capture_penalty_units
                    self.counts["PENALTY"][self.phase] += 1
                ended = True
            elif seen.distance <= cfg.packs.capture_radius_m:
                self.battery = min(cfg.battery.capacity_units, self.battery + cfg.packs.capture_gain_units)
                seen.pack.active = False
                seen.pack.ready_tick = self.tick + env.reactivation_ticks
                self.counts["CAPTURED"][self.phase] += 1
                ended = True
            else:
                turn = cfg.motion.steering_gain_cm_s_per_rad / 100.0 * seen.bearing
                forward = cfg.motion.forward_speed_cm_s / 100.0
                v_left, v_right = forward - turn, forward + turn
                ended = ticks >= a.capture_timeout_ticks
        x0, y0 = self.robot.x, self.robot.y
        moved = self.robot.drive(cfg, *self.options.wheels(self.tick, v_left, v_right))
        if self.options.obstacles.on and (self.robot.x, self.robot.y) != (x0, y0):
            self.options.obstacles.collide(self.robot, x0, y0)
            dx, dy = self.robot.x - x0, self.robot.y - y0
            moved = math.sqrt(dx * dx + dy * dy)
        if self.others and (self.robot.x, self.robot.y) != (x0, y0) and bumps(cfg, self.robot, self.others):
            dx, dy = self.robot.x - x0, self.robot.y - y0
            moved = math.sqrt(dx * dx + dy * dy)  # [robots]: blocked by another learner, the wheels slip
            self.robot.x, self.robot.y = x0, y0
        if action == CAPTURE:
            self.battery -= env.movement_cost_per_m * moved
        return ended


class ActorCriticA(ActorCritic):
    """Model A (3.1) built from a genome row (of LAYOUT_A, or LAYOUT_A_BEARING with the bearing input)."""

    def __init__(self, genome, layout=LAYOUT_A):
        super().__init__(layout, genome)

    def policy(self, s: list[float]) -> tuple[list[float], list[float]] | None:
        """(P(a|s), actor hidden activations), or None if not finite (eq. 3.1, beta from energy)."""
        logits, hidden = self.actor.forward(s)
        probs = softmax(logits, self.beta(s[1]))
        return None if probs is None else (probs, hidden)

    def learn(self, s, action, probs, hidden, reward, duration_s, s_next) -> bool:
        m = self.meta
        delta, critic_hidden = self.td_error(s, reward, duration_s, s_next)  # eq. 1.4
        if not math.isfinite(delta):
            return False
        self.critic.learn(s, critic_hidden, [delta], m["p1"], m["p2"])  # eq. 1.5
        grads = [delta * ((1.0 if a == action else 0.0) - probs[a]) for a in range(3)]
        self.actor.learn(s, hidden, grads, m["alpha1"], m["alpha2"])
        return True


@dataclass
class ReferenceResult:
    ticks: int
    died: bool
    non_finite: bool
    battery_sum: float
    battery: float
    counts: dict[str, list[int]]
    decisions: list[tuple[int, int]]  # (start tick, action)
    learned: list[float] | None = None  # the genome with the weights the lifetime ended with


class LearnerA:
    """One learner's side of Alg. 1: its actor-critic, action stream, state and decisions."""

    layout = LAYOUT_A

    def __init__(self, genome, policy_key: int, world: World, recorder=None):
        self.agent = ActorCriticA(genome, self.layout)
        self.rng = SplitMix64(policy_key)
        self.recorder = recorder
        self.s = self.observe(world)
        self.decisions: list[tuple[int, int]] = []
        self.non_finite = False

    def decide(self, world: World) -> tuple[int] | None:
        """The next decision, (action,) (Alg. 1 l.3-7), or None when the policy is not finite."""
        chosen = self.agent.policy(self.s)
        u = self.rng.uniform()
        if chosen is None:
            self.non_finite = True
            return None
        self.probs, self.hidden = chosen
        action = sample(self.probs, u)
        self.decisions.append((world.tick, action))
        world.counts[self.agent.beta_zone(self.s[1])][world.phase] += 1
        if self.recorder is not None:
            self.recorder.decision(world, action, -1, self.probs, self.agent.beta(self.s[1]), self.agent.value(self.s))
        self.action, self.before = action, world.battery
        return (action,)

    def learn(self, world: World, ticks: int) -> bool:
        """The TD update of the action that just ended (Alg. 1 l.20-24); False when not finite."""
        cfg = world.cfg
        s_next = self.observe(world)
        reward = self.reward(cfg, world.battery, ticks)
        if not self.agent.learn(self.s, self.action, self.probs, self.hidden, reward, action_duration_s(cfg, ticks),
                                s_next):
            self.non_finite = True
            return False
        if self.recorder is not None:
            self.recorder.learned(self.agent.last_delta, reward)
        self.s = s_next
        return True

    def observe(self, world: World) -> list[float]:
        """The learner's state (3.1)."""
        return world.observation()

    def reward(self, cfg, battery: float, ticks: int) -> float:
        """REGISTERREWARDANDUPDATEAGENT(duration, batteryLevel) of Alg. 1 l.23 (reward.signal)."""
        if cfg.reward.signal == "change":
            return (battery - self.before) / cfg.reward.energy_scale_units
        level = battery / cfg.battery.capacity_units
        return level if cfg.reward.signal == "level" else level * action_duration_s(cfg, ticks)

    def result(self, world: World) -> ReferenceResult:
        return ReferenceResult(world.tick, world.died, self.non_finite, world.battery_sum, world.battery, world.counts,
                               self.decisions, self.agent.genome())


class LearnerABearing(LearnerA):
    """Model A with a fourth input (learn/registry.py: a_bearing): the bearing of the nearest available
    pack in view / the cone's half-angle, in [-1, 1]; 0 when none is."""

    layout = LAYOUT_A_BEARING

    def observe(self, world: World) -> list[float]:
        seen = world.sighting
        half = math.radians(world.cfg.sensor.cone_half_angle_deg)
        return world.observation() + [0.0 if seen is None else seen.bearing / half]


LEARNERS = {"a": LearnerA, "a_bearing": LearnerABearing}
"""The reference learner of each learner id (`[learner] model`)."""


def run_lifetime(cfg: ScenarioAConfig, genome, seed: int, max_ticks: int | None = None, recorder=None) -> ReferenceResult:
    """One Scenario A lifetime (Alg. 1): reference/common.run_lone."""
    return run_lone(World, LEARNERS[cfg.learner.model], cfg, genome, seed, max_ticks, recorder)


def run_arena(cfg: ScenarioAConfig, genomes, seed: int, recorder=None) -> list[ReferenceResult]:
    """Several learners sharing one arena ([robots]; sim/arena_a.py): reference/robots.run_arena."""
    return robots.run_arena(World, LearnerA, cfg, genomes, seed, recorder)
