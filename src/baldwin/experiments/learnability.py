"""Learnability: with learning on and no evolution, does the behaviour 2.1.1 / 2.1.2 designs emerge?

A few documented hand-set genomes (docs/assumptions.md [learnability]) learn in one-task worlds:

  midpoint  every meta-gene at the middle of its Table 4.5 range, linear networks, zero weights;
  patient   the midpoint with gamma 0.95, every learning rate 0.05 and beta 1 / 2 / 5: a slow learner
            that values the future (A's ENV2 strategy pays only through a discounted capture);
  explorer  the midpoint with gamma 0.7, every learning rate 0.3, beta 1 / 3 / 10, en 0.4 / 0.8:
            exploits at a high beta input, explores at a low one (B's re-adaptation).

The checks (`learnability_violations`), on seeds of the development range (a calibration
constraint tunes on them):

  B  in lives of TYPE1 only, YELLOW is at least 10x the other captures in their last third, summed
     over 100 seeds (midpoint, patient, explorer); after TYPE1 a double-length TYPE2, the explorer's
     RED captures are at least 3x the others in the last third and average at least 30 a life;
  A  in a life of ENV2 only, the patient learner's P(WAIT) at the decisions after a capture rises by
     more than 0.1 from the first to the last quarter of them (mean over 4 seeds).
"""

from __future__ import annotations

import numpy as np

from baldwin.config import ScenarioConfig, with_schedule
from baldwin.config import genome as g
from baldwin.config.genome import LAYOUT_A, LAYOUT_B, GenomeLayout
from baldwin.experiments.seeds import DEVELOPMENT
from baldwin.simulate.trace import record
from baldwin.sim.scenario_a import CAPTURE, WAIT
from baldwin.sim.scenario_b import COUNT_CAPTURED, GREEN, RED, YELLOW
from baldwin.simulate import run_population

RATES = [g.ALPHA1, g.ALPHA2, g.P1, g.P2]
B_SEEDS = DEVELOPMENT[:100]
"""So many that no single life decides a check: the midpoint survives 7-9 % of one-colour B lives
(on 20 seeds one or none), and where beta cannot move 1-5 % of the explorer's lives still re-adapt."""
B_PHASE_TICKS = 7200
B_MIN_RED_PER_LIFE = 30
"""RED captures per life in the switch world's last third: the shipped explorer averages 75-89 over
blocks of 100 development seeds, 1.4-5.5 where beta cannot move (tests/test_learnability.py)."""
A_SEEDS = DEVELOPMENT[:4]


def midpoint(layout: GenomeLayout) -> np.ndarray:
    x = (layout.low + layout.high) / 2
    x[layout.slices["actor_linear"].start :] = 0.0
    x[[g.ACTOR_HIDDEN, g.CRITIC_HIDDEN]] = 0
    return layout.check(x)


def patient(layout: GenomeLayout) -> np.ndarray:
    x = midpoint(layout)
    x[g.GAMMA] = 0.95
    x[RATES] = 0.05
    x[[g.BETA1, g.BETA2, g.BETA3]] = (1.0, 2.0, 5.0)
    return layout.check(x)


def explorer(layout: GenomeLayout) -> np.ndarray:
    x = midpoint(layout)
    x[g.GAMMA] = 0.7
    x[RATES] = 0.3
    x[[g.BETA1, g.BETA2, g.BETA3, g.EN1, g.EN2]] = (1.0, 3.0, 10.0, 0.4, 0.8)
    return layout.check(x)


GENOMES = {"midpoint": midpoint, "patient": patient, "explorer": explorer}


def captures_by_phase(cfg: ScenarioConfig, phases: list[str], genome: np.ndarray) -> np.ndarray:
    """Scenario B: (phase, colour) captures summed over B_SEEDS in a world of these 7,200-tick phases."""
    world = with_schedule(cfg, phases, B_PHASE_TICKS)
    result = run_population(world, np.tile(genome, (len(B_SEEDS), 1)), np.array(B_SEEDS))
    return result.counts[:, :, COUNT_CAPTURED : COUNT_CAPTURED + 3].sum(axis=0)


def p_wait_after_captures(cfg: ScenarioConfig, genome: np.ndarray, seed: int) -> np.ndarray:
    """Scenario A: P(WAIT) at each decision that follows a capture, in a 10,800-tick life of ENV2 only."""
    trace = record(with_schedule(cfg, ["ENV2"] * 4, 2700), genome, seed)
    actions, rewards = np.asarray(trace.decisions["action"]), np.asarray(trace.decisions["reward"])
    gain = cfg.packs.capture_gain_units / cfg.reward.energy_scale_units
    captured = (actions[:-1] == CAPTURE) & (rewards[:-1] > 0.5 * gain)
    return trace.probs[1:][captured, WAIT]


def wait_rise(cfg: ScenarioConfig) -> tuple[float, float]:
    """Mean over A_SEEDS of the patient learner's P(WAIT) after captures, first and last quarter."""
    early, late = [], []
    for seed in A_SEEDS:
        p = p_wait_after_captures(cfg, patient(LAYOUT_A), seed)
        quarter = max(1, len(p) // 4)
        early.append(float(p[:quarter].mean()) if len(p) else 0.0)
        late.append(float(p[-quarter:].mean()) if len(p) else 0.0)
    return float(np.mean(early)), float(np.mean(late))


def learnability_violations(cfg: ScenarioConfig) -> list[str]:
    """What of the module docstring's checks does not hold in `cfg`; empty when all does (the checks
    are Model A's and Model B's, by the learner's id: another learner has none)."""
    return CHECKS.get(cfg.learner.model, lambda cfg: [])(cfg)


def _violations_a(cfg: ScenarioConfig) -> list[str]:
    early, late = wait_rise(cfg)
    if not late > early + 0.1:
        return [f"ENV2 only: the patient learner's P(WAIT) after a capture goes {early:.2f} -> {late:.2f}, "
                "it does not rise by 0.1"]
    return []


def _violations_b(cfg: ScenarioConfig) -> list[str]:
    bad = []
    for name, make in GENOMES.items():
        late = captures_by_phase(cfg, ["TYPE1"] * 3, make(LAYOUT_B))[2]
        if not (late[YELLOW] > 100 and late[YELLOW] >= 10 * (late[RED] + late[GREEN])):
            bad.append(f"TYPE1 only: {name} captures {late.tolist()} (Y, R, G) in the last third")
    late = captures_by_phase(cfg, ["TYPE1", "TYPE2", "TYPE2"], explorer(LAYOUT_B))[2]
    if not (late[RED] >= B_MIN_RED_PER_LIFE * len(B_SEEDS) and late[RED] >= 3 * (late[YELLOW] + late[GREEN])):
        bad.append(f"TYPE1 then TYPE2: the explorer captures {late.tolist()} (Y, R, G) late in TYPE2")
    return bad


CHECKS = {"a": _violations_a, "b": _violations_b}
"""The learnability checks of each world kind (module docstring)."""
