"""A lifetime's timeline as a static PNG for papers: battery, beta and delta, phases shaded."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from baldwin.store.files import write_atomically  # noqa: E402
from baldwin.simulate.trace import Trace  # noqa: E402
from baldwin.sim.registry import world  # noqa: E402


def plot_lifetime(trace: Trace, path: Path) -> Path:
    cfg = trace.scenario
    hours = lambda ticks: np.asarray(ticks) / cfg.time.ticks_per_second / 3600.0  # noqa: E731
    fig, (battery, beta, delta) = plt.subplots(3, 1, figsize=(11, 6.5), sharex=True,
                                               gridspec_kw={"height_ratios": [1.3, 1, 1]})
    for ax in (battery, beta, delta):
        for i, (start, length) in enumerate(zip(cfg.time.phase_starts, cfg.time.phase_lengths)):
            ax.axvspan(hours(start), hours(start + length),
                       color="#e4ecf7" if i % 2 == 0 else "#f2f2f2", zorder=0)
        ax.grid(alpha=0.3)
    for start, label in zip(cfg.time.phase_starts, world(cfg).phase_labels(cfg)):
        battery.text(hours(start + 200), cfg.battery.capacity_units * 0.95, label, va="top", fontsize=9)
    battery.plot(hours(np.arange(trace.n_ticks + 1)), trace.ticks["battery"], color="#2ca02c", lw=1)
    battery.set(ylabel="battery (units)", ylim=(0, cfg.battery.capacity_units))
    ticks = trace.decisions["tick"]
    beta.plot(hours(ticks), trace.decisions["beta"], color="#9467bd", lw=0.8)
    beta.set(ylabel="β (inverse temperature)")
    delta.plot(hours(ticks), trace.decisions["delta"], color="#d62728", lw=0.5)
    delta.axhline(0, color="#555", lw=0.5)
    delta.set(ylabel="δ (TD error)", xlabel="simulated time (h)", xlim=(0, hours(cfg.time.lifetime_ticks)))
    outcome = "survived" if not (trace.summary["died"] or trace.summary["non_finite"]) else f"died at tick {trace.n_ticks:,}"
    fig.suptitle(f"Scenario {cfg.scenario.upper()}, seed {trace.seed}: battery, β and δ over one lifetime ({outcome})")
    fig.tight_layout()
    try:
        return write_atomically(Path(path), lambda stream: fig.savefig(stream, format="png", dpi=120))
    finally:
        plt.close(fig)
