"""Reference pieces both scenarios use: the random stream, the robot's motion and sensing, and the
actor-critic's networks and softmax, in plain Python."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baldwin import rng
from baldwin.config.genome import MAX_HIDDEN, N_META, GenomeLayout


class SplitMix64:
    """The stream of rng.py, one draw at a time."""

    def __init__(self, key: int):
        self.state = key

    def uniform(self) -> float:
        self.state = (self.state + rng.GOLDEN_GAMMA) & rng.MASK64
        return (rng.mix64(self.state) >> 11) * rng.UNIT_53


def wrap_angle(a: float) -> float:
    """Angle in (-pi, pi], as ARGoS reports yaw and bearing."""
    while a > math.pi:
        a -= 2.0 * math.pi
    while a <= -math.pi:
        a += 2.0 * math.pi
    return a


def bounce_inside(x: float, y: float, h: float, x_max: float, y_max: float) -> tuple[float, float, float]:
    """A walker that stepped to (x, y) with heading h: mirrored back inside [-x_max, x_max] x
    [-y_max, y_max] at the wall it crossed (position and heading), then clamped."""
    if abs(x) > x_max:
        x = math.copysign(2.0 * x_max, x) - x
        h = wrap_angle(math.pi - h)
    if abs(y) > y_max:
        y = math.copysign(2.0 * y_max, y) - y
        h = wrap_angle(-h)
    return min(max(x, -x_max), x_max), min(max(y, -y_max), y_max), h


@dataclass
class Robot:
    """A foot-bot: pose, and the body velocity of its previous tick (the ARGoS one-substep lag)."""

    x: float
    y: float
    heading: float
    last_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # vx, vy, w

    def drive(self, cfg, v_left: float, v_right: float) -> float:
        """One tick of the golden ARGoS update (walls stop the body); returns the distance moved."""
        h = cfg.time.tick_s / cfg.physics.substeps_per_tick
        late = (cfg.physics.substeps_per_tick - 1) * h
        wheel_base = float(np.float32(cfg.physics.wheel_base_m))  # ARGoS keeps it as a float32
        v = (v_right + v_left) * 0.5
        w = (v_right - v_left) / wheel_base
        vx, vy = v * math.cos(self.heading), v * math.sin(self.heading)
        pvx, pvy, pw = self.last_velocity
        x = self.x + h * pvx + late * vx
        y = self.y + h * pvy + late * vy
        if pw != 0.0 or w != 0.0:
            self.heading = wrap_angle(self.heading + h * pw + late * w)
        self.last_velocity = (vx, vy, w)
        half_w = cfg.arena.width_m / 2 - cfg.physics.body_radius_m
        half_l = cfg.arena.length_m / 2 - cfg.physics.body_radius_m
        x, y = min(max(x, -half_w), half_w), min(max(y, -half_l), half_l)
        moved = math.sqrt((x - self.x) * (x - self.x) + (y - self.y) * (y - self.y))
        self.x, self.y = x, y
        return moved

    def rab_reading(self, x: float, y: float, range_m: float) -> tuple[float, float] | None:
        """(range, bearing) as ARGoS's RAB sensor reports an emitter at (x, y), or None out of range."""
        dx, dy = x - self.x, y - self.y
        distance = math.sqrt(dx * dx + dy * dy)
        if distance >= range_m:
            return None
        return distance, wrap_angle(math.atan2(dy, dx) - self.heading)

    def sees(self, x: float, y: float, cfg) -> tuple[float, float] | None:
        """The RAB reading of (x, y) if it lies in the forward cone (2.2.1), else None."""
        reading = self.rab_reading(x, y, cfg.sensor.range_m)
        if reading is None or abs(reading[1]) > math.radians(cfg.sensor.cone_half_angle_deg):
            return None
        return reading


