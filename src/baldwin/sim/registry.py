"""What a world kind is, said once: one frozen record per kind and the registry of them.

Everything outside this module and the world modules (scenario_*, lifetime_*, reference/) asks the
record of `cfg.scenario` instead of branching on it: kernels, names, the per-lifetime extra columns,
the fitness of 2.3.3, how a lifetime is described, which reference and Gymnasium environment belong
to it. A new world kind is a new record here (docs/scenarios.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from baldwin.config import COLOURS, ScenarioConfig
from baldwin.config.genome import GenomeLayout
from baldwin.fitness import capture_score, fitness_a, fitness_b, phase_energy
from baldwin.learn.registry import MODEL_A, MODEL_A_BEARING, MODEL_B, LearnerKind
from baldwin.sim import arena_a, arena_b, lifetime_a, lifetime_b, scenario_a, scenario_b, scripted

PopulationResult = Any  # simulate.PopulationResult, which sits above this module


@dataclass(frozen=True)
class ExtraColumns:
    """Named per-lifetime floats a world keeps beside the common results (store, tests.csv): each
    entry a name, whether it holds one value per phase or one per lifetime, and whether it counts."""

    entries: tuple[tuple[str, bool, bool], ...] = ()
    """(name, one value per phase, a count) of each column, in storage order."""
    shown: tuple[tuple[str, str], ...] = ()
    """(tests.csv column, entry name) of the entries tests.csv shows after the counts, in order."""

    def width(self, n_phases: int) -> int:
        return sum(n_phases if per_phase else 1 for _, per_phase, _ in self.entries)

    def pack(self, extra: dict[str, np.ndarray], n: int) -> np.ndarray:
        """(n, width) floats from a PopulationResult's `extra`, in entry order."""
        if not self.entries:
            return np.zeros((n, 0))
        return np.column_stack([extra[name] for name, _, _ in self.entries]).astype(float)

    def split(self, packed: np.ndarray, n_phases: int) -> dict[str, np.ndarray]:
        """The inverse of `pack`: name -> (n,) or (n, phases) array."""
        packed = np.atleast_2d(packed)
        out, at = {}, 0
        for name, per_phase, _ in self.entries:
            width = n_phases if per_phase else 1
            out[name] = packed[:, at : at + width] if per_phase else packed[:, at]
            at += width
        return out

    def csv_columns(self, n_phases: int) -> list[str]:
        per_phase = {name: p for name, p, _ in self.entries}
        return [f"{column}_{k}" if per_phase[name] else column
                for column, name in self.shown for k in (range(1, n_phases + 1) if per_phase[name] else [None])]

    def csv_values(self, split: dict[str, np.ndarray], i: int) -> list:
        """Row i's shown values: counts as integers, the rest as exact floats."""
        kinds = {name: integer for name, _, integer in self.entries}
        row = []
        for _, name in self.shown:
            values = np.atleast_1d(split[name][i])
            row += [int(v) if kinds[name] else repr(float(v)) for v in values]
        return row


@dataclass(frozen=True)
class Kernels:
    """A world's kernels in one build (sim/options.py): `full` runs any world; `plain` only one
    without the optional features, whose code it leaves out of the compile."""

    population: Callable
    """One lifetime per genome; releases the GIL, so threads can share rows out."""
    lifetime: Callable
    """One lifetime with its decision log (equivalence tests, traces)."""
    scripted: Callable
    """The scripted strategies' population kernel: (*scripted_args, arena keys, policy keys, *outputs)."""
    learned: Callable
    """`population`, with one more output: each genome with the weights its lifetime ended with."""


@dataclass(frozen=True)
class LearnerBuild:
    """A learner as one world kind runs it: the record and its kernels in both builds."""

    learner: LearnerKind
    full: Kernels
    plain: Kernels


