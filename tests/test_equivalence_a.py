"""The compiled Scenario A kernel against the independent plain-Python reference, whole lifetimes."""

from __future__ import annotations

import numpy as np
import pytest

from baldwin import rng
from baldwin.evolve import genome as g
from baldwin.config import load_scenario
from baldwin.config.genome import LAYOUT_A_BEARING
from baldwin.evolve.genome import LAYOUT_A
from baldwin.reference.scenario_a import run_lifetime
from baldwin.sim.scenario_a import COUNT_NAMES
from baldwin.simulate import decision_log, run_population
from conftest import scenario_with


def assert_same_lifetime(cfg, genome, seed, ref=None):
    kernel = decision_log(cfg, genome, seed)
    ref = run_lifetime(cfg, genome, seed) if ref is None else ref
    assert kernel["decisions"].tolist() == [list(d) for d in ref.decisions]
    assert (kernel["ticks"], kernel["died"], kernel["non_finite"]) == (ref.ticks, ref.died, ref.non_finite)
    assert abs(kernel["battery_sum"] - ref.battery_sum) <= 1e-9 * max(1.0, ref.battery_sum)
    for column, name in enumerate(COUNT_NAMES):
        assert kernel["counts"][:, column].tolist() == ref.counts[name], name
    return kernel


RANDOM = LAYOUT_A.random(rng.derive_key("equivalence", 1), 10)


@pytest.mark.parametrize("i", range(len(RANDOM)))
def test_random_genomes_whole_lifetimes(cfg_a, i):
    assert_same_lifetime(cfg_a, RANDOM[i], seed=1000 + i)


MANY = LAYOUT_A.random(rng.derive_key("equivalence", 2), 40)


RANDOM_POSITIONS = {"min_spacing_m": 0.4, "wall_clearance_m": 0.2, "max_attempts": 1000}
CROWDED = {"min_spacing_m": 1.0, "wall_clearance_m": 0.1, "max_attempts": 3}  # the best-spaced fallback


@pytest.mark.parametrize("recharging_in_distance, random_positions",
                         [(True, None), (False, None), (False, RANDOM_POSITIONS), (True, CROWDED)])
def test_many_seeds_short_lifetimes(recharging_in_distance, random_positions):
    """Four phases of 600 ticks: every rule fires quickly, across 40 genomes and seeds, with the
    distance input seeing recharging packs or not, and the packs jittered or drawn afresh."""
    cfg = scenario_with(**{"time.lifetime_ticks": 2400, "time.phase_ticks": 600,
                           "sensor.recharging_packs_in_distance": recharging_in_distance,
                           **({"packs.random_positions": random_positions} if random_positions else {})})
    for i, genome in enumerate(MANY):
        assert_same_lifetime(cfg, genome, seed=i)


def corner(hidden: int, rate: float, beta: float, beta3: float) -> np.ndarray:
    genome = LAYOUT_A.random(rng.derive_key("corner", hidden, int(rate * 10), int(beta)), 1)[0]
    genome[[g.ALPHA1, g.ALPHA2, g.P1, g.P2]] = rate
    genome[[g.BETA1, g.BETA2]] = beta
    genome[g.BETA3] = beta3
    genome[[g.ACTOR_HIDDEN, g.CRITIC_HIDDEN]] = hidden
    return LAYOUT_A.check(genome)


CORNERS = [(5, 1.0, 10.0, 15.0), (0, 1.0, 10.0, 15.0), (5, 0.0, 1.0, 1.0), (3, 0.5, 1.0, 15.0)]


@pytest.mark.parametrize("hidden, rate, beta, beta3", CORNERS)
def test_table_4_5_corners(hidden, rate, beta, beta3):
    cfg = scenario_with(**{"time.lifetime_ticks": 8000, "time.phase_ticks": 2000})
    assert_same_lifetime(cfg, corner(hidden, rate, beta, beta3), seed=7)


def test_non_finite_learning_is_flagged_alike():
    """Rewards of 1e300 overflow the weights: both implementations stop at the same decision."""
    cfg = scenario_with(**{"reward.energy_scale_units": 1e-300})
    kernel = assert_same_lifetime(cfg, corner(5, 1.0, 10.0, 15.0), seed=3)
    assert kernel["non_finite"] and not kernel["died"]


MOVING_DISCS = [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.15, "speed_cm_s": 4.0, "turn_deg_s": 30.0},
                {"x_m": 0.5, "y_m": 1.0, "radius_m": 0.2, "speed_cm_s": 3.0, "turn_deg_s": 90.0},
                {"x_m": -0.6, "y_m": -0.9, "radius_m": 0.12}]
