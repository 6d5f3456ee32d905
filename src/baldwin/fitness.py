"""Fitness functions of 2.3.3: eqs. 2.1 and 2.2 (Scenario A). Vectorised over a population."""

import numpy as np


def fitness_a(survived: np.ndarray, ticks: np.ndarray, lifetime_ticks: int, mean_energy: np.ndarray) -> np.ndarray:
    """Survivors 1 + mean battery / MAX (eq. 2.1, in [1, 2]); failures 0.5 T_norm + 0.49 E_avg_norm (eq. 2.2)."""
    t_norm = np.asarray(ticks, dtype=np.float64) / lifetime_ticks
    return np.where(survived, 1.0 + mean_energy, 0.5 * t_norm + 0.49 * mean_energy)
