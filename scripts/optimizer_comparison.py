"""Optimizers on the same protocol: each one's last elites against the GA's, pooled over campaign seeds,
and the best-so-far fitness per generation (docs/optimizers.md).

    python scripts/optimizer_comparison.py runs/a_cmaes runs/b_cmaes ... --base runs/base --out docs/optimizers

Each positional directory is the --out of `baldwin reproduce --scenario TOML --campaign-seeds ...`
with a TOML whose `[evolution] optimizer` names the optimizer; `--base` is the --out of
`baldwin reproduce --campaign-seeds ...` (the thesis's GA on `a` and `b`). Writes into --out:
comparison.md and .csv (analysis/replication.py: last against first elites, and each run's last
elites against the GA's of its scenario, Holm per measure over the table), trials.csv (every trial's
first and last elite on the test seeds, the data behind the table) and best_so_far.csv / .png (the
best training fitness of each trial up to each generation, its mean over the trials with a 95 %
normal interval) and robot_ticks.csv (what each run's evolution simulated). Inputs are checked as
scripts/replication_tables.py checks them, and everything is computed before --out is written.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from baldwin.analysis.page_data import trials_text
from baldwin.analysis.replication import against_base, pooled_table, seeds_in
from baldwin.cli.scripts import Parser, run
from baldwin.errors import BaldwinError
from baldwin.evolve.campaign import load_run
from baldwin.store import STORE_NAME
from baldwin.store.files import write_atomically


def best_so_far(outs: list[Path]) -> tuple[list[list], list[list]]:
    """(scenario, optimizer, campaign seed, trial, generation, best fitness so far) of every run, and
    (scenario, optimizer, campaign seed, robot-ticks its evolution simulated) of every run."""
    rows, costs = [], []
    for out in outs:
        for seed, directory in seeds_in(out).items():
            for store in sorted(directory.glob(f"*/{STORE_NAME}")):
                run = load_run(store.parent)
                with run.store:
                    table = np.zeros((run.campaign.trials, run.campaign.generations))
                    for trial, generation, best, *_ in run.store.generation_rows():
                        table[trial, generation] = best
                    ticks = run.store.db.execute("SELECT SUM(robot_ticks) FROM generations").fetchone()[0]
                for trial, values in enumerate(np.maximum.accumulate(table, axis=1)):
                    rows += [[run.scenario.scenario, run.ga.optimizer, seed, trial + 1, g + 1, repr(float(v))]
                             for g, v in enumerate(values)]
                costs.append([run.scenario.scenario, run.ga.optimizer, seed, int(ticks)])
    return rows, costs


def figure(rows: list[list]) -> bytes:
    """The best-so-far figure as PNG bytes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenarios = sorted({r[0] for r in rows})
    fig, axes = plt.subplots(1, len(scenarios), figsize=(5.2 * len(scenarios), 3.6), squeeze=False)
    for ax, scenario in zip(axes[0], scenarios):
        for optimizer in ("ga", "cmaes", "random-search"):
            mine = [r for r in rows if r[0] == scenario and r[1] == optimizer]
            if not mine:
                continue
            generations = max(r[4] for r in mine)
            values = np.array([float(r[5]) for r in mine]).reshape(-1, generations)
            mean, half = values.mean(axis=0), 1.96 * values.std(axis=0, ddof=1) / np.sqrt(len(values))
            x = np.arange(1, generations + 1)
            ax.plot(x, mean, label=f"{optimizer} ({len(values)} trials)")
            ax.fill_between(x, mean - half, mean + half, alpha=0.2)
        ax.set_title(f"Scenario {scenario.upper()}")
        ax.set_xlabel("generation")
        ax.set_ylabel("best training fitness so far")
        ax.legend(fontsize=8)
    fig.tight_layout()
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=110)
    plt.close(fig)
    return png.getvalue()


def main() -> None:
    parser = Parser(prog="scripts/optimizer_comparison.py", description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--base", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    runs, bases = against_base(args.runs, args.base)
    if args.out.exists() and not args.out.is_dir():
        raise BaldwinError(f"--out {args.out} is a file, not a directory: choose another --out")
    table = pooled_table(runs, bases, key="comparison", title="Optimizers against the thesis's GA")
    texts = {"comparison.md": f"{table.sentence}\n\n{table.to_markdown()}\n", "trials.csv": trials_text(runs)}
    rows, costs = best_so_far([args.base, *args.runs])
    for name, head, body in (("best_so_far.csv", ["scenario", "optimizer", "campaign_seed", "trial", "generation",
                                                  "best_fitness"], rows),
                             ("robot_ticks.csv", ["scenario", "optimizer", "campaign_seed", "robot_ticks"], costs)):
        text = io.StringIO()
        writer = csv.writer(text, lineterminator="\n")
        writer.writerow(head)
        writer.writerows(body)
        texts[name] = text.getvalue()
    texts["best_so_far.png"] = figure(rows)
    args.out.mkdir(parents=True, exist_ok=True)  # everything computed: only writing is left
    table.write_csv(args.out)
    for name, text in texts.items():
        write_atomically(args.out / name, text)
    print(f"wrote {args.out}/comparison.md, comparison.csv, trials.csv, best_so_far.csv, robot_ticks.csv, best_so_far.png")


if __name__ == "__main__":
    run(main)
