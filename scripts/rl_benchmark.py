"""Standard RL agents against the evolved learners on the test protocol, as the tables of docs/rl.md.

    python scripts/rl_benchmark.py --run-a RUN_A --run-b RUN_B --budgets 20000,100000 --out rl_benchmark.md

For each scenario: PPO, A2C and DQN (on B through envs.wrappers.FlattenAction) at each budget of
training decisions, PPO with the phase as an oracle observation (envs.wrappers.PhaseObservation; not
the thesis's state), then the no-evolution actor-critic, the evolved last-generation elites of RUN
(every trial's, a reproduction's run directory) the scripted search-capture and the scripted oracle, all on the test seeds
1000-1029: survival, fitness and per-phase behaviour (A: the WAIT share of the acting ticks in ENV1
and ENV2 phases; B: per phase, captures of the rewarded colour and of the others, per lifetime).
Needs the [rl] extra; prints the machine and the wall time of every row.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np

from baldwin.analysis import tables as table_module
from baldwin.analysis.generalisation import finished_run
from baldwin.analysis.tables import markdown_table
from baldwin.cli.scripts import Parser, run
from baldwin.config import load_scenario
from baldwin.envs.agents import ALGORITHMS, agent_policy, train_agent
from baldwin.envs.policies import evaluate_policy
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import load_run
from baldwin.experiments.baselines import NO_EVOLUTION, baseline_results
from baldwin.experiments.bench import machine
from baldwin.experiments.protocol import TEST_SEEDS, parse_seeds
from baldwin.store.files import write_atomically
from baldwin.simulate import run_population

SCRIPTED = {"a": ("search-capture", "phase-oracle"), "b": ("capture-rewarded",)}
"""The scripted strategies shown (experiments/baselines.py); the oracles are told the phase."""
ORACLES = ("phase-oracle", "capture-rewarded")


def behaviour(cfg, result) -> str:
    names = result.count_names
    counts = result.counts.sum(axis=0)  # (phases, counters) over the lifetimes
    if cfg.scenario == "a":
        acting = [names.index(f"TICKS_{a}") for a in ("SEARCH", "WAIT", "CAPTURE")]
        shares = []
        for env in cfg.envs:
            rows = [i for i, e in enumerate(cfg.time.phases) if e == env]
            ticks = counts[rows][:, acting].sum(axis=0)
            shares.append(f"{env} {100 * ticks[1] / max(ticks.sum(), 1):.0f} %")
        return ", ".join(shares)
    colours = [n.removeprefix("CAPTURED_") for n in names if n.startswith("CAPTURED_")]
    parts = []
    for phase, env in enumerate(cfg.time.phases):
        rewarded = cfg.envs[env].rewarded_colour
        right = counts[phase, names.index(f"CAPTURED_{rewarded}")] / len(result.fitness)
        wrong = sum(counts[phase, names.index(f"CAPTURED_{c}")] for c in colours if c != rewarded) / len(result.fitness)
        parts.append(f"{right:.1f} / {wrong:.1f}")
    return " · ".join(parts)


def last_elites(cfg, run_dir: Path, seeds: list[int]):
    run = load_run(run_dir)
    try:
        genomes = table_module.load(run).elites["last"]
    finally:
        run.store.close()
    return run_population(cfg, np.repeat(genomes, len(seeds), axis=0), np.tile(seeds, len(genomes))), len(genomes)


def rows_of(scenario: str, run_dir: Path, budgets: list[int], seeds: list[int]) -> list[list]:
    cfg = load_scenario(scenario)
    rows = []

    def add(agent, budget, start, result):
        wall = time.perf_counter() - start
        rows.append([agent, budget, f"{wall:.0f}", float(result.survived.mean()), float(result.fitness.mean()),
                     behaviour(cfg, result)])
        print(f"  {scenario} {agent} {budget}: survival {rows[-1][3]:.2f}, fitness {rows[-1][4]:.3f} ({wall:.0f} s)", flush=True)

    for budget in budgets:
        for algorithm, oracle in [(a, False) for a in ALGORITHMS] + [("ppo", True)]:
            start = time.perf_counter()
            trained = train_agent(cfg, algorithm, budget, phase_oracle=oracle)
            result = evaluate_policy(cfg, agent_policy(trained, cfg), seeds, with_phases=True)
            add(algorithm.upper() + (" + phase (oracle)" if oracle else ""), f"{trained.decisions:,}", start, result)
    start = time.perf_counter()
    _, scripted = baseline_results(cfg, seeds)  # A's phase-oracle plays each environment's best fixed strategy
    add("no-evolution actor-critic", "", start, scripted[NO_EVOLUTION])
    start = time.perf_counter()
    result, n = last_elites(cfg, run_dir, seeds)
    add(f"evolved last elites ({n} trials)", "", start, result)
    for name in SCRIPTED[scenario]:
        add(f"scripted {name}" + (" (oracle)" if name in ORACLES else ""), "", time.perf_counter(), scripted[name])
    return rows


def parse_budgets(text: str) -> list[int]:
    """`--budgets 20000,100000`: training decisions, each a positive integer of at most 10^9."""
    parts = text.split(",")
    if not all(re.fullmatch(r"[0-9]{1,10}", p) and 1 <= int(p) <= 10**9 for p in parts):
        raise BaldwinError(f"--budgets {text[:40]!r}: give training decisions, comma-separated integers in [1, 10^9]")
    return [int(p) for p in parts]


def check_run(scenario: str, run_dir: Path) -> None:
    """Refuse a --run-X that is not an evolved and tested run of Scenario X."""
    found = finished_run(run_dir)
    if found is None:
        raise BaldwinError(f"--run-{scenario} {run_dir} is not an evolved and tested run: give a reproduction's run "
                           "directory (`baldwin reproduce`, or `baldwin evolve` then `baldwin test`)")
    kind = found.scenario.scenario
    found.store.close()
    if kind != scenario:
        raise BaldwinError(f"--run-{scenario} {run_dir} is a run of Scenario {kind.upper()}, not {scenario.upper()}")


def main() -> None:
    parser = Parser(prog="scripts/rl_benchmark.py", description=__doc__.splitlines()[0])
    parser.add_argument("--run-a", type=Path, required=True, help="a run directory of Scenario A (evolved and tested)")
    parser.add_argument("--run-b", type=Path, required=True, help="a run directory of Scenario B")
    parser.add_argument("--budgets", default="20000,100000", help="training decisions, comma-separated")
    parser.add_argument("--seeds", default=TEST_SEEDS)
    parser.add_argument("--out", type=Path, default=Path("rl_benchmark.md"))
    args = parser.parse_args()
    budgets, seeds = parse_budgets(args.budgets), parse_seeds(args.seeds)
    for scenario, run_dir in (("a", args.run_a), ("b", args.run_b)):  # before minutes of training, not after
        check_run(scenario, run_dir)
    text = [f"Machine: {machine()}; test seeds {args.seeds}; budgets {args.budgets} decisions.\n"]
    behaviour_head = {"a": "WAIT share of acting ticks", "b": "rewarded / other captures per life, per phase"}
    for scenario, run_dir in (("a", args.run_a), ("b", args.run_b)):
        rows = rows_of(scenario, run_dir, budgets, seeds)
        text.append(f"Scenario {scenario.upper()}:\n\n" + markdown_table(
            ["agent", "training decisions", "wall s", "survival", "fitness", behaviour_head[scenario]], rows) + "\n")
    write_atomically(args.out, "\n".join(text))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    run(main)