OPTIONS = [  # the optional world features (docs/scenarios.md), each on its own and all together
    {"noise.distance_sd_m": 0.05, "noise.bearing_sd_deg": 5.0, "noise.dropout_probability": 0.1},
    {"fault.speed_loss_fraction": 0.7, "fault.start_tick": 300, "fault.start_spread_ticks": 500,
     "fault.duration_ticks": 800},
    {"fault.wheel": "right", "fault.speed_loss_fraction": 1.0},
    {"wander.speed_cm_s": 3.0, "wander.turn_deg_s": 30.0},
    {"noise.distance_sd_m": 0.1, "fault.speed_loss_fraction": 0.3, "wander.speed_cm_s": 5.0,
     "sensor.recharging_packs_in_distance": True},
    {"obstacles.walls": [{"x0_m": -0.9, "y0_m": 0.0, "x1_m": 0.9, "y1_m": 0.0},
                         {"x0_m": 0.3, "y0_m": -1.0, "x1_m": 0.3, "y1_m": -0.2}],
     "obstacles.discs": [{"x_m": -0.625, "y_m": 0.875, "radius_m": 0.15}, {"x_m": 0.625, "y_m": 0.875, "radius_m": 0.15}]},
    {"obstacles.discs": [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.5}], "obstacles.occlude_sensor": False,
     "wander.speed_cm_s": 4.0, "sensor.recharging_packs_in_distance": True},
    {"reward.action_duration": "step_counter"},  # a reading (docs/assumptions.md [A-duration]), not an option
    {"reward.signal": "level"},  # the readings of Alg. 1 l.23 ([A-reward]) and l.17 ([A-wait-end])
    {"reward.signal": "level_duration", "reward.action_duration": "step_counter"},
    {"actions.wait_ends_on": "range", "battery.initial_fraction": 1.0},
    {"actions.wait_ends_on": "range", "reward.signal": "level_duration",
     "obstacles.walls": [{"x0_m": -0.9, "y0_m": 0.0, "x1_m": 0.9, "y1_m": 0.0}], "noise.dropout_probability": 0.2},
    {"fault.speed_loss_fraction": 0.8, "fault.envs": ["ENV2"]},  # faulty in the ENV2 phases only
    {"fault.wheel": "right", "fault.speed_loss_fraction": 1.0, "fault.envs": ["ENV1"], "fault.start_tick": 900},
    {"obstacles.maze": {"cells_x": 5, "cells_y": 7}},  # a perfect maze of 0.5 m cells
    {"obstacles.maze": {"cells_x": 4, "cells_y": 6, "extra_openings_fraction": 0.3},  # loops, and with the rest
     "obstacles.walls": [{"x0_m": -0.9, "y0_m": 0.1, "x1_m": 0.9, "y1_m": 0.1}],
     "obstacles.discs": [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.1}], "noise.distance_sd_m": 0.05,
     "sensor.recharging_packs_in_distance": True},
    {"obstacles.maze": {"cells_x": 3, "cells_y": 5}, "obstacles.occlude_sensor": False, "wander.speed_cm_s": 3.0,
     "packs.random_positions": {"min_spacing_m": 0.4, "wall_clearance_m": 0.2, "max_attempts": 1000}},
    {"obstacles.discs": MOVING_DISCS},  # moving discs (a static one among them), occluding
    {"obstacles.discs": MOVING_DISCS, "obstacles.maze": {"cells_x": 3, "cells_y": 4, "extra_openings_fraction": 0.3},
     "obstacles.walls": [{"x0_m": -0.9, "y0_m": 0.45, "x1_m": 0.9, "y1_m": 0.45}], "noise.distance_sd_m": 0.05,
     "sensor.recharging_packs_in_distance": True},
    {"obstacles.discs": [{**d, "speed_cm_s": 8.0, "turn_deg_s": 180.0} for d in MOVING_DISCS[:2]],
     "obstacles.occlude_sensor": False, "wander.speed_cm_s": 3.0, "fault.speed_loss_fraction": 0.5},
]


@pytest.mark.parametrize("option", OPTIONS, ids=lambda r: ",".join(f"{k}={v}" for k, v in r.items()))
def test_every_option(option):
    cfg = scenario_with(**option, **{"time.lifetime_ticks": 2400, "time.phase_ticks": 600})
    for i, genome in enumerate(MANY[:12]):
        assert_same_lifetime(cfg, genome, seed=i)


BEARING = load_scenario("a_bearing")
BEARING_GENOMES = LAYOUT_A_BEARING.random(rng.derive_key("equivalence", "a_bearing"), 3)


@pytest.mark.parametrize("i", range(len(BEARING_GENOMES)))
def test_the_bearing_learner_lives_the_references_lifetimes(i):
    """The learner of the how-to (learn/registry.py: a_bearing): decisions, ticks, counts and the
    weights the lifetime ends with, as the reference's LearnerABearing."""
    ref = run_lifetime(BEARING, BEARING_GENOMES[i], 1000 + i)
    assert_same_lifetime(BEARING, BEARING_GENOMES[i], 1000 + i, ref)
    kernel = run_population(BEARING, BEARING_GENOMES[i : i + 1], 1000 + i, parallel=False, learned=True)
    assert kernel.learned[0].tolist() == ref.learned


def test_the_bearing_input_is_read():
    """A genome whose actor reads only the bearing input (learning off) decides otherwise than the
    same genome with that input's weights at 0: the fourth input reaches the policy."""
    genome = BEARING_GENOMES[0].copy()
    genome[:4] = 0.0  # no learning: the weights below stay as they are
    genome[LAYOUT_A_BEARING.offset("actor_hidden")] = 0
    block = LAYOUT_A_BEARING.slices["actor_linear"]
    weights = np.zeros((3, 4))
    weights[:, 3] = [2.0, -2.0, 0.0]
    genome[block] = weights.ravel()
    blind = genome.copy()
    blind[block] = 0.0
    seeing, not_seeing = (decision_log(BEARING, g, 1001)["decisions"][:, 1].tolist() for g in (genome, blind))
    assert seeing != not_seeing
