"""`baldwin/ColorsB-v0`: Scenario B as a decision-level Gymnasium environment."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from baldwin import rng
from baldwin.config import COLOURS, ScenarioBConfig
from baldwin.envs import check_reset, env_scenario
from baldwin.envs.episode import episode_end
from baldwin.envs.first_use import WORLD_B
from baldwin.envs.render import ArenaRendering, targets_b
from baldwin.sim import scenario_b
from baldwin.simulate import MAX_SEED


class ColorsBEnv(ArenaRendering, gym.Env):
    """Multi-colour contextual task (thesis 2.1.2) on the same physics code as the evolution kernels.

    One `step` is one (action, target colour) decision of Algorithm 2, run to its end tick by tick
    exactly as in a kernel lifetime.

    ## Action space
    `MultiDiscrete([2, 3])`: the action head (0 SEARCH: rotate until the target colour is in view,
    1 CAPTURE: drive to the ColorBot of the target colour in view, else a penalty; with
    `actions.capture_rule = "nearest"` only when the nearest ColorBot in view has that colour)
    and the target head (0 YELLOW, 1 RED, 2 GREEN).

    ## Observation space
    `Box(5,) float64`: the Model B state (3.2) — bias 1.0, the running average of the rewards,
    and for each colour 1 - distance / range of the nearest ColorBot of that colour in the ±15°
    cone (0 when none).

    ## Rewards
    The decision's energy divided by `reward.energy_scale_units`, the signal the evolved learner's
    critic receives (`reward.mode`: the energy terms unclamped, or the battery change); the running average in the observation uses
    `reward.average_rate` (docs/assumptions.md, B-reward and B-average).

    ## Episode end
    `terminated` when the battery is empty; `truncated` at `time.lifetime_ticks` (43,200 ticks).

    ## Info
    `duration_s`, `ticks`, `tick`, `battery` (units), `phase`, `env` (TYPE1-3) and `rewarded_colour`
    after the step, `captured` (colour name or None), `correct` (whether it was the rewarded colour
    of the capture tick's phase), `penalty` (bool). At the end of the life also `survived`, `fitness`
    (eq. 2.3/2.4), `mean_energy`, `lifetime` (the record `baldwin simulate --json` prints: per-phase
    actions, targets, captures, penalties, score) and `phase_battery_sum` (units per phase).

    ## Rendering
    `render_mode="rgb_array"`: `render()` returns a uint8 frame of the arena (envs/render.py).

    ## Arguments
    `scenario`: a built-in id or a TOML path (default "b"), or a `ScenarioBConfig`;
    `render_mode`: None or "rgb_array"; `phases` (e.g. `["TYPE2", "TYPE1"]`) and `phase_ticks`:
    another schedule, as in ForagingAEnv.
    """

    frame_targets = staticmethod(targets_b)

    def __init__(self, scenario: str | ScenarioBConfig = "b", render_mode: str | None = None,
                 phases: list[str] | None = None, phase_ticks: int | None = None):
        self._set_render_mode(render_mode)
        self.cfg = env_scenario(scenario, "b", ScenarioBConfig, phases, phase_ticks)
        self._params = scenario_b.params_b(self.cfg)
        self.action_space = spaces.MultiDiscrete([len(scenario_b.ACTION_NAMES), len(COLOURS)])
        bound = self._reward_bound()
        low = np.array([0.0, -bound, 0.0, 0.0, 0.0])
        high = np.array([1.0, bound, 1.0, 1.0, 1.0])
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float64)
        self._worlds: np.ndarray | None = None
        self._average = 0.0
        WORLD_B.prepare()

    def _reward_bound(self) -> float:
        """A bound on |reward| of one decision, hence on its running average."""
        cfg, a = self.cfg, self.cfg.actions
        longest_drive_m = a.capture_timeout_ticks * cfg.time.tick_s * cfg.motion.forward_speed_cm_s / 100.0 * 1.5
        searches = a.search_timeout_ticks if a.search_cost_per == "tick" else 1
        energy = max(a.search_cost_units * searches + a.capture_penalty_units + abs(correct)
                     + abs(wrong) + a.movement_cost_per_m * longest_drive_m
                     for correct, wrong in map(cfg.capture_units, cfg.envs))
        return energy / cfg.reward.energy_scale_units

    def _observation(self) -> np.ndarray:
        s = np.empty(5)
        WORLD_B.observe(self._worlds[0], self._params[0], self._average, s)
        return s

    def _rewarded(self, phase: int) -> str:
        return self.cfg.envs[self.cfg.time.phases[phase]].rewarded_colour

    def _info(self, ticks: int = 0, captured: tuple[int, int] | None = None, penalty: bool = False) -> dict[str, Any]:
        """`captured` is (phase of the capture tick, colour): a capture on a phase's last tick counts there."""
        w = self._worlds[0]
        env = self.cfg.time.phases[int(w["phase"])]
        return {
            "duration_s": ticks * self.cfg.time.tick_s,
            "ticks": ticks,
            "tick": int(w["tick"]),
            "battery": float(w["battery"]),
            "phase": int(w["phase"]),
            "env": env,
            "rewarded_colour": self._rewarded(int(w["phase"])),
            "captured": None if captured is None else COLOURS[captured[1]],
            "correct": None if captured is None else COLOURS[captured[1]] == self._rewarded(captured[0]),
            "penalty": penalty,
        }

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        seed = check_reset(seed, options)
        super().reset(seed=seed)
        sim_seed = seed if seed is not None else int(self.np_random.integers(0, MAX_SEED))
        WORLD_B.poll()
        self._worlds = WORLD_B.start(self._params, np.uint64(rng.stream_key(sim_seed, rng.STREAM_ARENA)))
        self._average = 0.0
        return self._observation(), self._info()

    def step(self, action):
        if self._worlds is None:
            raise RuntimeError("call reset() before step()")
        chosen = np.asarray(action) if action is not None else np.empty(0)
        if chosen.dtype.kind not in "iu" or not self.action_space.contains(chosen.astype(np.int64)):
            raise ValueError(f"action must be two integers [action 0-1, target colour 0-2], got {action!r}")
        act, target = (int(a) for a in chosen)
        w = self._worlds[0]
        if w["died"] or w["tick"] >= self.cfg.time.lifetime_ticks:
            raise RuntimeError("the episode is over: call reset()")
        before = float(w["battery"])
        counts_before = w["counts"].copy()
        WORLD_B.poll()
        ticks = WORLD_B.step(self._worlds, self._params, act, target)
        w = self._worlds[0]
        gained = w["counts"] - counts_before
        first = scenario_b.COUNT_CAPTURED
        hits = np.argwhere(gained[:, first : first + len(COLOURS)] > 0)
        captured = (int(hits[0][0]), int(hits[0][1])) if len(hits) else None
        energy = float(w["energy_flow"]) if self.cfg.reward.mode == "outcome" else float(w["battery"]) - before
        reward = energy / self.cfg.reward.energy_scale_units
        self._average += self.cfg.reward.average_rate * (reward - self._average)
        terminated, truncated, end = episode_end(self.cfg, w)
        info = self._info(ticks, captured, bool(gained[:, scenario_b.COUNT_PENALTY].any()))
        info.update(end)
        return self._observation(), reward, terminated, truncated, info
