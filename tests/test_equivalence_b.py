"""The compiled Scenario B kernel against the independent plain-Python reference, whole lifetimes."""

from __future__ import annotations

import numpy as np
import pytest

from baldwin import rng
from baldwin.evolve import genome as g
from baldwin.evolve.genome import LAYOUT_B
from baldwin.reference.scenario_b import run_lifetime
from baldwin.sim.scenario_b import COUNT_NAMES
from baldwin.simulate import decision_log
from conftest import scenario_with


def assert_same_lifetime(cfg, genome, seed):
    kernel = decision_log(cfg, genome, seed)
    ref = run_lifetime(cfg, genome, seed)
    assert kernel["decisions"].tolist() == [list(d) for d in ref.decisions]
    assert (kernel["ticks"], kernel["died"], kernel["non_finite"]) == (ref.ticks, ref.died, ref.non_finite)
    assert abs(kernel["battery_sum"] - ref.battery_sum) <= 1e-9 * max(1.0, ref.battery_sum)
    assert np.allclose(kernel["phase_battery"], ref.phase_battery, rtol=1e-12, atol=1e-9)
    for column, name in enumerate(COUNT_NAMES):
        assert kernel["counts"][:, column].tolist() == ref.counts[name], name
    return kernel


RANDOM = LAYOUT_B.random(rng.derive_key("equivalence-b", 1), 30)


def test_random_genomes_whole_lifetimes(cfg_b):
    for i, genome in enumerate(RANDOM):
        assert_same_lifetime(cfg_b, genome, seed=2000 + i)


def good_forager(seed: int) -> np.ndarray:
    """A hand-made linear genome that captures whatever it sees and learns slowly: long lives."""
    genome = LAYOUT_B.random(rng.derive_key("forager", seed), 1)[0]
    genome[[g.ALPHA1, g.ALPHA2, g.P1, g.P2]] = 0.05
    genome[[g.ACTOR_HIDDEN, g.CRITIC_HIDDEN]] = 0
    linear = np.zeros((5, 5))
    linear[1, 2:] = 0.5  # CAPTURE when a ColorBot is close
    linear[0, 0] = 0.2  # else SEARCH
    linear[2:, 2:] = 0.5 * np.eye(3)  # target the colour in view
    genome[LAYOUT_B.slices["actor_linear"]] = linear.ravel()
    return LAYOUT_B.check(genome)


@pytest.mark.parametrize("seed", [1, 2])
def test_long_lifetimes_cross_the_phase_switches(seed):
    cfg = scenario_with("b", **{"time.lifetime_ticks": 6000, "time.phase_ticks": 2000})
    kernel = assert_same_lifetime(cfg, good_forager(seed), seed)
    assert kernel["ticks"] > 2000  # reached the second phase at least


READINGS = [  # every alternative reading of docs/assumptions.md, one at a time
    {"learner.beta_input": "performance"},
    {"learner.beta_input": "performance_norm"},
    {"learner.beta_input": "energy"},
    {"actions.capture_rule": "nearest"},
    {"actions.capture_rule": "target"},
    {"reward.mode": "battery"},
    {"reward.mode": "outcome"},
    {"actions.search_cost_per": "tick"},
    {"actions.search_ends": "after_turn"},
    {"reward.action_duration": "step_counter"},
    {"bots.random_positions": {"min_spacing_m": 0.5, "wall_clearance_m": 0.25, "max_attempts": 1000}},
    {"bots.random_positions": {"min_spacing_m": 1.2, "wall_clearance_m": 0.25, "max_attempts": 2}},  # fallback
]
MOVING_DISCS = [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.2, "speed_cm_s": 4.0, "turn_deg_s": 30.0},
                {"x_m": 1.0, "y_m": -1.0, "radius_m": 0.15, "speed_cm_s": 2.0, "turn_deg_s": 60.0},
                {"x_m": -1.0, "y_m": 1.0, "radius_m": 0.2}]
OPTIONS = [  # the optional world features (docs/scenarios.md), each on its own and all together
    {"noise.distance_sd_m": 0.05, "noise.bearing_sd_deg": 5.0, "noise.dropout_probability": 0.1},
    {"fault.speed_loss_fraction": 0.7, "fault.start_tick": 300, "fault.start_spread_ticks": 500,
     "fault.duration_ticks": 800},
    {"fault.wheel": "right", "fault.speed_loss_fraction": 1.0},
    {"wander.speed_cm_s": 3.0, "wander.turn_deg_s": 30.0},
    {"noise.distance_sd_m": 0.1, "fault.speed_loss_fraction": 0.3, "wander.speed_cm_s": 5.0,
     "actions.capture_rule": "nearest"},
    {"obstacles.walls": [{"x0_m": -1.0, "y0_m": 0.9, "x1_m": 1.0, "y1_m": 0.9},
                         {"x0_m": 0.9, "y0_m": -1.0, "x1_m": 0.9, "y1_m": 0.5}],
     "obstacles.discs": [{"x_m": -0.9, "y_m": -0.9, "radius_m": 0.2}, {"x_m": 0.0, "y_m": 0.0, "radius_m": 0.1}]},
    {"obstacles.discs": [{"x_m": 1.0, "y_m": 0.0, "radius_m": 0.2}], "obstacles.occlude_sensor": False,
     "wander.speed_cm_s": 4.0},
    {"fault.speed_loss_fraction": 0.8, "fault.envs": ["TYPE2"]},  # faulty in the TYPE2 phase only
    {"fault.speed_loss_fraction": 1.0, "fault.envs": ["TYPE1", "TYPE3"], "fault.duration_ticks": 2500},
    {"obstacles.maze": {"cells_x": 6, "cells_y": 6}},  # a perfect maze of 0.67 m cells
    {"obstacles.maze": {"cells_x": 8, "cells_y": 5, "extra_openings_fraction": 0.5}, "noise.bearing_sd_deg": 5.0,
     "bots.random_positions": {"min_spacing_m": 0.5, "wall_clearance_m": 0.25, "max_attempts": 1000}},
    {"obstacles.discs": MOVING_DISCS},  # moving discs (a static one among them), occluding
    {"obstacles.discs": MOVING_DISCS, "obstacles.maze": {"cells_x": 4, "cells_y": 4, "extra_openings_fraction": 0.3},
     "noise.bearing_sd_deg": 5.0, "wander.speed_cm_s": 2.0},
    {"obstacles.discs": MOVING_DISCS[:2], "obstacles.occlude_sensor": False, "actions.capture_rule": "nearest"},
]
READINGS += OPTIONS


@pytest.mark.parametrize("reading", READINGS, ids=lambda r: ",".join(f"{k}={v}" for k, v in r.items()))
def test_every_reading(reading):
    cfg = scenario_with("b", **reading, **{"time.lifetime_ticks": 3000, "time.phase_ticks": 1000})
    for i, genome in enumerate(RANDOM[:8]):
        assert_same_lifetime(cfg, genome, seed=i)
    assert_same_lifetime(cfg, good_forager(3), 3)


def test_hidden_layer_corner_and_non_finite():
    genome = RANDOM[0].copy()
    genome[[g.ALPHA1, g.ALPHA2, g.P1, g.P2]] = 1.0
    genome[[g.ACTOR_HIDDEN, g.CRITIC_HIDDEN]] = 5
    genome[g.BETA3] = 15.0
    assert_same_lifetime(scenario_with("b", **{"time.lifetime_ticks": 3000, "time.phase_ticks": 1000}), genome, 4)
    kernel = assert_same_lifetime(scenario_with("b", **{"reward.energy_scale_units": 1e-300}), genome, 4)
    assert kernel["non_finite"]
