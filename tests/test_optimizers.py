"""The optimizer interface (evolve/optimizers.py), every optimizer through the same contract: elites
first, genes in their ranges, a pure function of its keys, a resume that continues exactly; and
[evolution] as data (its validation, the layout it gives, the stored config it leaves alone)."""

from __future__ import annotations

import numpy as np
import pytest

from baldwin import rng
from baldwin.config import ConfigError, config_digest, load_scenario, scenario_from_dict
from baldwin.config.evolution import EvolutionConfig
from baldwin.config.genome import GAMMA, LAYOUT_A, LAYOUT_B
from baldwin.errors import BaldwinError
from baldwin.evolve.ga import GAConfig, ranking
from baldwin.evolve.optimizers import OPTIMIZER_CLASSES, optimizer_for
from baldwin.simulate import layout_for

GA = GAConfig(population=20)
TARGET = 0.3
"""The synthetic task's optimum: every gene at 30 % of its range."""


def synthetic_fitness(layout, population: np.ndarray) -> np.ndarray:
    """A smooth landscape in the genes scaled to their ranges (no lifetime run): its best is TARGET."""
    scaled = (population - layout.low) / np.maximum(layout.high - layout.low, 1e-12)
    return -((scaled - TARGET) ** 2).sum(axis=1)


def run(layout, ga, generations: int, key: str = "opt-test", fitness=synthetic_fitness):
    """Every generation of an ask/tell loop as a campaign drives it, with its keys."""
    optimizer = optimizer_for(layout, ga)
    population = layout.random(rng.derive_key(key, "initial"), ga.population)
    state, history, keys = None, [], []
    for g in range(generations):
        values = fitness(layout, population)
        history.append((population, values))
        state = optimizer.tell(state, population, values)
        keys.append(rng.derive_key(key, g))
        population = optimizer.ask(state, keys[-1])
    return history, keys, population


@pytest.fixture(params=sorted(OPTIMIZER_CLASSES))
def name(request):
    return request.param


@pytest.mark.parametrize("layout", [LAYOUT_A, LAYOUT_B], ids=["a", "b"])
def test_every_generation_keeps_its_elites_first_and_its_genes_in_range(name, layout):
    ga = GAConfig(population=20, optimizer=name)
    history, _, last = run(layout, ga, 6)
    for (population, fitness), (following, _) in zip(history, history[1:] + [(last, None)]):
        assert following.shape == (ga.population, layout.size)
        assert np.array_equal(following[: ga.n_elite], population[ranking(fitness)[: ga.n_elite]])
        assert (following >= layout.low).all() and (following <= layout.high).all()
        assert np.array_equal(following[:, layout.integer], np.round(following[:, layout.integer]))


def test_an_optimizer_is_a_pure_function_of_its_keys(name):
    ga = GAConfig(population=20, optimizer=name)
    first, second = run(LAYOUT_A, ga, 4), run(LAYOUT_A, ga, 4)
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(first[0], second[0]))
    other = run(LAYOUT_A, ga, 4, key="other")
    assert not np.array_equal(first[2], other[2])


def test_a_restored_optimizer_continues_exactly(name):
    """Stop after 3 generations, rebuild the state from what the store holds, go on: the same
    generations as an uninterrupted loop, bit for bit."""
    ga = GAConfig(population=20, optimizer=name)
    whole, keys, _ = run(LAYOUT_A, ga, 7)
    optimizer = optimizer_for(LAYOUT_A, ga)
    state = optimizer.restore(iter(whole[:3]), keys[:3], whole[3][0])
    population = whole[3][0]
    for g in range(3, 7):
        values = synthetic_fitness(LAYOUT_A, population)
        assert np.array_equal(population, whole[g][0])
        state = optimizer.tell(state, population, values)
        population = optimizer.ask(state, keys[g])


def test_cmaes_refuses_a_history_its_replay_does_not_give():
    ga = GAConfig(population=20, optimizer="cmaes")
    whole, keys, _ = run(LAYOUT_A, ga, 4)
    edited = whole[3][0].copy()
    edited[-1, GAMMA] = 0.5 if edited[-1, GAMMA] != 0.5 else 0.25
    with pytest.raises(BaldwinError, match="replay"):
        optimizer_for(LAYOUT_A, ga).restore(iter(whole[:3]), keys[:3], edited)


def test_cmaes_and_the_ga_beat_random_search_on_a_smooth_landscape():
    """Not a claim about robots: on a smooth landscape an optimizer that uses its fitness must beat
    fresh random draws at the same evaluations, or it is not optimizing."""
    best = {}
    for name in OPTIMIZER_CLASSES:
        history, _, _ = run(LAYOUT_A, GAConfig(population=30, optimizer=name), 25)
        best[name] = max(values.max() for _, values in history)
    assert best["cmaes"] > best["random-search"] and best["ga"] > best["random-search"], best


def test_random_search_proposes_fresh_draws_from_the_first_generations_distribution():
    ga = GAConfig(population=20, optimizer="random-search")
    history, keys, _ = run(LAYOUT_A, ga, 3)
    fresh = history[1][0][ga.n_elite:]
    assert np.array_equal(fresh, LAYOUT_A.random(rng.derive_key(keys[0], "random-search"), ga.population - ga.n_elite))