@dataclass(frozen=True)
class WorldKind:
    """One world kind: its genome, kernels, names and the rules that finish a lifetime's outputs."""

    id: str
    """The kind's id, the `scenario` key of its TOML files (`a`, `b`)."""
    title: str
    """Its name in reports."""
    layout: GenomeLayout
    """The genome layout of its default learner (a scenario's own: `simulate.layout_for`)."""
    params: Callable[[ScenarioConfig], np.ndarray]
    """The scenario record as the flat float array the kernels read."""
    full: Kernels
    """Its default learner's kernels for any world."""
    plain: Kernels
    """Its default learner's kernels for a world without the optional features: the same results, a
    shorter compile."""
    arena: Callable
    """The population kernel with companions in each arena (`[robots]`, sim/arena_*.py)."""
    action_names: tuple[str, ...]
    """The actions of the first head, by index."""
    target_names: tuple[str, ...]
    """The second head's choices (B's target colours); () without one."""
    count_names: tuple[str, ...]
    """The columns of a lifetime's per-phase counters."""
    per_phase_battery: bool
    """Whether the kernels also report the battery summed per phase."""
    extra: ExtraColumns
    """The world's own per-lifetime columns beside the common results."""
    finish: Callable[[ScenarioConfig, PopulationResult, Any], None]
    """Fills a result's fitness and extra columns from the kernels' raw outputs."""
    describe: Callable[[PopulationResult, int], dict]
    """The world's part of one lifetime's record (`PopulationResult.lifetime`)."""
    fitness_equations: str
    """The thesis's equations its fitness follows, as reports name them."""
    strategies: tuple[str, ...]
    """The names of its scripted strategies (sim/scripted.py)."""
    scripted_args: Callable
    """The scripted kernel's leading arguments for (cfg, strategy index, env -> strategy or None)."""
    target_kinds: Callable[[ScenarioConfig], list[str]]
    """What a target marker is, by kind index (A: the environment of a pack; B: a colour)."""
    rewarded: Callable[[ScenarioConfig], list[str]]
    """The rewarded target of each phase; [] for a world without one."""
    drawn_target_radius_m: Callable[[ScenarioConfig], float]
    """A target's radius in a replay, metres."""
    reference: str
    """The module of its independent plain-Python implementation."""
    env_id: str
    """Its Gymnasium id."""
    learners: tuple[LearnerBuild, ...] = ()
    """The learners it runs besides the default one (`full`, `plain` and `layout` are that one's)."""

    @property
    def n_counts(self) -> int:
        return len(self.count_names)

    @property
    def decision_width(self) -> int:
        """Columns of a decision-log row: start tick, action, and the target when there is one."""
        return 2 + bool(self.target_names)

    @property
    def n_probabilities(self) -> int:
        return len(self.action_names) + len(self.target_names)

    def phase_labels(self, cfg: ScenarioConfig) -> list[str]:
        rewarded = self.rewarded(cfg)
        return [f"{env} ({rewarded[i].lower()})" if rewarded else env for i, env in enumerate(cfg.time.phases)]

    def learner_build(self, cfg: ScenarioConfig) -> LearnerBuild:
        """The learner `cfg`'s `[learner] model` names, with its kernels."""
        return next(b for b in self.learners if b.learner.id == cfg.learner.model)

    def kernels(self, cfg: ScenarioConfig) -> Kernels:
        """The build that runs `cfg`'s learner: plain unless `cfg` has a section of an optional feature."""
        build = self.learner_build(cfg)
        return build.full if cfg.present_options else build.plain

    def reference_module(self):
        import importlib

        return importlib.import_module(self.reference)


# ---- Scenario A (2.1.1): survival foraging


def _finish_a(cfg: ScenarioConfig, result: PopulationResult, _phase_battery) -> None:
    result.fitness = fitness_a(result.survived, result.ticks, cfg.time.lifetime_ticks, result.mean_energy,  # eqs. 2.1-2.2
                               cfg.fitness.energy_over)


