"""Several learners in one arena ([robots], sim/arena_a.py, arena_b.py) as rules and against the reference:
one learner is the lone lifetime bit for bit; the kernel's arena equals the reference's, options
on; bodies never overlap; learners compete for the packs; the GA's companions are drawn as stated."""

from __future__ import annotations

import numpy as np
import pytest

from baldwin import rng
from baldwin.errors import BaldwinError, ConfigError
from baldwin.evolve.campaign import CampaignConfig, check_request, population_companions
from baldwin.evolve.ga import GAConfig
from baldwin.evolve.genome import LAYOUT_A, LAYOUT_B
from baldwin.reference import scenario_a as ref_a
from baldwin.reference import scenario_b as ref_b
from baldwin.sim import arena_a, arena_b
from baldwin.sim.registry import world
from baldwin.sim.robots import companion_policy_keys
from baldwin.simulate import run_population, seed_keys
from conftest import scenario_with

SHORT = {"time.lifetime_ticks": 2400, "time.phase_ticks": 600}
SHORT_B = {"time.lifetime_ticks": 3000, "time.phase_ticks": 1000}
OPTIONS = {"noise.distance_sd_m": 0.05, "noise.dropout_probability": 0.05, "fault.speed_loss_fraction": 0.4,
           "fault.start_spread_ticks": 1200, "wander.speed_cm_s": 2.0,
           "obstacles.discs": [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.2}]}
MOVING = {"obstacles.discs": [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.2, "speed_cm_s": 5.0, "turn_deg_s": 40.0},
                              {"x_m": 0.5, "y_m": 1.0, "radius_m": 0.15, "speed_cm_s": 3.0, "turn_deg_s": 90.0},
                              {"x_m": -0.6, "y_m": -0.9, "radius_m": 0.12}], "noise.distance_sd_m": 0.05}


REFERENCE = {"a": ref_a, "b": ref_b}
KERNEL = {"a": arena_a.arena_lifetime_a, "b": arena_b.arena_lifetime_b}
LAYOUTS = {"a": LAYOUT_A, "b": LAYOUT_B}


def short(kind, **more):
    return scenario_with(kind, **(SHORT if kind == "a" else SHORT_B), **more)


def arena(cfg, genomes, seed, log=4000):
    """The kernel's arena: per learner (ticks, died, non_finite, battery_sum, counts, decisions)."""
    n, kind = len(genomes), world(cfg)
    arena_keys, policy_keys = seed_keys(np.array([seed]))
    out = (np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.bool_), np.zeros(n))
    counts = np.zeros((n, len(cfg.time.phases), kind.n_counts), dtype=np.int64)
    logs, n_logged = np.zeros((n, log, kind.decision_width), dtype=np.int64), np.zeros(n, dtype=np.int64)
    battery = (np.zeros((n, len(cfg.time.phases))),) if kind.per_phase_battery else ()
    KERNEL[cfg.scenario](kind.params(cfg)[0], np.ascontiguousarray(genomes), arena_keys[0],
                         companion_policy_keys(policy_keys[0], n), counts, *battery, *out, logs, n_logged)
    return [(int(out[0][j]), bool(out[1][j]), bool(out[2][j]), float(out[3][j]), counts[j],
             [tuple(map(int, d)) for d in logs[j, : min(n_logged[j], log)]]) for j in range(n)]


def reference_rows(cfg, genomes, seed, log=4000):
    names = world(cfg).count_names
    return [(r.ticks, r.died, r.non_finite, r.battery_sum, np.array([r.counts[c] for c in names]).T, r.decisions[:log])
            for r in REFERENCE[cfg.scenario].run_arena(cfg, genomes, seed)]


def same_rows(a, b) -> bool:
    return all(x[:4] == y[:4] and np.array_equal(x[4], y[4]) and x[5] == y[5] for x, y in zip(a, b))


