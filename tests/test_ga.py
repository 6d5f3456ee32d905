"""The GA operators of 2.3.1 / 2.3.4: elites, bounds, immigrants, crossover and mutation statistics."""

from __future__ import annotations

import numpy as np
import pytest

from baldwin import rng
from baldwin.evolve import genome as g
from baldwin.evolve.ga import GAConfig, crossover, mutate, next_population, ranking
from baldwin.evolve.genome import LAYOUT_A, LAYOUT_B

GA = GAConfig()


def population_and_fitness(layout, seed=0):
    pop = layout.random(rng.derive_key("ga-test", seed), GA.population)
    fitness = rng.uniforms(rng.derive_key("ga-fit", seed), GA.population) * 2.0
    return pop, fitness


def test_shares_are_the_thesis_ones():
    assert (GA.n_elite, GA.n_offspring, GA.n_immigrants, GA.n_parents) == (10, 70, 20, 40)


@pytest.mark.parametrize("layout", [LAYOUT_A, LAYOUT_B], ids=["a", "b"])
def test_elite_copied_unchanged_in_rank_order(layout):
    pop, fitness = population_and_fitness(layout)
    nxt = next_population(layout, GA, pop, fitness, key=5)
    best = np.argsort(-fitness)[: GA.n_elite]
    assert np.array_equal(nxt[: GA.n_elite], pop[best])


@pytest.mark.parametrize("layout", [LAYOUT_A, LAYOUT_B], ids=["a", "b"])
def test_bounds_and_integer_genes_respected(layout):
    pop, fitness = population_and_fitness(layout)
    for key in range(5):
        pop = next_population(layout, GA, pop, fitness, key)
        assert (pop >= layout.low).all() and (pop <= layout.high).all()
        assert np.array_equal(pop[:, layout.integer], np.round(pop[:, layout.integer]))


def test_immigrants_are_fresh_random_genomes():
    pop, fitness = population_and_fitness(LAYOUT_A)
    nxt = next_population(LAYOUT_A, GA, pop, fitness, key=9)
    immigrants = nxt[GA.n_elite + GA.n_offspring :]
    assert len(immigrants) == 20
    for row in immigrants:  # continuous genes drawn afresh never equal an old genome
        assert not (np.abs(pop - row).max(axis=1) == 0).any()


def test_offspring_genes_come_from_the_parent_pool():
    """Each offspring gene is a pool member's gene plus mutation; a parent outside the best 40 %
    can never contribute (checked on the discrete genes, which mutate only by whole steps)."""
    pop, fitness = population_and_fitness(LAYOUT_A)
    pop[:, g.ACTOR_HIDDEN] = 0
    pool = np.argsort(-fitness)[: GA.n_parents]
    pop[pool, g.ACTOR_HIDDEN] = 5  # only pool members carry 5 hidden units
    nxt = next_population(LAYOUT_A, GA, pop, fitness, key=3)
    offspring = nxt[GA.n_elite : GA.n_elite + GA.n_offspring, g.ACTOR_HIDDEN]
    assert set(np.unique(offspring)) <= {4.0, 5.0}  # 5, or 5 stepped down by a mutation


def test_uniform_crossover_takes_each_parent_half_the_time():
    a = np.zeros((2000, LAYOUT_A.size))
    b = np.ones((2000, LAYOUT_A.size))
    child = crossover(a, b, key=1)
    assert abs(child.mean() - 0.5) < 0.01
    assert set(np.unique(child)) == {0.0, 1.0}


def test_gaussian_mutation_has_sigma_s_times_range():
    layout = LAYOUT_A
    centre = (layout.low + layout.high) / 2
    parents = np.tile(centre, (20000, 1))
    delta = mutate(layout, parents, key=4) - parents
    sigma = layout.mutation_scale * (layout.high - layout.low)
    continuous = ~layout.integer
    measured = delta[:, continuous].std(axis=0)
    # the clamp trims the tails a little for the wide learning-rate and beta genes (sigma = 0.2 range)
    assert np.allclose(measured, sigma[continuous], rtol=0.05)
    assert abs(delta[:, g.GAMMA].std() - 0.05) < 0.002  # 2.3.4: gamma 5 %
    assert abs(delta[:, g.ALPHA1].std() - 0.20) < 0.01  # learning rates 20 %


def test_discrete_genes_step_by_one_with_probability_s():
    parents = np.tile((LAYOUT_A.low + LAYOUT_A.high) / 2, (20000, 1))
    parents[:, [g.ACTOR_HIDDEN, g.CRITIC_HIDDEN]] = 2
    delta = mutate(LAYOUT_A, parents, key=8)[:, g.ACTOR_HIDDEN] - 2
    assert set(np.unique(delta)) == {-1.0, 0.0, 1.0}
    assert abs((delta != 0).mean() - 0.2) < 0.01 and abs(delta.mean()) < 0.01


@pytest.mark.parametrize("bad", [np.nan, -np.inf, np.inf])
def test_non_finite_fitness_never_wins(bad):
    fitness = np.linspace(0.0, 1.0, GA.population)
    fitness[7] = bad
    order = ranking(fitness)
    assert order[-1] == 7
    pop, _ = population_and_fitness(LAYOUT_A)
    nxt = next_population(LAYOUT_A, GA, pop, fitness, key=2)
    assert not (np.abs(nxt[: GA.n_elite] - pop[7]).max(axis=1) == 0).any()


def test_ties_keep_index_order_and_the_ga_is_a_pure_function():
    assert ranking(np.array([1.0, 2.0, 2.0, 1.0])).tolist() == [1, 2, 0, 3]
    pop, fitness = population_and_fitness(LAYOUT_B)
    a = next_population(LAYOUT_B, GA, pop, fitness, key=11)
    assert np.array_equal(a, next_population(LAYOUT_B, GA, pop.copy(), fitness.copy(), key=11))
    assert not np.array_equal(a, next_population(LAYOUT_B, GA, pop, fitness, key=12))


def test_mismatched_shapes_are_refused():
    pop, fitness = population_and_fitness(LAYOUT_A)
    with pytest.raises(ValueError):
        next_population(LAYOUT_A, GA, pop[:50], fitness[:50], key=1)