def test_non_finite_fitness_is_never_an_elite(name):
    ga = GAConfig(population=20, optimizer=name)
    optimizer = optimizer_for(LAYOUT_A, ga)
    population = LAYOUT_A.random(1, ga.population)
    values = synthetic_fitness(LAYOUT_A, population)
    values[::2] = np.nan
    state = optimizer.tell(None, population, values)
    following = optimizer.ask(state, 7)
    assert not any((following[: ga.n_elite] == population[i]).all(axis=1).any() for i in range(0, 20, 2))


def test_unknown_optimizer_and_a_population_cmaes_cannot_feed_are_refused():
    with pytest.raises(BaldwinError, match="--optimizer must be one of ga, cmaes, random-search"):
        optimizer_for(LAYOUT_A, GAConfig(optimizer="nelder-mead"))
    with pytest.raises(BaldwinError, match="at least 2 samples"):
        optimizer_for(LAYOUT_A, GAConfig(population=5, elite_fraction=0.8, immigrant_fraction=0.0, optimizer="cmaes"))


# ---- [evolution] as data


def test_evolution_at_the_thesis_defaults_leaves_the_config_and_its_hash_alone():
    spelled = {"extends": "a", "evolution": {"optimizer": "ga", "population": 100, "elite_fraction": 0.1,
                                             "parent_fraction": 0.4, "immigrant_fraction": 0.2, "crossover": "uniform",
                                             "genes": {"gamma": {"low": 0.0, "high": 1.0, "mutation_scale": 0.05}}}}
    a = load_scenario("a")
    assert "evolution" not in a.model_dump(mode="json")
    assert GAConfig.from_evolution(a.evolution) == GAConfig()
    assert GAConfig().stored() == {"population": 100, "elite_fraction": 0.1, "parent_fraction": 0.4,
                                   "immigrant_fraction": 0.2}
    # the gene range is given (so serialised), but every GA setting is the thesis's
    assert scenario_from_dict(spelled).model_dump(mode="json")["evolution"] == {"genes": spelled["evolution"]["genes"]}
    assert layout_for(a) is LAYOUT_A
    assert config_digest(scenario_from_dict({"extends": "a", "evolution": {"population": 100}})) == config_digest(a)


def test_evolution_genes_set_the_layout_the_ga_and_the_optimizers_use():
    cfg = scenario_from_dict({"extends": "b", "evolution": {"genes": {
        "gamma": {"low": 0.9, "high": 0.95}, "actor_hidden": {"low": 2, "high": 2}, "actor_w1": {"mutation_scale": 0.3}}}})
    layout = layout_for(cfg)
    block = {b.name: b for b in layout.blocks}
    assert (block["gamma"].low, block["gamma"].high, block["gamma"].mutation_scale) == (0.9, 0.95, 0.05)
    assert block["actor_w1"].mutation_scale == 0.3 and block["actor_w1"].low == LAYOUT_B.WEIGHT_LOW
    assert layout.size == LAYOUT_B.size and layout_for(cfg) is layout
    for name in OPTIMIZER_CLASSES:
        history, _, last = run(layout, GAConfig(population=20, optimizer=name), 4)
        for population in [p for p, _ in history] + [last]:
            assert ((population[:, GAMMA] >= 0.9) & (population[:, GAMMA] <= 0.95)).all()
            assert (population[:, layout.offset("actor_hidden")] == 2).all()


@pytest.mark.parametrize("evolution, message", [
    ({"genes": {"gama": {}}}, "evolution.genes.gama: unknown gene block (known: alpha1,"),
    ({"genes": {"gamma": {"low": 0.95, "high": 0.9}}}, "low = 0.95 is above high = 0.9"),
    ({"genes": {"en2": {"high": 0.5}}}, "low = 0.6 is above high = 0.5 (the thesis's low of en2)"),
    ({"genes": {"gamma": {"high": 2}}}, "gamma must lie in [0, 1]"),
    ({"genes": {"critic_hidden": {"high": 6}}}, "critic_hidden must lie in [0, 5]"),
    ({"genes": {"actor_hidden": {"low": 1.5}}}, "bounds must be integers"),
    ({"genes": {"gamma": {"mutation_scale": 2}}}, "mutation_scale = 2: must be a number in [0, 1]"),
    ({"elite_fraction": 0.5, "immigrant_fraction": 0.6}, "leaves no room for offspring"),
    ({"optimizer": "nelder-mead"}, "evolution.optimizer = 'nelder-mead'"),
    ({"population": 4}, "evolution.population = 4: must be an integer in [5, 1000000]"),
    ({"crossover": "two-point"}, "evolution.crossover"),
    ({"elitism": 0.1}, "evolution.elitism"),
])
def test_bad_evolution_sections_are_refused_in_one_line_naming_the_key(evolution, message):
    with pytest.raises(ConfigError) as err:
        scenario_from_dict({"extends": "a", "evolution": evolution}, "narrow.toml")
    assert message in str(err.value) and "\n" not in str(err.value) and str(err.value).startswith("narrow.toml: ")


def test_the_ga_takes_its_settings_from_evolution():
    ga = GAConfig.from_evolution(EvolutionConfig(elite_fraction=0.2, crossover="none", optimizer="cmaes"), population=40)
    assert (ga.population, ga.n_elite, ga.crossover, ga.optimizer) == (40, 8, "none", "cmaes")
    assert ga.stored()["crossover"] == "none" and GAConfig(**ga.stored()) == ga