class LifetimeClock:
    """The tick counter, battery bookkeeping and end of a life, shared by both reference worlds."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.tick = 0
        self.died = False
        self.battery = cfg.battery.initial_fraction * cfg.battery.capacity_units
        self.battery_sum = 0.0
        self.recorder = None
        """Anything with `tick(world)`: told after every tick (simulate/trace.py records lifetimes)."""

    def open_world(self, options, arena: list | None) -> None:
        """Take this seed's options and sense the first tick. In an arena of several learners, the
        arena's discs are shared (moved once a tick for every learner, as its targets are)."""
        self.options = options
        self.others: list = []  # the other learners' bodies, in an arena of several
        if arena:
            self.options.obstacles = arena[0].options.obstacles
            self.sense()
        else:
            self.start_tick()

    def end_tick(self) -> bool:
        """Close the tick; True when the life is over (battery empty, or the last tick)."""
        self.tick += 1
        over = self.battery <= 0.0
        if over:
            self.battery = 0.0
            self.died = True
        else:
            self.battery_sum += self.battery
        if self.recorder is not None:
            self.recorder.tick(self)
        return over or self.tick >= self.cfg.time.lifetime_ticks

    @property
    def over(self) -> bool:
        return self.died or self.tick >= self.cfg.time.lifetime_ticks


def action_duration_s(cfg, ticks: int) -> float:
    """Delta t of eq. 1.4 for an action that ran `ticks` ticks (reward.action_duration)."""
    counted = ticks - 1 if cfg.reward.action_duration == "step_counter" else ticks
    return counted / cfg.time.ticks_per_second


def start_pose(arena: SplitMix64, half_width: float, half_length: float) -> Robot:
    """Position uniform in the centred rectangle, heading uniform (drawn x, y, heading)."""
    x = -half_width + arena.uniform() * (2 * half_width)
    y = -half_length + arena.uniform() * (2 * half_length)
    return Robot(x, y, (2.0 * arena.uniform() - 1.0) * math.pi)


TANH_P = (-9.64399179425052238628e-1, -9.92877231001918586564e1, -1.61468768441708447952e3)
TANH_Q = (1.12811678491632931402e2, 2.23548839060100448583e3, 4.84406305325125486048e3)


def tanh(x: float) -> float:
    """The project's tanh (learn/network.py): Cephes' rational form near 0, else via one exp."""
    if -0.625 < x < 0.625:
        z = x * x
        p, q = TANH_P, TANH_Q
        return x + x * z * ((p[0] * z + p[1]) * z + p[2]) / (((z + q[0]) * z + q[1]) * z + q[2])
    try:
        return 1.0 - 2.0 / (math.exp(2.0 * x) + 1.0)
    except OverflowError:  # exp(2x) > max float: the kernel gets 2 / inf = 0
        return 1.0


def dot(a, b) -> float:
    total = 0.0
    for x, y in zip(a, b):
        total += x * y
    return total


class TanhNet:
    """Linear map, or one tanh hidden layer (3.1); weights as nested lists."""

    def __init__(self, linear, w1, w2, n_hidden: int):
        self.n_hidden = n_hidden
        self.linear = [list(row) for row in linear]
        self.w1 = [list(row) for row in w1]
        self.w2 = [list(row) for row in w2]

    def forward(self, s: list[float]) -> tuple[list[float], list[float]]:
        """(outputs, hidden activations)."""
        if self.n_hidden == 0:
            return [dot(row, s) for row in self.linear], []
        hidden = [tanh(dot(self.w1[j], s)) for j in range(self.n_hidden)]
        return [dot(row[: self.n_hidden], hidden) for row in self.w2], hidden

    def learn(self, s, hidden, grads, lr_hidden: float, lr_out: float) -> None:
        """Gradient step raising outputs . grads; back-propagation through tanh (3.1.1)."""
        if self.n_hidden == 0:
            for row, g in zip(self.linear, grads):
                for i in range(len(s)):
                    row[i] += lr_out * g * s[i]
            return
        for j in range(self.n_hidden):
            back = 0.0
            for o, g in enumerate(grads):
                back += g * self.w2[o][j]
            back = back * (1.0 - hidden[j] * hidden[j])
            for o, g in enumerate(grads):
                self.w2[o][j] += lr_out * g * hidden[j]
            for i in range(len(s)):
                self.w1[j][i] += lr_hidden * back * s[i]