@pytest.mark.parametrize("kind", ["a", "b"])
def test_one_learner_in_an_arena_is_the_lone_lifetime_bit_for_bit(kind):
    cfg = short(kind)
    world_kind = world(cfg)
    for seed, genome in enumerate(LAYOUTS[kind].random(rng.derive_key("robots", 1, kind), 3)):
        counts = np.zeros((len(cfg.time.phases), world_kind.n_counts), dtype=np.int64)
        battery = (np.zeros(len(cfg.time.phases)),) if world_kind.per_phase_battery else ()
        log = np.zeros((4000, world_kind.decision_width), dtype=np.int64)
        arena_keys, policy_keys = seed_keys(np.array([seed]))
        ticks, died, non_finite, battery_sum, n = world_kind.full.lifetime(world_kind.params(cfg)[0], genome, arena_keys[0],
                                                                      policy_keys[0], counts, *battery, log)
        (row,) = arena(cfg, genome[None, :], seed)
        assert row[:4] == (ticks, died, non_finite, battery_sum)
        assert np.array_equal(row[4], counts) and row[5] == [tuple(d) for d in log[:n].tolist()]
        alone = REFERENCE[kind].run_lifetime(cfg, genome, seed)
        (shared,) = REFERENCE[kind].run_arena(cfg, genome[None, :], seed)
        assert (shared.ticks, shared.battery_sum, shared.decisions) == (alone.ticks, alone.battery_sum, alone.decisions)


@pytest.mark.parametrize("kind", ["a", "b"])
@pytest.mark.parametrize("options", [{}, OPTIONS, {"obstacles.maze": {"cells_x": 4, "cells_y": 5}}, MOVING,
                                     {**MOVING, "obstacles.maze": {"cells_x": 3, "cells_y": 4}}],
                         ids=["plain", "every-option", "maze", "moving-discs", "moving-discs-maze"])
def test_the_arena_kernel_equals_the_reference(kind, options):
    cfg = short(kind, **{"robots.count": 3}, **options)
    for seed in range(3):
        genomes = LAYOUTS[kind].random(rng.derive_key("robots", 2, seed), 3)
        assert same_rows(arena(cfg, genomes, seed), reference_rows(cfg, genomes, seed))


class Bodies:
    """A recorder (LifetimeClock.recorder) of every learner's centre after each of its ticks."""

    def __init__(self):
        self.at: dict[int, dict[int, tuple[float, float]]] = {}

    def tick(self, w) -> None:
        self.at.setdefault(w.tick, {})[id(w)] = (w.robot.x, w.robot.y)


@pytest.mark.parametrize("kind", ["a", "b"])
@pytest.mark.parametrize("options", [{}, MOVING], ids=["plain", "moving-discs"])
def test_learners_never_overlap_and_do_meet(kind, options):
    """Also when moving discs shove the bodies (a shove that would overlap another body is not made)."""
    cfg = short(kind, **{"robots.count": 8}, **options)
    contact = 2 * cfg.physics.body_radius_m
    nearest = np.inf
    for seed in range(2):
        bodies = Bodies()
        REFERENCE[kind].run_arena(cfg, LAYOUTS[kind].random(rng.derive_key("robots", 3, seed), 8), seed, recorder=bodies)
        for centres in bodies.at.values():
            xy = np.array(list(centres.values()))
            d = np.sqrt(((xy[:, None, :] - xy[None, :, :]) ** 2).sum(axis=2))[np.triu_indices(len(xy), 1)]
            if d.size:
                assert d.min() >= contact
                nearest = min(nearest, d.min())
    assert nearest < contact + 0.01  # bodies do come into contact: the rule acts


def test_clones_compete_for_the_packs():
    """Alone a learner captures more packs than each of four clones sharing its arena."""
    cfg = scenario_with("a", **SHORT)
    crowded = scenario_with("a", **SHORT, **{"robots.count": 4})
    genomes = np.tile(LAYOUT_A.random(rng.derive_key("robots", 4), 1), (40, 1))
    captured = lambda c: run_population(c, genomes, np.arange(40)).counts[:, :, 3].sum()  # noqa: E731
    assert captured(crowded) < 0.9 * captured(cfg)


