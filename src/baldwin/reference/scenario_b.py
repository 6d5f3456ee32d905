"""Reference Scenario B lifetime: plain Python, one object per thing, written for reading.

Same semantics as the compiled kernel (sim/scenario_b.py, sim/lifetime_b.py, learn/model_b.py),
written independently: ColorBots are sensed as RAB emitters and filtered to the cone by bearing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from baldwin import rng
from baldwin.config import COLOURS, ScenarioBConfig
from baldwin.config.genome import LAYOUT_B
from baldwin.reference.common import (ActorCritic, LifetimeClock, SplitMix64, action_duration_s, run_lone, sample, softmax,
                                     start_pose)
from baldwin.reference.options import WorldOptions
from baldwin.reference import robots
from baldwin.reference.robots import bumps, companion_key, companion_pose
from baldwin.reference.layout import drawn_positions

SEARCH, CAPTURE = 0, 1


@dataclass
class ColorBot:
    x: float
    y: float
    colour: int  # index into COLOURS
    active: bool = True
    ready_tick: int = 0


@dataclass
class Sighting:
    bot: ColorBot
    distance: float
    bearing: float


class World(LifetimeClock):
    """The arena, the ColorBots, the robot and the reward schedule of one simulation seed; with
    `arena`, companion j's world in an arena of several learners (as in reference/scenario_a.py)."""

    def __init__(self, cfg: ScenarioBConfig, seed: int, arena: list[World] | None = None):
        super().__init__(cfg)
        arena_key = rng.stream_key(seed, rng.STREAM_ARENA)
        stream = SplitMix64(arena_key)
        jitter, half = cfg.bots.position_jitter_m, cfg.start.half_extent_m
        self.bots = []
        if arena:
            self.bots = arena[0].bots
            key = companion_key(arena_key, len(arena))
            self.robot = companion_pose(cfg, SplitMix64(key), [w.robot for w in arena], half, half)
        elif cfg.bots.random_positions is not None:  # [layout-random]: the start pose first, then the ColorBots
            self.robot = start_pose(stream, half, half)
            spots = drawn_positions(cfg, cfg.bots, stream, (self.robot.x, self.robot.y))
            self.bots = [ColorBot(x, y, COLOURS.index(spot.colour)) for (x, y), spot in zip(spots, cfg.bots.layout)]
        else:
            for spot in cfg.bots.layout:
                x = spot.x_m + (2.0 * stream.uniform() - 1.0) * jitter
                y = spot.y_m + (2.0 * stream.uniform() - 1.0) * jitter
                self.bots.append(ColorBot(x, y, COLOURS.index(spot.colour)))
            self.robot = start_pose(stream, half, half)
        n = len(cfg.time.phases)
        self.phase_battery = [0.0] * n
        names = (["SEARCH", "CAPTURE"] + [f"TARGET_{c}" for c in COLOURS] + [f"CAPTURED_{c}" for c in COLOURS]
                 + ["PENALTY", "TICKS_SEARCH", "TICKS_CAPTURE", "BETA_BELOW_EN1", "BETA_EN1_EN2", "BETA_ABOVE_EN2"])
        self.counts = {name: [0] * n for name in names}
        self.open_world(WorldOptions(cfg, seed, self.bots, self.robot, key if arena else None), arena)

    def target_marks(self) -> list[tuple[float, float, int]]:
        """(x, y, kind) of every ColorBot for a replay: kind is its colour index."""
        return [(b.x, b.y, b.colour) for b in self.bots]

    @property
    def phase(self) -> int:
        return self.cfg.time.phase_at(self.tick)

    @property
    def rewarded_colour(self) -> int:
        return COLOURS.index(self.cfg.envs[self.cfg.time.phases[self.phase]].rewarded_colour)

    @property
    def capture_units(self) -> tuple[float, float]:
        """(correct, wrong) battery change of a capture in the current phase's environment."""
        return self.cfg.capture_units(self.cfg.time.phases[self.phase])

    def start_tick(self) -> None:
        """Wandering, moving discs, reactivation and sensing at the start of self.tick."""
        self.advance_targets(self.tick)
        self.options.shove(self.tick, self.robot, self.others)
        self.sense()

    def advance_targets(self, tick: int) -> None:
        """The ColorBots' and discs' part of the start of `tick`: wandering, the discs' step and
        reactivation (once per tick in an arena of several learners, by learner 0's world)."""
        self.options.wander(tick, self.bots)
        self.options.obstacles.move(tick)
        for bot in self.bots:
            if not bot.active and bot.ready_tick <= tick:
                bot.active = True

    def sense(self) -> None:
        """The nearest visible ColorBot and the nearest of each colour at the start of self.tick."""
        self.nearest = None
        self.nearest_of = [None, None, None]
        for bot in self.bots:
            reading = self.robot.sees(bot.x, bot.y, self.cfg) if bot.active else None
            if reading is not None and self.options.obstacles.hides(self.robot.x, self.robot.y, bot.x, bot.y):
                reading = None  # [obstacles]: hidden behind one
            if reading is None:
                continue
            seen = Sighting(bot, *reading)
            if self.nearest is None or seen.distance < self.nearest.distance:
                self.nearest = seen
            best = self.nearest_of[bot.colour]
            if best is None or seen.distance < best.distance:
                self.nearest_of[bot.colour] = seen
        if self.options.dropped(self.tick):  # [noise]: this tick's detection is lost
            self.nearest, self.nearest_of = None, [None, None, None]
        else:  # each colour's reading with its own errors (distance slot 1 + c, bearing 4 + c)
            self.nearest_of = [self.options.perceived(self.tick, seen, 1 + c, 4 + c)
                               for c, seen in enumerate(self.nearest_of)]
            if self.nearest is not None:
                self.nearest = self.nearest_of[self.nearest.bot.colour]

    def observation(self, average_reward: float) -> list[float]:
        """bias, running average reward, 1 - d/range per colour (0 when none is in view) (3.2)."""
        return [1.0, average_reward] + [
            0.0 if seen is None else 1.0 - seen.distance / self.cfg.sensor.range_m for seen in self.nearest_of
        ]

    def collide(self, x0: float, y0: float) -> None:
        """ColorBots are solid: push the robot out of any one it overlaps. Wedged between a ColorBot
        and a wall, it stays where it was, (x0, y0)."""
        contact = 2.0 * self.cfg.physics.body_radius_m
        r = self.robot
        for bot in self.bots:
            dx, dy = r.x - bot.x, r.y - bot.y
            d2 = dx * dx + dy * dy
            if 0.0 < d2 < contact * contact:
                d = math.sqrt(d2)
                r.x, r.y = bot.x + dx / d * contact, bot.y + dy / d * contact
        half_w = self.cfg.arena.width_m / 2 - self.cfg.physics.body_radius_m
        half_l = self.cfg.arena.length_m / 2 - self.cfg.physics.body_radius_m
        inside = (min(max(r.x, -half_w), half_w), min(max(r.y, -half_l), half_l))
        if inside != (r.x, r.y):
            r.x, r.y = inside
            if any((r.x - b.x) * (r.x - b.x) + (r.y - b.y) * (r.y - b.y) < contact * contact for b in self.bots):
                r.x, r.y = x0, y0

    def capture_sighting(self, target: int) -> Sighting | None:
        """What CAPTURE(target) drives to, or None when Alg. 2 l.14's check fails."""
        if self.cfg.actions.capture_rule == "nearest":
            seen = still_there(self.nearest)
            return seen if seen is not None and seen.bot.colour == target else None
        return still_there(self.nearest_of[target])

    def run_action(self, action: int, target: int) -> int:
        """Run one (action, target colour) decision to its end (Alg. 2 l.9-22); returns its ticks.
        `self.outcome` sums its energy terms before the clamp at capacity."""
        self.begin_action(action, target)
        while True:
            ended = self.act()
            over = self.end_tick()
            if not over:
                self.start_tick()
                ended = self.action_done(ended)
            if over or ended:
                return self.finish_action()

    def begin_action(self, action: int, target: int) -> None:
        self.action, self.target, self.action_phase, self.action_ticks = action, target, self.phase, 0
        self.counts[("SEARCH", "CAPTURE")[action]][self.phase] += 1
        self.counts[f"TARGET_{COLOURS[target]}"][self.phase] += 1
        self.current = (action, target)
        self.outcome = 0.0

    def finish_action(self) -> int:
        self.counts[f"TICKS_{('SEARCH', 'CAPTURE')[self.action]}"][self.action_phase] += self.action_ticks
        return self.action_ticks

    def action_done(self, ended: bool) -> bool:
        """Whether the decision is over once the next tick has been sensed: when act said so, or a
        SEARCH with search_ends "after_turn" whose turn left the prioritised colour in the cone."""
        return ended or (self.action == SEARCH and self.cfg.actions.search_ends == "after_turn"
                         and self.nearest_of[self.target] is not None)

    def act(self) -> bool:
        """One tick of the current decision: controller, motion, energy. True when it ended."""
        cfg, a, action, target = self.cfg, self.cfg.actions, self.action, self.target
        self.action_ticks += 1
        ticks = self.action_ticks
        phase = self.phase
        v_left = v_right = 0.0
        x0, y0 = self.robot.x, self.robot.y
        if action == SEARCH:
            if ticks == 1 or a.search_cost_per == "tick":
                self.battery -= a.search_cost_units
                self.outcome -= a.search_cost_units
            if still_there(self.nearest_of[target]) is not None and a.search_ends == "in_view":
                ended = True
            else:
                speed = cfg.motion.search_wheel_speed_cm_s / 100.0
                v_left, v_right = -speed, speed
                ended = ticks >= a.search_timeout_ticks
        else:
            seen = self.capture_sighting(target)
            if seen is None:
                self.battery -= a.capture_penalty_units
                self.outcome -= a.capture_penalty_units
                self.counts["PENALTY"][phase] += 1
                ended = True
            elif seen.distance <= cfg.bots.capture_radius_m:
                correct, wrong = self.capture_units
                gain = correct if target == self.rewarded_colour else wrong
                self.battery = min(cfg.battery.capacity_units, self.battery + gain)
                self.outcome += gain
                seen.bot.active = False
                seen.bot.ready_tick = self.tick + cfg.bots.reactivation_ticks
                self.counts[f"CAPTURED_{COLOURS[target]}"][phase] += 1
                ended = True
            else:
                turn = cfg.motion.steering_gain_cm_s_per_rad / 100.0 * seen.bearing
                forward = cfg.motion.forward_speed_cm_s / 100.0
                v_left, v_right = forward - turn, forward + turn
                ended = ticks >= a.capture_timeout_ticks
        self.robot.drive(cfg, *self.options.wheels(self.tick, v_left, v_right))
        if (self.robot.x, self.robot.y) != (x0, y0):  # only a moving body can run into a ColorBot
            self.collide(x0, y0)
        if self.options.obstacles.on and (self.robot.x, self.robot.y) != (x0, y0):
            self.options.obstacles.collide(self.robot, x0, y0)
        dx, dy = self.robot.x - x0, self.robot.y - y0  # metres driven (blocked, the wheels slip them)
        if self.others and (dx, dy) != (0.0, 0.0) and bumps(cfg, self.robot, self.others):
            self.robot.x, self.robot.y = x0, y0  # [robots]: it would overlap another learner
        if action == CAPTURE:
            cost = a.movement_cost_per_m * math.sqrt(dx * dx + dy * dy)
            self.battery -= cost
            self.outcome -= cost
        if self.battery > 0.0:
            self.phase_battery[phase] += self.battery
        return ended


