"""Reference Scenario A lifetime: plain Python, one object per thing, written for reading.

Same semantics as the compiled kernel (sim/scenario_a.py, sim/lifetime_a.py), written independently:
the robot senses like ARGoS's range-and-bearing sensor (centre-to-centre range, bearing from atan2
in the robot frame) and applies the +-15 degree cone to the bearing; the kernel uses dot products.
Where both evaluate the same formula they do so in the same order, so whole lifetimes agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from baldwin import rng
from baldwin.config import ScenarioAConfig
from baldwin.evolve.genome import LAYOUT_A, MAX_HIDDEN

SEARCH, WAIT, CAPTURE = 0, 1, 2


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


@dataclass
class Pack:
    x: float
    y: float
    env: str
    active: bool = False
    ready_tick: int = 0


@dataclass
class Robot:
    x: float
    y: float
    heading: float
    last_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # vx, vy, w of the previous tick


@dataclass
class Sighting:
    pack: Pack
    distance: float
    bearing: float


class World:
    """The arena, the packs, the robot and the environment schedule of one simulation seed."""

    def __init__(self, cfg: ScenarioAConfig, seed: int):
        self.cfg = cfg
        arena = SplitMix64(rng.stream_key(seed, rng.STREAM_ARENA))
        half_w, half_l = cfg.arena.width_m / 2, cfg.arena.length_m / 2
        jitter = cfg.packs.position_jitter_m
        self.packs = []
        for spot in cfg.packs.layout:
            x = spot.x_m + (2.0 * arena.uniform() - 1.0) * jitter
            y = spot.y_m + (2.0 * arena.uniform() - 1.0) * jitter
            self.packs.append(Pack(min(max(x, -half_w), half_w), min(max(y, -half_l), half_l), spot.env))
        margin = cfg.physics.body_radius_m + cfg.start.wall_margin_m
        x_lo, x_hi = -half_w + margin, half_w - margin
        y_lo, y_hi = -half_l + margin, half_l - margin
        x = x_lo + arena.uniform() * (x_hi - x_lo)
        y = y_lo + arena.uniform() * (y_hi - y_lo)
        heading = (2.0 * arena.uniform() - 1.0) * math.pi
        self.robot = Robot(x, y, heading)
        self.battery = cfg.battery.initial_fraction * cfg.battery.capacity_units
        self.tick = 0
        self.phase = -1
        self.env = ""
        self.died = False
        self.battery_sum = 0.0
        n_phases = len(cfg.time.phases)
        self.counts = {name: [0] * n_phases for name in ("SEARCH", "WAIT", "CAPTURE", "CAPTURED", "PENALTY")}
        self.start_tick()

    # --- sensing ---------------------------------------------------------------------------

    def rab_reading(self, pack: Pack) -> tuple[float, float] | None:
        """(range, bearing) as ARGoS's RAB sensor reports an active emitter, or None out of range."""
        dx, dy = pack.x - self.robot.x, pack.y - self.robot.y
        distance = math.sqrt(dx * dx + dy * dy)
        if distance >= self.cfg.sensor.range_m:
            return None
        return distance, wrap_angle(math.atan2(dy, dx) - self.robot.heading)

    def nearest_visible(self) -> Sighting | None:
        cone = math.radians(self.cfg.sensor.cone_half_angle_deg)
        best = None
        for pack in self.packs:
            if not pack.active:
                continue
            reading = self.rab_reading(pack)
            if reading is None or abs(reading[1]) > cone:
                continue
            if best is None or reading[0] < best.distance:
                best = Sighting(pack, *reading)
        return best

    def start_tick(self) -> None:
        """Phase switch, reactivation and sensing at the start of self.tick."""
        phase = self.tick // self.cfg.time.phase_ticks
        if phase != self.phase:
            self.phase = phase
            self.env = self.cfg.time.phases[phase]
            for pack in self.packs:
                pack.active = pack.env == self.env
                pack.ready_tick = 0
        for pack in self.packs:
            if not pack.active and pack.env == self.env and pack.ready_tick <= self.tick:
                pack.active = True
        self.sighting = self.nearest_visible()

    def observation(self) -> list[float]:
        distance = 1.0 if self.sighting is None else self.sighting.distance / self.cfg.sensor.range_m
        return [1.0, self.battery / self.cfg.battery.capacity_units, distance]

    # --- motion ----------------------------------------------------------------------------

    def drive(self, v_left: float, v_right: float) -> float:
        """One tick of the golden ARGoS update; returns the distance the body moved."""
        cfg = self.cfg
        h = cfg.time.tick_s / cfg.physics.substeps_per_tick
        late = (cfg.physics.substeps_per_tick - 1) * h
        wheel_base = float(np.float32(cfg.physics.wheel_base_m))  # ARGoS keeps it as a float32
        r = self.robot
        v = (v_right + v_left) * 0.5
        w = (v_right - v_left) / wheel_base
        vx, vy = v * math.cos(r.heading), v * math.sin(r.heading)
        pvx, pvy, pw = r.last_velocity
        x = r.x + h * pvx + late * vx
        y = r.y + h * pvy + late * vy
        if pw != 0.0 or w != 0.0:
            r.heading = wrap_angle(r.heading + h * pw + late * w)
        r.last_velocity = (vx, vy, w)
        half_w = cfg.arena.width_m / 2 - cfg.physics.body_radius_m
        half_l = cfg.arena.length_m / 2 - cfg.physics.body_radius_m
        x, y = min(max(x, -half_w), half_w), min(max(y, -half_l), half_l)
        moved = math.sqrt((x - r.x) * (x - r.x) + (y - r.y) * (y - r.y))
        r.x, r.y = x, y
        return moved

    # --- actions (Alg. 1 phase 2) ----------------------------------------------------------

    def run_action(self, action: int) -> int:
        """Run one action to its end; returns its duration in ticks."""
        cfg, a = self.cfg, self.cfg.actions
        self.counts[("SEARCH", "WAIT", "CAPTURE")[action]][self.phase] += 1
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
            moved = self.drive(v_left, v_right)
            if action == CAPTURE:
                self.battery -= env.movement_cost_per_m * moved
            self.tick += 1
            if self.battery <= 0.0:
                self.battery = 0.0
                self.died = True
                return ticks
            self.battery_sum += self.battery
            if self.tick >= cfg.time.lifetime_ticks:
                return ticks
            self.start_tick()
            if ended:
                return ticks

    @property
    def over(self) -> bool:
        return self.died or self.tick >= self.cfg.time.lifetime_ticks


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