class ActorCritic:
    """The genome's meta-genes, actor and critic (3.1, 3.2), and the TD error of eq. 1.4."""

    def __init__(self, layout: GenomeLayout, genome):
        genome = [float(v) for v in genome]
        self.born = genome
        block = {b.name: genome[layout.slices[b.name]] for b in layout.blocks}
        n_s = layout.n_state
        rows = lambda v, n: [list(v[i * n : (i + 1) * n]) for i in range(len(v) // n)]  # noqa: E731
        self.meta = {b.name: block[b.name][0] for b in layout.blocks[:N_META]}
        self.actor = TanhNet(rows(block["actor_linear"], n_s), rows(block["actor_w1"], n_s),
                             rows(block["actor_w2"], MAX_HIDDEN), int(self.meta["actor_hidden"]))
        self.critic = TanhNet([block["critic_linear"]], rows(block["critic_w1"], n_s), [block["critic_w2"]],
                              int(self.meta["critic_hidden"]))

    def genome(self) -> list[float]:
        """The genome with the weights as they are now: the meta-genes as born, then the actor's and
        the critic's blocks in genome order (what a lifetime learned)."""
        flat = lambda rows: [v for row in rows for v in row]  # noqa: E731
        return (self.born[:N_META] + flat(self.actor.linear) + flat(self.actor.w1) + flat(self.actor.w2)
                + flat(self.critic.linear) + flat(self.critic.w1) + flat(self.critic.w2))

    def beta(self, x: float) -> float:
        """beta1 at 0, beta2 at en1, beta3 from en2, linear in between (3.1.1, 3.2)."""
        m = self.meta
        if x <= m["en1"]:
            return m["beta1"] + (m["beta2"] - m["beta1"]) * (x / m["en1"])
        if x <= m["en2"]:
            return m["beta2"] + (m["beta3"] - m["beta2"]) * ((x - m["en1"]) / (m["en2"] - m["en1"]))
        return m["beta3"]

    def beta_zone(self, x: float) -> str:
        """The counter of the schedule's segment x falls in: up to en1, up to en2, above."""
        zone = 0 if x <= self.meta["en1"] else 1 if x <= self.meta["en2"] else 2
        return ("BETA_BELOW_EN1", "BETA_EN1_EN2", "BETA_ABOVE_EN2")[zone]

    def value(self, s) -> float:
        """V(s) with the current weights."""
        return self.critic.forward(s)[0][0]

    def td_error(self, s, reward, duration_s, s_next) -> tuple[float, list[float]]:
        """(delta = r + gamma^dt V(s') - V(s), critic activations at s) with the current weights."""
        v_next = self.critic.forward(s_next)[0][0]
        (v,), critic_hidden = self.critic.forward(s)
        self.last_delta = reward + math.pow(self.meta["gamma"], duration_s) * v_next - v
        return self.last_delta, critic_hidden


def softmax(logits: list[float], beta: float) -> list[float] | None:
    """exp(beta P_a) / sum_j exp(beta P_j), shifted by the max (eq. 3.1); None if not finite."""
    scaled = [beta * p for p in logits]
    top = -math.inf
    for z in scaled:
        if z > top:
            top = z
    exps = [math.exp(z - top) for z in scaled]
    total = 0.0
    for e in exps:
        total += e
    if not (total >= 1.0 and total < math.inf):
        return None
    inverse = 1.0 / total
    return [e * inverse for e in exps]


def sample(probs: list[float], u: float) -> int:
    """The first action whose cumulative probability exceeds u."""
    cumulative = 0.0
    for a in range(len(probs) - 1):
        cumulative += probs[a]
        if u < cumulative:
            return a
    return len(probs) - 1


def run_lone(world_type, learner_type, cfg, genome, seed: int, max_ticks: int | None = None, recorder=None):
    """One lifetime of a lone learner in either world (Alg. 1 / Alg. 2). `max_ticks` shortens the life
    (for benchmarks); a `recorder` (simulate/trace.py) is told every tick and every decision."""
    if max_ticks is not None:
        cfg = cfg.model_copy(update={"time": cfg.time.model_copy(update={"lifetime_ticks": max_ticks})})
    world = world_type(cfg, seed)
    world.recorder = recorder
    learner = learner_type(genome, rng.stream_key(seed, rng.STREAM_POLICY), world, recorder)
    while True:
        chosen = learner.decide(world)
        if chosen is None:
            break
        ticks = world.run_action(*chosen)
        if world.over or not learner.learn(world, ticks):
            break
    return learner.result(world)
