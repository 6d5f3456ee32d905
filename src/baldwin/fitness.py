"""Fitness functions of 2.3.3: eqs. 2.1-2.2 (Scenario A) and 2.3-2.4 (Scenario B), vectorised."""

import numpy as np


def fitness_a(survived: np.ndarray, ticks: np.ndarray, lifetime_ticks: int, mean_energy: np.ndarray,
              energy_over: str = "lived_ticks") -> np.ndarray:
    """Survivors 1 + mean battery / MAX (eq. 2.1, in [1, 2]); failures 0.5 T_norm + 0.49 E_avg_norm (eq. 2.2).

    mean_energy is the mean over the ticks lived; with `energy_over="lifetime_ticks"` a failure's
    E_avg_norm is taken over the whole lifetime instead, the ticks after its death reading 0.
    """
    t_norm = np.asarray(ticks, dtype=np.float64) / lifetime_ticks
    e_avg = mean_energy * t_norm if energy_over == "lifetime_ticks" else mean_energy
    return np.where(survived, 1.0 + mean_energy, 0.5 * t_norm + 0.49 * e_avg)


def phase_energy(phase_battery: np.ndarray, ticks: np.ndarray, phase_lengths, capacity: float,
                 over: str = "lived_ticks") -> np.ndarray:
    """Mean battery / capacity in each phase, 0 for a phase never reached: over the ticks lived in it
    (`over="lived_ticks"`), or over all its ticks, those after a death reading 0 (`"phase_ticks"`).

    phase_battery: (n, phases) battery summed over each phase's lived ticks; ticks: (n,) ticks lived;
    phase_lengths: each phase's length in ticks (TimeConfig.phase_lengths), or one length for all.
    """
    n_phases = phase_battery.shape[1]
    lengths = np.broadcast_to(np.asarray(phase_lengths, dtype=np.int64), (n_phases,))
    starts = np.concatenate(([0], np.cumsum(lengths)[:-1]))
    lived = np.clip(np.asarray(ticks)[:, None] - starts[None, :], 0, lengths[None, :])
    if over == "phase_ticks":
        return phase_battery / (lengths * capacity)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = phase_battery / (lived * capacity)
    return np.where(lived > 0, mean, 0.0)


def capture_score(correct: np.ndarray, wrong: np.ndarray, no_capture_score: float,
                  max_captures: float | None = None) -> np.ndarray:
    """S_total_norm of eqs. 2.3 / 2.4: (correct - wrong) / (correct + wrong) in [-1, 1], or
    / max_captures clipped to [-1, 1] when that is given ([B-score]); `no_capture_score` without captures."""
    total = correct + wrong
    with np.errstate(invalid="ignore", divide="ignore"):
        score = (correct - wrong) / total if max_captures is None else np.clip((correct - wrong) / max_captures, -1, 1)
    return np.where(total > 0, score, no_capture_score)


def fitness_b(survived: np.ndarray, ticks: np.ndarray, lifetime_ticks: int, e_avg_norm: np.ndarray,
              score: np.ndarray) -> np.ndarray:
    """Survivors 3 + E_avg_norm + (S if S >= 0 else -0.1) (eq. 2.3, in [2.9, 5]); failures
    0.5 T_norm + 0.5 E_avg_norm + (S + 1 if S >= 0 else 0) (eq. 2.4, in [0, 3])."""
    t_norm = np.asarray(ticks, dtype=np.float64) / lifetime_ticks
    survivor = 3.0 + e_avg_norm + np.where(score >= 0, score, -0.1)
    failure = 0.5 * t_norm + 0.5 * e_avg_norm + np.where(score >= 0, score + 1.0, 0.0)
    return np.where(survived, survivor, failure)