def still_there(seen: Sighting | None) -> Sighting | None:
    """A sighting of this tick, unless another learner captured its ColorBot earlier in the tick."""
    return seen if seen is not None and seen.bot.active else None


class ActorCriticB(ActorCritic):
    """Model B (3.2): one actor with an action head (logits 0-1) and a target head (logits 2-4)."""

    def __init__(self, genome):
        super().__init__(LAYOUT_B, genome)

    def policy(self, s: list[float], beta: float):
        """(P(action), P(target), actor hidden activations), or None if not finite."""
        logits, hidden = self.actor.forward(s)
        p_action, p_target = softmax(logits[:2], beta), softmax(logits[2:], beta)
        if p_action is None or p_target is None:
            return None
        return p_action, p_target, hidden

    def learn(self, s, action, target, p_action, p_target, hidden, reward, duration_s, s_next) -> bool:
        m = self.meta
        delta, critic_hidden = self.td_error(s, reward, duration_s, s_next)  # eq. 1.4
        if not math.isfinite(delta):
            return False
        self.critic.learn(s, critic_hidden, [delta], m["p1"], m["p2"])  # eq. 1.5
        grads = [delta * ((1.0 if a == action else 0.0) - p_action[a]) for a in range(2)]
        if action == CAPTURE:  # eq. 3.3: the target head learns from captures only
            grads += [delta * ((1.0 if t == target else 0.0) - p_target[t]) for t in range(3)]
        else:
            grads += [0.0, 0.0, 0.0]
        self.actor.learn(s, hidden, grads, m["alpha1"], m["alpha2"])
        return True


