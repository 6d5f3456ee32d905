"""`baldwin calibrate a|b`: a resumable Optuna fit of a scenario's open constants to the thesis.

Each Optuna trial is one setting of the open constants and categorical readings (`space.py`),
applied to the scenario and validated like any TOML. It is checked by the constraints (the
task-design check of `baldwin.experiments.baselines` and the β-zone check of a random generation; each skipped
with a note where the code it needs is absent), then evaluated by a real reduced campaign
(`run_campaign`, threads backend, default 3 GA trials x 50 generations x 100) whose statistics,
averaged over the GA trials, are compared with the eight shared numbers of Tables 4.1 / 4.3, and
for Scenario A its last elites' decisions with the twelve medians of Table 4.11 (`targets.py`). Choices made here:

- Objective: one number, the sum over the targets of ((got - aim) / tolerance)^2 (log ratios for
  Table 4.11's medians), minimised
  by a seeded multivariate TPE sampler (a fresh sampler per trial, seeded by (seed, trials
  finished), so a study resumed after a kill proposes what an uninterrupted one would have). A single objective spends the
  budget on the summed distance; the Pareto front over (generation-1 distance, last-generation
  distance) is computed afterwards from the trials' stored distances, which shows where the two
  ends of evolution conflict without a two-objective search diluting the budget.
- Constraints: each check's violation count is an Optuna constraint (`Trial.set_constraint` on
  Optuna >= 5, `constraints_func` before), so TPE steers away from infeasible settings; the best
  setting is the feasible one with the least distance. Infeasible settings are still evaluated
  (the search learns from them and the report can say what feasibility costs).
- Common random numbers: every search evaluation uses the same campaign seed, so two settings
  differ by their constants, not by luck; the noise is then measured by re-evaluating the best and
  the shipped setting on `--noise-repeats` further campaign seeds, and stated per target.
- Sensitivity: Optuna's PED-ANOVA importances (they need no extra dependency; fANOVA needs
  scikit-learn) for the summed distance and its two halves, with each key's range over the best
  tenth of feasible settings.
- The shipped setting is the study's first trial (enqueued), evaluated like every other.
"""

from baldwin.experiments.calibration.space import SPACES, Param, apply_setting, parse_fixes, resolve_space
from baldwin.experiments.calibration.study import Budget, CalibrationStudy, beta_zone_violations, default_constraints
from baldwin.experiments.calibration.summary import render
from baldwin.experiments.calibration.targets import OBJECTIVE, TARGETS, Target, distances, generation_stats, residuals

__all__ = ["SPACES", "Param", "apply_setting", "parse_fixes", "resolve_space", "Budget", "CalibrationStudy",
           "beta_zone_violations", "default_constraints", "render", "OBJECTIVE", "TARGETS", "Target", "distances",
           "generation_stats", "residuals", "calibrate"]


def calibrate(scenario: str, directory, budget: Budget, space_file=None, fixes=(), constraints=None,
              on_event=None) -> dict:
    """Fit a scenario's open constants to the thesis's shared numbers (`baldwin calibrate`).

    Each Optuna trial evolves a small campaign with one setting and scores its distance to the
    training rows of Tables 4.1 / 4.3 (and Table 4.11 for A); the study is resumable.

    Args:
        scenario: a shipped scenario's name or a TOML path.
        directory (str | Path): the study directory (the Optuna SQLite study, calibration.json,
            best.toml).
        budget: the trials and the size of each trial's campaign.
        space_file (str | Path | None): a TOML file replacing the built-in search space.
        fixes (Sequence[str]): `key=value` pins, not searched.
        constraints (dict[str, Constraint] | None): checks a setting must pass (default: the
            task-design, learnability and β-zone checks).
        on_event (Callable[[str], None] | None): called with each progress line.

    Returns:
        The summary calibration.json holds: the best setting, the shipped one's distance, the
        Pareto front and the targets left unreached.

    Raises:
        BaldwinError: a malformed space or pin, a budget out of range, or a study directory
            another process owns.
    """
    return CalibrationStudy(scenario, directory, budget, space_file, list(fixes), constraints, on_event).run()
