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
from baldwin.genome import LAYOUT_A
from baldwin.reference.common import ActorCritic, LifetimeClock, SplitMix64, sample, softmax, start_pose
from baldwin.reference.options import WorldOptions
from baldwin.reference.layout import drawn_positions

SEARCH, WAIT, CAPTURE = 0, 1, 2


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
    """The arena, the packs, the robot and the environment schedule of one simulation seed."""

    def __init__(self, cfg: ScenarioAConfig, seed: int):
        super().__init__(cfg)
        arena = SplitMix64(rng.stream_key(seed, rng.STREAM_ARENA))
        half_w, half_l = cfg.arena.width_m / 2, cfg.arena.length_m / 2
        jitter = cfg.packs.position_jitter_m
        margin = cfg.physics.body_radius_m + cfg.start.wall_margin_m
        self.packs = []
        if cfg.packs.random_positions is not None:  # [layout-random]: the start pose first, then the packs
            self.robot = start_pose(arena, half_w - margin, half_l - margin)
            spots = drawn_positions(cfg, cfg.packs, arena, (self.robot.x, self.robot.y))
            self.packs = [Pack(x, y, spot.envs) for (x, y), spot in zip(spots, cfg.packs.layout)]
        else:
            for spot in cfg.packs.layout:
                x = spot.x_m + (2.0 * arena.uniform() - 1.0) * jitter
                y = spot.y_m + (2.0 * arena.uniform() - 1.0) * jitter
                self.packs.append(Pack(min(max(x, -half_w), half_w), min(max(y, -half_l), half_l), spot.envs))
            self.robot = start_pose(arena, half_w - margin, half_l - margin)
        self.phase = -1
        self.env = ""
        n_phases = len(cfg.time.phases)
        names = ["SEARCH", "WAIT", "CAPTURE", "CAPTURED", "PENALTY", "TICKS_SEARCH", "TICKS_WAIT", "TICKS_CAPTURE",
                 "BETA_BELOW_EN1", "BETA_EN1_EN2", "BETA_ABOVE_EN2"]
        self.counts = {name: [0] * n_phases for name in names}
        self.options = WorldOptions(cfg, seed, self.packs)
        self.start_tick()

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
        """Wandering, phase switch, reactivation and sensing at the start of self.tick."""
        self.options.wander(self.tick, self.packs)
        phase = self.cfg.time.phase_at(self.tick)
        if phase != self.phase:
            self.phase = phase
            self.env = self.cfg.time.phases[phase]
            for pack in self.packs:
                pack.active = self.env in pack.envs
                pack.ready_tick = 0
        for pack in self.packs:
            if not pack.active and self.env in pack.envs and pack.ready_tick <= self.tick:
                pack.active = True
        self.sighting = self.nearest_visible()  # hasBattery, distance and angle of Alg. 1 l.2
        recharging = self.cfg.sensor.recharging_packs_in_distance
        self.distance_sighting = self.nearest_visible(True) if recharging else self.sighting
        if self.options.dropped(self.tick):  # [noise]: this tick's detection is lost
            self.sighting = self.distance_sighting = None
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
        cfg, a = self.cfg, self.cfg.actions
        name = ("SEARCH", "WAIT", "CAPTURE")[action]
        self.counts[name][self.phase] += 1
        start_phase = self.phase
        self.current = (action, -1)
        ticks = 0
        while True:
            ticks += 1
            env = cfg.envs[self.env]
            v_left = v_right = 0.0
            if action == SEARCH:
                speed = cfg.motion.search_wheel_speed_cm_s / 100.0
                v_left, v_right = -speed, speed
                self.battery -= a.search_cost_per_tick
                ended = ticks >= a.search_ticks
            elif action == WAIT:
                self.battery -= a.wait_cost_per_tick
                ended = self.sighting is not None or ticks >= a.wait_max_ticks
            else:
                seen = self.sighting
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
            if action == CAPTURE:
                self.battery -= env.movement_cost_per_m * moved
            over = self.end_tick()
            if not over:
                self.start_tick()
            if over or ended:
                self.counts[f"TICKS_{name}"][start_phase] += ticks
                return ticks


class ActorCriticA(ActorCritic):
    """Model A (3.1) built from a genome row."""

    def __init__(self, genome):
        super().__init__(LAYOUT_A, genome)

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


def run_lifetime(cfg: ScenarioAConfig, genome, seed: int, max_ticks: int | None = None, recorder=None) -> ReferenceResult:
    """One Scenario A lifetime (Alg. 1). `max_ticks` shortens the life (for benchmarks); a
    `recorder` (replay/trace.py) is told every tick and every decision."""
    if max_ticks is not None:
        cfg = cfg.model_copy(update={"time": cfg.time.model_copy(update={"lifetime_ticks": max_ticks})})
    world = World(cfg, seed)
    world.recorder = recorder
    agent = ActorCriticA(genome)
    policy_rng = SplitMix64(rng.stream_key(seed, rng.STREAM_POLICY))
    s = world.observation()
    decisions = []
    non_finite = False
    while True:
        chosen = agent.policy(s)
        u = policy_rng.uniform()
        if chosen is None:
            non_finite = True
            break
        probs, hidden = chosen
        action = sample(probs, u)
        decisions.append((world.tick, action))
        world.counts[agent.beta_zone(s[1])][world.phase] += 1
        if recorder is not None:
            recorder.decision(world, action, -1, probs, agent.beta(s[1]), agent.value(s))
        before = world.battery
        ticks = world.run_action(action)
        if world.over:
            break
        s_next = world.observation()
        reward = (world.battery - before) / cfg.reward.energy_scale_units
        if not agent.learn(s, action, probs, hidden, reward, ticks / cfg.time.ticks_per_second, s_next):
            non_finite = True
            break
        if recorder is not None:
            recorder.learned(agent.last_delta, reward)
        s = s_next
    return ReferenceResult(world.tick, world.died, non_finite, world.battery_sum, world.battery, world.counts, decisions)
