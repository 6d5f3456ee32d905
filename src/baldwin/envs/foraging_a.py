"""`baldwin/ForagingA-v0`: Scenario A as a decision-level Gymnasium environment."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from baldwin import rng
from baldwin.config import ScenarioAConfig
from baldwin.envs import check_reset, env_scenario
from baldwin.envs.episode import episode_end
from baldwin.envs.first_use import WORLD_A
from baldwin.envs.render import ArenaRendering, targets_a
from baldwin.sim import scenario_a
from baldwin.simulate import MAX_SEED


class ForagingAEnv(ArenaRendering, gym.Env):
    """Energy-survival foraging (thesis 2.1.1) on the same physics code as the evolution kernels.

    One `step` is one durative action, run to its end tick by tick exactly as in a kernel lifetime.

    ## Action space
    `Discrete(3)`: 0 SEARCH (rotate about 10 degrees over 2 ticks), 1 WAIT (stop up to 20 ticks, ends
    when a battery comes into view), 2 CAPTURE (drive to the nearest visible pack; a penalty if none).

    ## Observation space
    `Box(0, 1, (3,), float64)`: the Model A state (3.1) — bias (always 1.0), battery / capacity,
    distance to the nearest battery in the +-15 degree cone / sensor range (1.0 when none).

    ## Rewards
    The battery change over the action divided by `reward.energy_scale_units` — the same signal the
    evolved learner's critic receives (docs/assumptions.md, A-reward).

    ## Episode end
    `terminated` when the battery is empty; `truncated` at `time.lifetime_ticks` (43,200 ticks =
    6 h), where a TD learner should still bootstrap.

    ## Info
    `duration_s` and `ticks` of the action, `tick` (ticks elapsed), `battery` (units), `phase`
    (index), `env` (ENV1 / ENV2), `captured` and `penalty` (this action), `battery_sum` (sum of
    the battery over the ticks lived, units: eq. 2.1/2.2's mean is battery_sum / (tick * capacity)).
    At the end of the life also `survived`, `fitness` (eq. 2.1/2.2), `mean_energy` and `lifetime`,
    the record `baldwin simulate --json` prints (per-phase counts; envs/episode.py).

    ## Rendering
    `render_mode="rgb_array"`: `render()` returns a uint8 frame of the arena (envs/render.py).
    No `"human"` mode: write frames to a file, or replay a trace (`baldwin replay`).

    ## Arguments
    `scenario`: a built-in id or a TOML path (default "a"), or a `ScenarioAConfig`
    (`gym.make("baldwin/ForagingA-v0", scenario="my.toml")`); `render_mode`: None or "rgb_array";
    `phases` (e.g. `["ENV2", "ENV1"]`) and `phase_ticks`: another schedule of the same world, these
    phases of `phase_ticks` each (the lifetime their sum), or, without `phase_ticks`, splitting the
    lifetime; `phase_ticks` alone keeps the phases at that length.
    """

    frame_targets = staticmethod(targets_a)

    def __init__(self, scenario: str | ScenarioAConfig = "a", render_mode: str | None = None,
                 phases: list[str] | None = None, phase_ticks: int | None = None):
        self._set_render_mode(render_mode)
        self.cfg = env_scenario(scenario, "a", ScenarioAConfig, phases, phase_ticks)
        self._params = scenario_a.params_a(self.cfg)
        self.action_space = spaces.Discrete(scenario_a.N_ACTIONS)
        self.observation_space = spaces.Box(
            low=np.zeros(3), high=np.ones(3), dtype=np.float64
        )
        self._worlds: np.ndarray | None = None
        WORLD_A.prepare()

    def _observation(self) -> np.ndarray:
        s = np.empty(3)
        WORLD_A.observe(self._worlds[0], self._params[0], s)
        return s

    def _info(self, ticks: int = 0, captured: int = 0, penalty: int = 0) -> dict[str, Any]:
        w = self._worlds[0]
        return {
            "duration_s": ticks * self.cfg.time.tick_s,
            "ticks": ticks,
            "tick": int(w["tick"]),
            "battery": float(w["battery"]),
            "phase": int(w["phase"]),
            "env": self.cfg.time.phases[int(w["phase"])],
            "captured": captured,
            "penalty": penalty,
            "battery_sum": float(w["battery_sum"]),
        }

    def _totals(self) -> tuple[int, int]:
        counts = self._worlds[0]["counts"]
        return int(counts[:, scenario_a.COUNT_CAPTURED].sum()), int(counts[:, scenario_a.COUNT_PENALTY].sum())

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        seed = check_reset(seed, options)
        super().reset(seed=seed)
        sim_seed = seed if seed is not None else int(self.np_random.integers(0, MAX_SEED))
        key = rng.stream_key(sim_seed, rng.STREAM_ARENA)
        WORLD_A.poll()
        self._worlds = WORLD_A.start(self._params, np.uint64(key))
        return self._observation(), self._info()

    def step(self, action):
        if self._worlds is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be 0, 1 or 2 (SEARCH, WAIT, CAPTURE), got {action!r}")
        w = self._worlds[0]
        if w["died"] or w["tick"] >= self.cfg.time.lifetime_ticks:
            raise RuntimeError("the episode is over: call reset()")
        before = float(w["battery"])
        captured_before, penalties_before = self._totals()
        WORLD_A.poll()
        ticks = WORLD_A.step(self._worlds, self._params, int(action))
        captured, penalties = self._totals()
        w = self._worlds[0]
        reward = WORLD_A.reward(self._params[0], before, float(w["battery"]), ticks)
        terminated, truncated, end = episode_end(self.cfg, w)
        info = self._info(ticks, captured - captured_before, penalties - penalties_before)
        info.update(end)
        return self._observation(), reward, terminated, truncated, info
