"""Lifetime learning as an option: the weights a lifetime ends with (kernel against reference), learning
off leaving every weight as born, and the lamarckian write-back into the genome."""

from __future__ import annotations

import numpy as np
import pytest

from baldwin import rng
from baldwin.backends.local import SerialBackend
from baldwin.config import ConfigError, load_scenario, scenario_from_dict
from baldwin.config.genome import ALPHA2, LAYOUT_A, LAYOUT_B
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import (CampaignConfig, check_request, inherited, load_run, run_campaign, training_seeds,
                                     without_learning)
from baldwin.evolve.ga import GAConfig, ranking
from baldwin.sim.registry import world
from baldwin.simulate import run_population

SEEDS = np.arange(1000, 1002)


def learned_both_ways(cfg, genomes):
    """(kernel, reference) final genomes of one lifetime per genome on SEEDS."""
    kernel = run_population(cfg, genomes, SEEDS, parallel=False, learned=True).learned
    ref = world(cfg).reference_module()
    return kernel, np.array([ref.run_lifetime(cfg, genome, int(seed)).learned for genome, seed in zip(genomes, SEEDS)])


@pytest.mark.parametrize("kind, layout", [("a", LAYOUT_A), ("b", LAYOUT_B)])
def test_the_weights_a_lifetime_ends_with_are_the_references_bit_for_bit(kind, layout):
    cfg = load_scenario(kind)
    genomes = layout.random(rng.derive_key("learned", kind), len(SEEDS))
    kernel, reference = learned_both_ways(cfg, genomes)
    assert np.array_equal(kernel, reference)
    assert np.array_equal(kernel[:, :12], genomes[:, :12])  # the meta-genes are the genome's
    assert not np.array_equal(kernel, genomes)  # learning moved the weights


@pytest.mark.parametrize("kind, layout", [("a", LAYOUT_A), ("b", LAYOUT_B)])
def test_learning_off_leaves_every_weight_as_born(kind, layout):
    cfg = load_scenario(kind)
    frozen = without_learning(layout.random(rng.derive_key("innate", kind), len(SEEDS)))
    kernel, reference = learned_both_ways(cfg, frozen)
    assert np.array_equal(kernel, frozen) and np.array_equal(reference, frozen)
    one_rate = frozen.copy()
    one_rate[:, ALPHA2] = 0.1  # one rate back on: an update must show (the check can fail)
    kernel, reference = learned_both_ways(cfg, one_rate)
    assert not np.array_equal(kernel, one_rate) and np.array_equal(kernel, reference)


def test_lamarckian_elites_carry_the_weights_their_lifetime_ended_with(tmp_path):
    """Generation 2 starts with generation 1's best genomes as their lifetimes left them (clamped to
    the gene ranges), and generation 1 lived the genomes as born."""
    cfg = load_scenario("a")
    campaign = CampaignConfig(trials=1, generations=2, seed=4)
    ga = GAConfig(population=20, learning="lamarckian")
    run_campaign(cfg, campaign, ga, tmp_path / "r", SerialBackend()).close()
    run = load_run(tmp_path / "r")
    with run.store:
        (first, told), (second, _) = run.generation(0, 0), run.generation(0, 1)
    seed = training_seeds(campaign, "a", 0, 0)[0]
    lived = run_population(cfg, first, seed, learned=True)
    assert np.array_equal(lived.fitness, told.fitness)
    written = np.clip(lived.learned, LAYOUT_A.low, LAYOUT_A.high)
    assert np.array_equal(inherited(LAYOUT_A, ga, first, told_with(told, lived.learned)), written)
    assert np.array_equal(second[: ga.n_elite], written[ranking(told.fitness)[: ga.n_elite]])
    assert (np.abs(lived.learned) > 0.5).any()  # the clamp bites: learned weights leave the thesis's range


def told_with(result, learned):
    result.learned = learned
    return result


def test_learning_off_lives_the_genomes_with_their_rates_at_zero(tmp_path):
    cfg = load_scenario("b")
    campaign = CampaignConfig(trials=1, generations=2, seed=2)
    run_campaign(cfg, campaign, GAConfig(population=10, learning="off"), tmp_path / "r", SerialBackend()).close()
    run = load_run(tmp_path / "r")
    with run.store:
        genomes, stored = run.generation(0, 1)
    assert (genomes[:, :4] > 0).any()  # the stored genome keeps its (unused) evolved rates
    seed = training_seeds(campaign, "b", 0, 1)[0]
    assert np.array_equal(run_population(cfg, without_learning(genomes), seed).fitness, stored.fitness)
    assert not np.array_equal(run_population(cfg, genomes, seed).fitness, stored.fitness)


@pytest.mark.parametrize("ga, campaign, message", [
    (GAConfig(learning="lamarckian", optimizer="cmaes"), CampaignConfig(), "--optimizer cmaes"),
    (GAConfig(learning="lamarckian"), CampaignConfig(training_seeds=2), "--training-seeds 2"),
    (GAConfig(learning="sometimes"), CampaignConfig(), "--learning must be one of on, off, lamarckian"),
])
def test_learning_refusals(ga, campaign, message):
    with pytest.raises(BaldwinError, match=message):
        check_request(load_scenario("a"), campaign, ga)


def test_lamarckian_in_toml_refuses_another_optimizer():
    with pytest.raises(ConfigError, match="does not combine with optimizer = 'random-search'"):
        scenario_from_dict({"extends": "a", "evolution": {"learning": "lamarckian", "optimizer": "random-search"}})