@dataclass
class ActorCriticA:
    """Model A (3.1) built from a genome row."""

    genome: list[float]
    actor: TanhNet = field(init=False)
    critic: TanhNet = field(init=False)

    def __post_init__(self):
        blocks = {b.name: self.genome[LAYOUT_A.slices[b.name]] for b in LAYOUT_A.blocks}
        n_s, n_a, h = LAYOUT_A.n_state, LAYOUT_A.n_actor_out, MAX_HIDDEN
        rows = lambda v, n: [list(v[i * n : (i + 1) * n]) for i in range(len(v) // n)]  # noqa: E731
        self.meta = {b.name: float(blocks[b.name][0]) for b in LAYOUT_A.blocks[:12]}
        self.actor = TanhNet(rows(blocks["actor_linear"], n_s), rows(blocks["actor_w1"], n_s), rows(blocks["actor_w2"], h), int(self.meta["actor_hidden"]))
        self.critic = TanhNet([list(blocks["critic_linear"])], rows(blocks["critic_w1"], n_s), [list(blocks["critic_w2"])], int(self.meta["critic_hidden"]))
        assert n_a == 3

    def beta(self, energy: float) -> float:
        m = self.meta
        if energy <= m["en1"]:
            return m["beta1"] + (m["beta2"] - m["beta1"]) * (energy / m["en1"])
        if energy <= m["en2"]:
            return m["beta2"] + (m["beta3"] - m["beta2"]) * ((energy - m["en1"]) / (m["en2"] - m["en1"]))
        return m["beta3"]

    def policy(self, s: list[float]) -> tuple[list[float], list[float]] | None:
        """(P(a|s), actor hidden activations), or None if not finite (eq. 3.1)."""
        logits, hidden = self.actor.forward(s)
        beta = self.beta(s[1])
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
        return [e / total for e in exps], hidden

    def learn(self, s, action, probs, hidden, reward, duration_s, s_next) -> bool:
        m = self.meta
        v_next = self.critic.forward(s_next)[0][0]
        (v,), critic_hidden = self.critic.forward(s)
        delta = reward + math.pow(m["gamma"], duration_s) * v_next - v  # eq. 1.4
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


def run_lifetime(cfg: ScenarioAConfig, genome, seed: int, max_ticks: int | None = None) -> ReferenceResult:
    """One Scenario A lifetime (Alg. 1). `max_ticks` shortens the life (for benchmarks)."""
    if max_ticks is not None:
        cfg = cfg.model_copy(update={"time": cfg.time.model_copy(update={"lifetime_ticks": max_ticks})})
    world = World(cfg, seed)
    agent = ActorCriticA([float(v) for v in genome])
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
        action, cumulative = 2, 0.0
        for a in range(2):
            cumulative += probs[a]
            if u < cumulative:
                action = a
                break
        decisions.append((world.tick, action))
        before = world.battery
        ticks = world.run_action(action)
        if world.over:
            break
        s_next = world.observation()
        reward = (world.battery - before) / cfg.reward.energy_scale_units
        if not agent.learn(s, action, probs, hidden, reward, ticks / cfg.time.ticks_per_second, s_next):
            non_finite = True
            break
        s = s_next
    return ReferenceResult(world.tick, world.died, non_finite, world.battery_sum, world.battery, world.counts, decisions)
