"""Calibrate Scenario A's open constants against the thesis's first generation (Table 4.1).

A population of random genomes (Table 4.5 ranges), each on its own simulation seed, should survive
the full lifetime at about the thesis's generation-1 rate (21.8 %) with mean fitness about 0.70.
This sweeps the constants the thesis leaves open and prints both figures for each setting:

    python scripts/calibrate_a.py                      # the shipped scenario only
    python scripts/calibrate_a.py --sweep              # the grid recorded in docs/assumptions.md
"""

from __future__ import annotations

import argparse
import itertools
import tomllib
from importlib import resources

import numpy as np

from baldwin import rng
from baldwin.config import scenario_from_dict
from baldwin.evolve.genome import LAYOUT_A
from baldwin.simulate import run_population

THESIS_SURVIVAL, THESIS_MEAN_FITNESS = 0.218, 0.6956


def evaluate(overrides: dict, n: int, seed: int) -> tuple[float, float]:
    base = tomllib.loads(resources.files("baldwin.scenarios").joinpath("a.toml").read_text())
    for dotted, value in overrides.items():
        section, key = dotted.split(".")
        base[section][key] = value
    cfg = scenario_from_dict(base, "calibration")
    genomes = LAYOUT_A.random(rng.derive_key("calibrate-a", seed), n)
    result = run_population(cfg, genomes, np.arange(n) + 10_000 * seed)
    return float(result.survived.mean()), float(result.fitness.mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--population", type=int, default=1000, help="random genomes per setting")
    parser.add_argument("--sweep", action="store_true", help="sweep capture gain and initial battery")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    grid = [{}]
    if args.sweep:  # capture gain and birth battery, with the reward scale tied to one capture
        gains, starts = [14.0, 15.0, 16.0, 16.5, 17.0, 18.0, 20.0], [0.5, 0.75, 1.0]
        grid = [
            {"packs.capture_gain_units": g, "reward.energy_scale_units": g, "battery.initial_fraction": s}
            for g, s in itertools.product(gains, starts)
        ]
        grid += [{"reward.energy_scale_units": r} for r in (1.0, 100.0, 300.0, 1000.0)]
    print(f"thesis generation 1: survival {THESIS_SURVIVAL:.1%}, mean fitness {THESIS_MEAN_FITNESS:.3f}")
    for overrides in grid:
        survival, fitness = evaluate(overrides, args.population, args.seed)
        label = ", ".join(f"{k}={v}" for k, v in overrides.items()) or "shipped a.toml"
        print(f"{label:60s} survival {survival:6.1%}  mean fitness {fitness:.3f}")


if __name__ == "__main__":
    main()
