"""The progress of a campaign on the terminal: one rich bar over every generation of every trial."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console


class CampaignDisplay:
    """A rich progress bar over all generations of all trials, with the latest statistics. It appears
    with the first generation, so a refused run prints nothing but its error."""

    def __init__(self, trials: int, generations: int, enabled: bool = True, label: str = "evolving"):
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        self.total = trials * generations
        self.enabled = enabled
        self.kernel_s = self.wall_s = 0.0
        self.robot_ticks = 0
        self.progress = Progress(
            TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
            TextColumn("{task.fields[stats]}"), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            console=Console(stderr=True), disable=not enabled,
        )
        self.label = label
        self.task = self.progress.add_task(label, total=self.total, stats="")
        self.started = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return self.progress.__exit__(*exc) if self.started else None

    def update(self, report) -> None:
        if not self.started:
            self.progress.__enter__()
            self.started = True
        self.kernel_s += report.kernel_s
        self.wall_s += report.wall_s
        self.robot_ticks += report.robot_ticks
        rate = report.robot_ticks / max(report.kernel_s, 1e-9)
        stats = (f"best {report.max_fitness:.3f} mean {report.mean_fitness:.3f} "
                 f"success {report.success_rate:.0%} {rate / 1e6:.1f} M ticks/s")
        self.progress.update(self.task, advance=1, stats=stats,
                             description=f"{self.label}: trial {report.trial + 1} gen {report.generation + 1}")

    def summary(self, out: Path) -> str:
        if self.wall_s == 0:
            return f"{out}: nothing left to evolve (complete)"
        overhead = self.wall_s - self.kernel_s
        return (f"{out}: {self.robot_ticks:,} robot-ticks in {self.wall_s:.1f} s of generations "
                f"({self.robot_ticks / self.wall_s / 1e6:.1f} M ticks/s); evaluation {self.kernel_s:.1f} s, "
                f"GA + store {overhead:.2f} s ({overhead / self.wall_s:.1%}); generations.csv written")
