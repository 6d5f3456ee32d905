"""Runs replicated over campaign seeds, pooled and compared with their base task, as one table.

    python scripts/replication_tables.py runs/a_noise runs/a_fault runs/b_moving --base runs/base --out table.md

Each positional directory is the --out of `baldwin reproduce --scenario TASK --campaign-seeds ...`
(seed-N/<run>/ inside); `--base` is the --out of `baldwin reproduce --campaign-seeds ...` with the
plain tasks `a` and `b`. Every run's trials are pooled over its seeds (analysis/replication.py):
last against first elites, and its last elites against the plain task's of its scenario; Holm
adjusts each measure's family over the table. A directory that is missing, holds no seed-N
directory or a run not yet evolved and tested, or a run without its base, is refused in one line,
exit code 2, and nothing is written.
"""

from __future__ import annotations

from pathlib import Path

from baldwin.analysis.replication import against_base, pooled_table
from baldwin.cli.scripts import Parser, run
from baldwin.store.files import write_atomically


def main() -> None:
    parser = Parser(prog="scripts/replication_tables.py", description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--base", type=Path, required=True)
    parser.add_argument("--out", type=Path, default=Path("replication.md"))
    args = parser.parse_args()
    runs, bases = against_base(args.runs, args.base)
    table = pooled_table(runs, bases, key="replication", title="Replicated over campaign seeds")
    write_atomically(args.out, f"{table.sentence}\n\n{table.to_markdown()}\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    run(main)
