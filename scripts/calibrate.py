"""Calibrate a scenario's open constants against the thesis's first generation (Tables 4.1, 4.3).

A population of random genomes (Table 4.5 ranges), each on its own simulation seed, should survive
the full lifetime at about the thesis's generation-1 rate with about its mean fitness:
Scenario A 21.8 % and 0.696, Scenario B 0.7 % and 0.686. This prints both figures for the shipped
scenario, or for each cell of the grid recorded in docs/assumptions.md:

    python scripts/calibrate.py a            # shipped a.toml, 1,000 random genomes
    python scripts/calibrate.py b --sweep    # the Scenario B grid
"""

from __future__ import annotations

import argparse
import itertools
import tomllib
from importlib import resources

import numpy as np

from baldwin import rng
from baldwin.config import scenario_from_dict
from baldwin.evolve.genome import LAYOUTS
from baldwin.simulate import run_population

THESIS = {"a": (0.218, 0.6956), "b": (0.007, 0.6864)}  # generation-1 survival and mean fitness


def sweep_grid(scenario: str) -> list[dict]:
    if scenario == "a":  # capture gain and birth battery, with the reward scale tied to one capture
        gains, starts = [14.0, 15.0, 16.0, 16.5, 17.0, 18.0, 20.0], [0.5, 0.75, 1.0]
        grid = [{"packs.capture_gain_units": g, "reward.energy_scale_units": g, "battery.initial_fraction": s}
                for g, s in itertools.product(gains, starts)]
        return grid + [{"reward.energy_scale_units": r} for r in (1.0, 100.0, 300.0, 1000.0)]
    penalties, movement, scales = [0.05, 0.1, 0.2, 0.5], [0.1, 0.5], [1.0, 2.0, 3.0]
    return [{"actions.capture_penalty_units": p, "actions.movement_cost_per_m": m, "reward.energy_scale_units": r}
            for p, m, r in itertools.product(penalties, movement, scales)]


def evaluate(scenario: str, overrides: dict, n: int, seed: int) -> tuple[float, float]:
    base = tomllib.loads(resources.files("baldwin.scenarios").joinpath(f"{scenario}.toml").read_text())
    for dotted, value in overrides.items():
        section, key = dotted.split(".")
        base[section][key] = value
    cfg = scenario_from_dict(base, "calibration")
    genomes = LAYOUTS[scenario].random(rng.derive_key(f"calibrate-{scenario}", seed), n)
    result = run_population(cfg, genomes, np.arange(n) + 10_000 * seed)
    return float(result.survived.mean()), float(result.fitness.mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenario", choices=sorted(THESIS))
    parser.add_argument("--population", type=int, default=None, help="random genomes per setting (A 1,000; B 4,000)")
    parser.add_argument("--sweep", action="store_true", help="evaluate the grid of docs/assumptions.md")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    n = args.population or (1000 if args.scenario == "a" else 4000)
    survival, fitness = THESIS[args.scenario]
    print(f"thesis generation 1, scenario {args.scenario}: survival {survival:.2%}, mean fitness {fitness:.3f}")
    for overrides in sweep_grid(args.scenario) if args.sweep else [{}]:
        survival, fitness = evaluate(args.scenario, overrides, n, args.seed)
        label = ", ".join(f"{k}={v}" for k, v in overrides.items()) or f"shipped {args.scenario}.toml"
        print(f"{label:90s} survival {survival:7.2%}  mean fitness {fitness:.3f}")


if __name__ == "__main__":
    main()
