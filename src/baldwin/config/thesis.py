"""The numbers the thesis shares about its results: the training rows of Tables 4.1 and 4.3
(shared/spec/thesis-method.md), with the tolerances within which a reproduction counts as agreeing
(issue "Faithful economies"). Statistics over the population of one generation, averaged over the
GA trials; success in per cent. Generation 50 is the campaign's last generation.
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
"""The issue's agreement bands; min fitness has none."""


def agrees(scenario: str, generation: int, statistic: str, value: float) -> bool | None:
    """Whether `value` lies in its band (None for a statistic without one)."""
    band = TOLERANCES[scenario][generation].get(statistic)
    return None if band is None else band[0] <= value <= band[1]