def _describe_a(result: PopulationResult, i: int) -> dict:
    return {"actions": {name: result.per_phase(i, name) for name in scenario_a.ACTION_NAMES},
            "captures": result.per_phase(i, "CAPTURED"), "penalties": result.per_phase(i, "PENALTY")}


def _scripted_args_a(cfg, strategy, env_strategy) -> tuple:
    """phase-oracle plays env_strategy[env] in each environment (search-capture where unnamed)."""
    names, table = scripted.STRATEGIES_A, env_strategy or {}
    plays = np.array([names.index(table.get(env, "search-capture")) for env in cfg.env_names], dtype=np.int64)
    give_up = max(e.reactivation_ticks for e in cfg.envs.values())
    return scenario_a.params_a(cfg), strategy, plays, give_up


# ---- Scenario B (2.1.2): the multi-colour contextual task


def _finish_b(cfg: ScenarioConfig, result: PopulationResult, phase_battery: np.ndarray) -> None:
    first = scenario_b.COUNT_CAPTURED
    captured = result.counts[:, :, first : first + scenario_b.N_COLOURS]
    rewarded = np.array([COLOURS.index(c) for c in _rewarded_b(cfg)])
    correct = np.take_along_axis(captured, rewarded[None, :, None], axis=2)[:, :, 0]
    wrong = captured.sum(axis=2) - correct
    energy = phase_energy(phase_battery, result.ticks, cfg.time.phase_lengths, cfg.battery.capacity_units,
                          cfg.fitness.phase_energy_over)
    score = capture_score(correct.sum(axis=1), wrong.sum(axis=1), cfg.fitness.no_capture_score,
                          _max_captures_b(cfg) if cfg.fitness.score_over == "max_captures" else None)
    result.fitness = fitness_b(result.survived, result.ticks, cfg.time.lifetime_ticks, energy.mean(axis=1), score)  # eqs. 2.3-2.4
    result.extra = {"score": score, "phase_energy": energy, "correct_per_phase": correct, "wrong_per_phase": wrong}


def _describe_b(result: PopulationResult, i: int) -> dict:
    captures = {c: result.per_phase(i, f"CAPTURED_{c}") for c in COLOURS}
    captures["correct"] = [int(v) for v in result.extra["correct_per_phase"][i]]
    captures["wrong"] = [int(v) for v in result.extra["wrong_per_phase"][i]]
    return {"actions": {name: result.per_phase(i, name) for name in scenario_b.ACTION_NAMES},
            "targets": {c: result.per_phase(i, f"TARGET_{c}") for c in COLOURS},
            "captures": captures, "penalties": result.per_phase(i, "PENALTY"),
            "score": float(result.extra["score"][i]),
            "phase_energy": [float(v) for v in result.extra["phase_energy"][i]]}


def _scripted_args_b(cfg, strategy, _env_strategy) -> tuple:
    return scenario_b.params_b(cfg), strategy


