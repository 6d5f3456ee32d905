"""Runs replicated over campaign seeds, pooled and compared with their base task, as one table.

    python scripts/replication_tables.py runs/a_noise runs/a_fault runs/b_moving --base runs/base --out table.md

Each positional directory is the --out of `baldwin reproduce --scenario TASK --campaign-seeds ...`
(seed-N/<run>/ inside); `--base` is the --out of `baldwin reproduce --campaign-seeds ...` with the
plain tasks `a` and `b`. Every run's trials are pooled over its seeds (analysis/replication.py):
last against first elites, and its last elites against the plain task's of its scenario; Holm
adjusts each measure's family over the table.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from baldwin.analysis.replication import collect, pooled_table


def seeds_in(out: Path) -> dict[int, Path]:
    found = {int(m.group(1)): d for d in sorted(Path(out).iterdir()) if (m := re.fullmatch(r"seed-([0-9]+)", d.name))}
    if not found:
        raise SystemExit(f"{out}: no seed-N directories (the --out of a --campaign-seeds command)")
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--base", type=Path, required=True)
    parser.add_argument("--out", type=Path, default=Path("replication.md"))
    args = parser.parse_args()
    base = collect(seeds_in(args.base))
    runs = {}
    for out in args.runs:
        runs.update(collect(seeds_in(out)))
    runs.update(base)
    kind = {name: next(iter(by_seed.values())).scenario for name, by_seed in runs.items()}
    bases = {name: (kind[name], base[kind[name]]) for name in runs if name not in base and kind[name] in base}
    table = pooled_table(runs, bases, key="replication", title="Replicated over campaign seeds")
    args.out.write_text(f"{table.sentence}\n\n{table.to_markdown()}\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