def test_run_population_uses_clones_by_default_and_checks_companions():
    cfg = scenario_with("a", **SHORT, **{"robots.count": 2})
    genomes = LAYOUT_A.random(rng.derive_key("robots", 5), 6)
    clones = run_population(cfg, genomes, np.arange(6), parallel=False)
    given = run_population(cfg, genomes, np.arange(6), companions=genomes[:, None, :])
    assert np.array_equal(clones.ticks, given.ticks) and np.array_equal(clones.counts, given.counts)
    others = run_population(cfg, genomes, np.arange(6), companions=genomes[::-1, None, :])
    assert not np.array_equal(others.counts, clones.counts)
    with pytest.raises(BaldwinError, match="companions must have shape"):
        run_population(cfg, genomes, np.arange(6), companions=genomes)


def test_population_companions_are_other_members_drawn_per_generation():
    cfg = scenario_with("a", **{"robots.count": 4, "robots.companions": "population"})
    campaign = CampaignConfig(seed=3)
    population = LAYOUT_A.random(rng.derive_key("robots", 6), 10)
    drawn = population_companions(campaign, cfg, 0, 0, population, 2)
    assert drawn.shape == (10, 2, 3, LAYOUT_A.size)
    rows = [[int(np.flatnonzero((population == c).all(axis=1))[0]) for c in drawn[i, k]] for i in range(10) for k in range(2)]
    assert all(len(set(r)) == 3 and i // 2 not in r for i, r in enumerate(rows))
    assert np.array_equal(drawn, population_companions(campaign, cfg, 0, 0, population, 2))
    assert not np.array_equal(drawn, population_companions(campaign, cfg, 0, 1, population, 2))
    assert population_companions(campaign, scenario_with("a", **{"robots.count": 4}), 0, 0, population, 2) is None
    eight = scenario_with("a", **{"robots.count": 8, "robots.companions": "population"})
    with pytest.raises(BaldwinError, match="--population 8 or more"):
        check_request(eight, campaign, GAConfig(population=6))


@pytest.mark.parametrize("key, value", [("robots.count", 0), ("robots.count", 9), ("robots.companions", "rivals"),
                                        ("robots.count", 2.0)])
def test_bad_robots_values_are_refused_in_one_line(key, value):
    with pytest.raises(ConfigError) as err:
        scenario_with("a", **{key: value})
    assert "\n" not in str(err.value) and "robots" in str(err.value)


def test_an_arena_too_small_for_the_learners_is_refused():
    with pytest.raises(ConfigError, match="holds at most"):
        scenario_with("a", **{"robots.count": 8, "arena.width_m": 0.6, "arena.length_m": 0.6,
                              "start.wall_margin_m": 0.0, "packs.layout": [{"x_m": 0.0, "y_m": 0.0, "env": "ENV1"}]})


def test_one_learner_tools_refuse_an_arena_of_several_in_one_line():
    from baldwin.experiments.baselines import play
    from baldwin.envs.foraging_a import ForagingAEnv
    from baldwin.simulate.trace import record

    cfg = short("a", **{"robots.count": 2})
    for error, attempt in ((BaldwinError, lambda: record(cfg, LAYOUT_A.random(1, 1)[0], 0)),
                           (BaldwinError, lambda: play(cfg, "random", [0])),
                           (ValueError, lambda: ForagingAEnv(cfg))):  # a Gymnasium env refuses with a ValueError
        with pytest.raises(error, match=r"runs one lone learner.*\[robots\] count = 2"):
            attempt()


def test_a_blocked_body_stays_put_and_its_wheels_slip():
    from baldwin.sim.robots import stay_clear_of_robots
    from baldwin.sim.scenario_a import WORLD_A

    worlds = np.zeros(1, dtype=WORLD_A)
    robots = np.array([[0.05, 0.0], [0.2, 0.0]])  # learner 0 moved from (-0.2, 0) to (0.05, 0)
    worlds[0]["x"], worlds[0]["y"] = 0.05, 0.0
    assert stay_clear_of_robots(worlds[0], robots, 0, 0.17, -0.2, 0.0) == pytest.approx(0.25)
    assert (worlds[0]["x"], worlds[0]["y"]) == (-0.2, 0.0)  # back where the tick began
    worlds[0]["x"] = -0.1
    assert stay_clear_of_robots(worlds[0], np.array([[-0.1, 0.0], [0.2, 0.0]]), 0, 0.17, -0.2, 0.0) == -1.0
    assert worlds[0]["x"] == -0.1