def beta_input(cfg: ScenarioBConfig, world: World, average_reward: float) -> float:
    """What the beta schedule's thresholds compare with (learner.beta_input): P of eq. 3.2, the
    normalised performance that eq. 3.2 maps to P, or battery / capacity."""
    if cfg.learner.beta_input == "energy":
        return world.battery / cfg.battery.capacity_units
    normalised = (min(max(average_reward, -0.5), 2.5) + 0.5) / 3.0
    return normalised if cfg.learner.beta_input == "performance_norm" else 0.01 + normalised * 9.99


@dataclass
class ReferenceResult:
    ticks: int
    died: bool
    non_finite: bool
    battery_sum: float
    phase_battery: list[float]
    counts: dict[str, list[int]]
    decisions: list[tuple[int, int, int]]  # (start tick, action, target)
    learned: list[float] | None = None  # the genome with the weights the lifetime ended with


class LearnerB:
    """One learner's side of Alg. 2: its actor-critic, action stream, running average reward, state."""

    def __init__(self, genome, policy_key: int, world: World, recorder=None):
        self.agent = ActorCriticB(genome)
        self.rng = SplitMix64(policy_key)
        self.recorder = recorder
        self.average = 0.0
        self.s = world.observation(self.average)
        self.decisions: list[tuple[int, int, int]] = []
        self.non_finite = False

    def decide(self, world: World) -> tuple[int, int] | None:
        """The next (action, target) (Alg. 2 l.3-8), or None when the policy is not finite."""
        x = beta_input(world.cfg, world, self.average)
        chosen = self.agent.policy(self.s, self.agent.beta(x))
        u_action, u_target = self.rng.uniform(), self.rng.uniform()
        if chosen is None:
            self.non_finite = True
            return None
        self.p_action, self.p_target, self.hidden = chosen
        self.action, self.target = sample(self.p_action, u_action), sample(self.p_target, u_target)
        self.decisions.append((world.tick, self.action, self.target))
        world.counts[self.agent.beta_zone(x)][world.phase] += 1
        if self.recorder is not None:
            self.recorder.decision(world, self.action, self.target, self.p_action + self.p_target, self.agent.beta(x),
                                   self.agent.value(self.s))
        self.before = world.battery
        return self.action, self.target

    def learn(self, world: World, ticks: int) -> bool:
        """Alg. 2 l.26-28 after the decision that just ended; False when not finite."""
        cfg = world.cfg
        energy = world.outcome if cfg.reward.mode == "outcome" else world.battery - self.before
        reward = energy / cfg.reward.energy_scale_units
        self.average += cfg.reward.average_rate * (reward - self.average)
        s_next = world.observation(self.average)
        if not self.agent.learn(self.s, self.action, self.target, self.p_action, self.p_target, self.hidden, reward,
                                action_duration_s(cfg, ticks), s_next):
            self.non_finite = True
            return False
        if self.recorder is not None:
            self.recorder.learned(self.agent.last_delta, reward)
        self.s = s_next
        return True

    def result(self, world: World) -> ReferenceResult:
        return ReferenceResult(world.tick, world.died, self.non_finite, world.battery_sum, world.phase_battery,
                               world.counts, self.decisions, self.agent.genome())


def run_lifetime(cfg: ScenarioBConfig, genome, seed: int, max_ticks: int | None = None, recorder=None) -> ReferenceResult:
    """One Scenario B lifetime (Alg. 2): reference/common.run_lone."""
    return run_lone(World, LearnerB, cfg, genome, seed, max_ticks, recorder)


def run_arena(cfg: ScenarioBConfig, genomes, seed: int, recorder=None) -> list[ReferenceResult]:
    """Several learners sharing one arena ([robots]; sim/arena_b.py): reference/robots.run_arena."""
    return robots.run_arena(World, LearnerB, cfg, genomes, seed, recorder)
