"""Several campaign seeds of one reproduction or study (`--campaign-seeds`): which seeds, and where
each one goes.

Each seed's reproduction or study is the one `--seed N` would make, written to OUT/seed-N, so each
resumes on its own; OUT holds those directories and the summary over them
(`baldwin.analysis.seed_summary`), nothing else.
"""

from __future__ import annotations

import re
from pathlib import Path

from baldwin.errors import BaldwinError
from baldwin.experiments.protocol import parse_seeds
from baldwin.store.lock import FILES as LOCK_FILES

SUMMARY = "campaign_seeds"
"""File stem of the summary over the seeds (OUT/campaign_seeds.csv, .md)."""
POOLED = "campaign_seeds_pooled"
"""File stem of the trials pooled over the seeds (OUT/campaign_seeds_pooled.csv, .md)."""
TRIALS = "campaign_seeds_trials.csv"
"""Every run's first and last elites, trial by trial and seed by seed: the values the pooled table
pools (OUT/campaign_seeds_trials.csv, analysis/page_data.py reads it back)."""
_SEED_DIRECTORY = re.compile(r"seed-[0-9]+")


def parse_campaign_seeds(text: str) -> list[int]:
    """'0-2' or '0,1,4' -> the campaign seeds, sorted and distinct."""
    return parse_seeds(text, "--campaign-seeds", ("0-2", "0,1,4"))


def seed_directory(out: Path, seed: int) -> Path:
    return Path(out) / f"seed-{seed}"


def check_holder(out: Path) -> None:
    """Refuse an --out that holds anything but campaign seeds' directories and their summary (a
    single-seed reproduction or study, say), before anything is written."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise BaldwinError(f"{out} is a file, not a directory: choose another --out")
    own = {*LOCK_FILES, TRIALS, *(f"{stem}.{ext}" for stem in (SUMMARY, POOLED) for ext in ("csv", "md"))}
    other = [e.name for e in out.iterdir() if e.name not in own and not (_SEED_DIRECTORY.fullmatch(e.name) and e.is_dir())] if out.exists() else []
    if other:
        raise BaldwinError(f"{out} holds {sorted(other)[0]}, which is not a campaign seed's directory: give "
                           "--campaign-seeds a new or empty --out (or one it wrote before)")