def _max_captures_b(cfg: ScenarioConfig) -> float:
    """The most correct captures the schedule allows: per phase, each ColorBot of the rewarded colour
    once every reactivation_ticks."""
    colours = [b.colour for b in cfg.bots.layout]
    most = sum(colours.count(c) * (n // cfg.bots.reactivation_ticks) for c, n in zip(_rewarded_b(cfg), cfg.time.phase_lengths))
    return float(max(most, 1))  # a schedule whose rewarded colours are absent allows none


def _rewarded_b(cfg: ScenarioConfig) -> list[str]:
    return [cfg.envs[env].rewarded_colour for env in cfg.time.phases]


MODEL_A_BUILD = LearnerBuild(
    MODEL_A,
    Kernels(lifetime_a.population_a, lifetime_a.lifetime_a, scripted.scripted_population_a,
            lifetime_a.learned_population_a),
    Kernels(lifetime_a.population_a_plain, lifetime_a.lifetime_a_plain, scripted.scripted_population_a_plain,
            lifetime_a.learned_population_a_plain))
MODEL_A_BEARING_BUILD = LearnerBuild(  # the scripted strategies have no learner: A's
    MODEL_A_BEARING,
    Kernels(lifetime_a.population_a_bearing, lifetime_a.lifetime_a_bearing, scripted.scripted_population_a,
            lifetime_a.learned_population_a_bearing),
    Kernels(lifetime_a.population_a_bearing_plain, lifetime_a.lifetime_a_bearing_plain,
            scripted.scripted_population_a_plain, lifetime_a.learned_population_a_bearing_plain))
MODEL_B_BUILD = LearnerBuild(
    MODEL_B,
    Kernels(lifetime_b.population_b, lifetime_b.lifetime_b, scripted.scripted_population_b,
            lifetime_b.learned_population_b),
    Kernels(lifetime_b.population_b_plain, lifetime_b.lifetime_b_plain, scripted.scripted_population_b_plain,
            lifetime_b.learned_population_b_plain))

WORLDS: dict[str, WorldKind] = {
    "a": WorldKind(
        id="a", title="Scenario A: energy survival foraging", layout=MODEL_A.layout, params=scenario_a.params_a,
        full=MODEL_A_BUILD.full, plain=MODEL_A_BUILD.plain, learners=(MODEL_A_BUILD, MODEL_A_BEARING_BUILD),
        arena=arena_a.arena_population_a, action_names=scenario_a.ACTION_NAMES, target_names=(),
        count_names=scenario_a.COUNT_NAMES, per_phase_battery=False, extra=ExtraColumns(),
        finish=_finish_a, describe=_describe_a, fitness_equations="eq. 2.1/2.2",
        strategies=scripted.STRATEGIES_A, scripted_args=_scripted_args_a,
        target_kinds=lambda cfg: list(cfg.env_names), rewarded=lambda cfg: [],
        drawn_target_radius_m=lambda cfg: 0.06,  # a battery pack of about 0.065 m [A-capture]
        reference="baldwin.reference.scenario_a", env_id="baldwin/ForagingA-v0"),
    "b": WorldKind(
        id="b", title="Scenario B: multi-colour contextual task", layout=MODEL_B.layout, params=scenario_b.params_b,
        full=MODEL_B_BUILD.full, plain=MODEL_B_BUILD.plain, learners=(MODEL_B_BUILD,),
        arena=arena_b.arena_population_b, action_names=scenario_b.ACTION_NAMES, target_names=COLOURS,
        count_names=scenario_b.COUNT_NAMES, per_phase_battery=True,
        extra=ExtraColumns((("score", False, False), ("phase_energy", True, False),
                            ("correct_per_phase", True, True), ("wrong_per_phase", True, True)),
                           shown=(("correct", "correct_per_phase"), ("wrong", "wrong_per_phase"), ("score", "score"))),
        finish=_finish_b, describe=_describe_b, fitness_equations="eq. 2.3/2.4",
        strategies=scripted.STRATEGIES_B, scripted_args=_scripted_args_b,
        target_kinds=lambda cfg: list(COLOURS), rewarded=_rewarded_b,
        drawn_target_radius_m=lambda cfg: cfg.physics.body_radius_m,  # ColorBots are foot-bots
        reference="baldwin.reference.scenario_b", env_id="baldwin/ColorsB-v0"),
}


def world(cfg_or_id: ScenarioConfig | str) -> WorldKind:
    """The world kind's record.

    Args:
        cfg_or_id: a scenario record (its `scenario` kind is looked up) or a kind id (`a`, `b`).

    Returns:
        The kind's record from `WORLDS`.

    Raises:
        ValueError: an unknown kind.
    """
    kind = cfg_or_id if isinstance(cfg_or_id, str) else cfg_or_id.scenario
    try:
        return WORLDS[kind]
    except KeyError:
        raise ValueError(f"unknown world kind {kind!r}: use one of {', '.join(WORLDS)}") from None
