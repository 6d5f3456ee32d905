"""The simulation seeds of each purpose are kept apart (baldwin.experiments.seeds, docs/assumptions.md
[T-seeds]): the test protocol's (4.2.1), the confirmatory range, the development range that
calibration, the task-design and learnability checks tune on, and the training seeds of a campaign
of the full scale share no seed, so nothing is tuned or trained on the seeds a claim is tested on."""

from __future__ import annotations

from itertools import combinations

from baldwin.evolve.campaign import TRAINING_MODES, CampaignConfig, policy_seeds, training_seeds
from baldwin.experiments import learnability
from baldwin.experiments.baselines import DESIGN_SEEDS
from baldwin.experiments.calibration.study import Budget, beta_zone_seeds
from baldwin.experiments.calibration.targets import BEHAVIOUR_SEEDS
from baldwin.experiments.protocol import TEST_SEEDS, parse_seeds
from baldwin.experiments.scales import SCALES
from baldwin.experiments.seeds import DEVELOPMENT, PROTOCOL, RANGES

DEVELOPMENT_USES = {"calibration's behaviour targets": BEHAVIOUR_SEEDS, "the task-design check": DESIGN_SEEDS,
                    "learnability in A": learnability.A_SEEDS, "learnability in B": learnability.B_SEEDS}


def overlaps(uses: dict[str, set[int]]) -> list[str]:
    """Every pair of uses that share a seed, with the first seeds they share."""
    return [f"{a} and {b} share {sorted(uses[a] & uses[b])[:3]}" for a, b in combinations(uses, 2) if uses[a] & uses[b]]


def full_scale_training(campaign_seed: int) -> set[int]:
    """Every simulation seed a full-scale campaign of A and B trains on, in every training mode
    (with fresh-actions also every action-sampling seed), derived as the campaign derives them."""
    full, seeds = SCALES["full"], set()
    for mode in TRAINING_MODES:
        campaign = CampaignConfig(trials=full.trials, generations=full.generations, seed=campaign_seed, training=mode)
        for scenario in ("a", "b"):
            for trial in range(full.trials):
                for generation in range(full.generations):
                    seeds.update(training_seeds(campaign, scenario, trial, generation).tolist())
                    policy = policy_seeds(campaign, scenario, trial, generation, full.population)
                    seeds.update(() if policy is None else policy.ravel().tolist())
    return seeds


def test_every_development_use_is_inside_the_development_range():
    for name, seeds in DEVELOPMENT_USES.items():
        assert set(seeds) <= set(DEVELOPMENT), name


def test_the_protocol_is_the_thesis_test_seeds_at_every_scale():
    assert parse_seeds(TEST_SEEDS) == list(PROTOCOL) == list(range(1000, 1030))
    assert all(parse_seeds(scale.test_seeds) == list(PROTOCOL) for scale in SCALES.values())


def test_the_seeds_of_every_purpose_are_pairwise_disjoint():
    training = full_scale_training(0) | full_scale_training(1)
    assert len(training) > 100_000  # the fresh-actions seeds are in
    uses = {**{name: set(seeds) for name, seeds in RANGES.items()}, "full-scale training (campaign seeds 0, 1)": training,
            "calibration's beta-zone check": set(beta_zone_seeds(Budget().seed).tolist())}
    assert overlaps(uses) == []


def test_an_overlap_is_found():
    """The assertion can fail: a use that strays into the test seeds is named, with the seeds."""
    planted = {"protocol": set(PROTOCOL), "development": set(DEVELOPMENT), "tuning on 1025-1034": set(range(1025, 1035))}
    assert overlaps(planted) == ["protocol and tuning on 1025-1034 share [1025, 1026, 1027]"]
