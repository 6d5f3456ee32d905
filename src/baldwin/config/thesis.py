"""The numbers the thesis shares about its results, with the tolerances within which a
reproduction counts as agreeing: the training rows of Tables 4.1 and 4.3 (statistics over the
population of one generation, averaged over the GA trials; success in per cent; generation 50 is
the campaign's last generation) and Scenario A's behaviour of Table 4.11 (decisions per test phase
of the last-generation elites). The thesis is *Online Robot Adaptation by Actor-Critic
Reinforcement Learning*, Chapter 4.
"""

from __future__ import annotations

STATISTICS = ("max", "mean", "min", "success")
"""max / mean / min fitness and success rate (% of the population that survived)."""

TRAINING_ROWS = {  # scenario -> generation -> statistic -> value
    "a": {1: {"max": 1.6637, "mean": 0.6956, "min": 0.1167, "success": 21.8},
          50: {"max": 1.9053, "mean": 1.2059, "min": 0.1345, "success": 62.4}},
    "b": {1: {"max": 2.5150, "mean": 0.6864, "min": 0.0167, "success": 0.7},
          50: {"max": 4.4154, "mean": 1.8735, "min": 0.0186, "success": 29.5}},
}

TOLERANCES = {  # scenario -> generation -> statistic -> (low, high) of an agreeing value
    "a": {1: {"max": (1.5137, 1.8137), "mean": (0.5956, 0.7956), "success": (16.8, 26.8)},
          50: {"max": (1.7553, 2.0553), "mean": (1.1059, 1.3059), "success": (54.4, 70.4)}},
    "b": {1: {"max": (2.1150, 2.9150), "mean": (0.3864, 0.9864), "success": (0.2, 2.0)},
          50: {"max": (4.0154, 4.8154), "mean": (1.5735, 2.1735), "success": (19.5, 39.5)}},
}
"""The project's agreement bands around the thesis's values; min fitness has none."""


def agrees(scenario: str, generation: int, statistic: str, value: float) -> bool | None:
    """Whether `value` lies in its band (None for a statistic without one)."""
    band = TOLERANCES[scenario][generation].get(statistic)
    return None if band is None else band[0] <= value <= band[1]


ACTIONS_A = ("WAIT", "SEARCH", "CAPTURE")

BEHAVIOUR_A = {  # Table 4.11: phase -> action -> (mean, std, median, max) decisions in the phase
    1: {"WAIT": (659.58, 373.72, 872.50, 1372), "SEARCH": (958.92, 937.15, 361.50, 2778),
        "CAPTURE": (278.11, 185.35, 188.50, 572)},
    2: {"WAIT": (686.68, 411.05, 962.00, 1354), "SEARCH": (1076.81, 1416.20, 90.00, 3559),
        "CAPTURE": (94.64, 97.91, 62.00, 451)},
    3: {"WAIT": (884.24, 1455.72, 949.50, 10799), "SEARCH": (953.11, 1148.63, 149.50, 3183),
        "CAPTURE": (125.81, 101.79, 90.50, 494)},
    4: {"WAIT": (654.69, 433.29, 958.50, 1067), "SEARCH": (1187.94, 1546.34, 121.00, 3565),
        "CAPTURE": (64.02, 86.03, 45.00, 480)},
}

BEHAVIOUR = {"a": BEHAVIOUR_A}  # scenario -> its behaviour table: the thesis analyses A's alone
BEHAVIOUR_SCHEDULE = {"a": ["ENV1", "ENV2", "ENV1", "ENV2"]}  # scenario -> the phases of its behaviour table
BEHAVIOUR_FACTORS = {"WAIT": 2.0, "SEARCH": 3.0, "CAPTURE": 3.0}
"""A median agrees with Table 4.11's when within this factor of it, either way."""


def behaviour_agrees(phase: int, action: str, median: float) -> bool:
    """Whether a median of decisions in phase `phase` (from 1) lies within its factor of Table 4.11's."""
    thesis, factor = BEHAVIOUR_A[phase][action][2], BEHAVIOUR_FACTORS[action]
    return thesis / factor <= median <= thesis * factor
