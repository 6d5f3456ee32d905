"""What a calibration study found: best and shipped settings, residuals, noise, Pareto front, sensitivity.

Written to STUDY_DIR/calibration.json (printed by `--json`), with the best setting as
STUDY_DIR/best.toml, a scenario file any command takes (`baldwin evolve STUDY_DIR/best.toml ...`).
"""

from __future__ import annotations

import json
import math
import re
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from baldwin.experiments.calibration.targets import GROUPS, OBJECTIVE, distances, residuals
from baldwin.config import BUILTIN_SCENARIOS
from baldwin.store import write_atomically

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SUMMARY_FILE = "calibration.json"
BEST_FILE = "best.toml"
TOP_SHARE = 0.10
"""The sensitivity's good region: the best tenth of the feasible settings (at least two)."""


def feasible(trial) -> bool:
    return not trial.user_attrs.get("violations")


def best_trial(trials: list):
    """The feasible trial with the least summed distance (any trial if none is feasible)."""
    return min([t for t in trials if feasible(t)] or trials, key=lambda t: (t.value, t.number))


def non_dominated(points: list[tuple[float, ...]]) -> list[int]:
    """Indices of the points no other point beats in every coordinate (minimisation)."""
    def beats(p, q):
        return all(a <= b for a, b in zip(p, q)) and any(a < b for a, b in zip(p, q))
    return [i for i, p in enumerate(points) if not any(beats(q, p) for j, q in enumerate(points) if j != i)]


def noise_of(runs: list[dict[str, float]], targets) -> dict:
    """Seed-to-seed spread of one setting's campaigns: per target and of the summed distance."""
    sd = lambda values: float(np.std(values, ddof=1)) if len(values) > 1 else None  # noqa: E731
    per_target = {}
    for t in targets:
        values = [run[t.name] for run in runs]
        spread = sd(values)
        per_target[t.name] = {"mean": float(np.mean(values)), "sd": spread,
                              "sd_tolerances": None if spread is None else spread / t.tolerance}
    totals = [distances(run, targets)["total"] for run in runs]
    return {"seeds": len(runs), "targets": per_target, "distance_mean": float(np.mean(totals)), "distance_sd": sd(totals)}


def _setting_entry(study, trial, runs) -> dict:
    noise = noise_of(runs, study.targets) if runs else None
    rows = residuals(trial.user_attrs["stats"], study.targets)
    for row in rows:
        row["noise_sd"] = None if noise is None else noise["targets"][row["name"]]["sd"]
    return {"trial": study.label(trial), "setting": {**study.fixed, **trial.params}, "distance": trial.user_attrs["distance"],
            "feasible": feasible(trial), "violations": trial.user_attrs.get("violations", []), "targets": rows, "noise": noise}


def distance_parts(targets) -> tuple[str, ...]:
    """The distance's parts a scenario has: the total, then each group of its targets."""
    return ("total", *(group for group in GROUPS if any(t.group == group for t in targets)))


def sensitivity(study, trials: list) -> dict:
    """PED-ANOVA importances (Optuna, no extra dependency) of each searched key for the summed
    distance and its two halves, and the region of the best settings."""
    import optuna

    result: dict[str, Any] = {"method": "optuna PedAnovaImportanceEvaluator: how much each key separates the best "
                                        "10 % of settings from the rest (shares summing to 1); good region: the range "
                                        f"of each key over the best {TOP_SHARE:.0%} of feasible settings", "params": []}
    importances = {}
    if len(trials) < 50:  # PED-ANOVA wants >= 5 settings in its top 10 %
        result["note"] = f"importances from {len(trials)} settings are indicative only (PED-ANOVA wants 50 or more)"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # PED-ANOVA's reminder that it rewards low targets
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)  # experimental before Optuna 4
        for part in distance_parts(study.targets) if len(trials) >= 2 else ():
            try:
                importances[part] = optuna.importance.get_param_importances(
                    study.study, evaluator=optuna.importance.PedAnovaImportanceEvaluator(),
                    target=lambda t, part=part: t.user_attrs["distance"][part])
            except (ValueError, RuntimeError, ZeroDivisionError) as err:
                result["note"] = f"importances not available: {err}"
                break
    ranked = sorted([t for t in trials if feasible(t)] or trials, key=lambda t: t.value)
    top = ranked[: max(2, math.ceil(TOP_SHARE * len(ranked)))]
    for param in study.params:
        values = [t.params[param.key] for t in top if param.key in t.params]
        region = sorted(set(values), key=str) if param.choices is not None else [min(values), max(values)]
        result["params"].append({"key": param.key, "best": ranked[0].params.get(param.key), "good_region": region,
                                 "importance": {part: importances.get(part, {}).get(param.key)
                                                for part in distance_parts(study.targets)}})
    return result


def unreached(study, trials: list, best) -> list[dict]:
    """Targets no evaluated (feasible) setting brings within tolerance, and targets the best setting
    misses although another setting reaches them (a trade-off between targets)."""
    pool = [t for t in trials if feasible(t)] or trials
    found = []
    for target in study.targets:
        values = [t.user_attrs["stats"][target.name] for t in pool]
        reached = [t for t in pool if target.within(t.user_attrs["stats"][target.name])]
        if not reached:
            closest = min(pool, key=lambda t: abs(target.tolerances(t.user_attrs["stats"][target.name])))
            side = ("every setting falls short of" if max(values) < target.centre else
                    "every setting overshoots" if min(values) > target.centre else "settings straddle, none lands in")
            found.append({"target": target.name, "reached_by_any": False, "closest_trial": study.label(closest),
                          "closest_value": closest.user_attrs["stats"][target.name],
                          "why": f"{side} the aim {target.centre:g} {'×÷' if target.log else '±'} {target.tolerance:g} (values "
                                 f"{min(values):.4g} to {max(values):.4g} over {len(pool)} settings)"})
        elif not target.within(best.user_attrs["stats"][target.name]):
            other = min(reached, key=lambda t: t.value)
            found.append({"target": target.name, "reached_by_any": True, "closest_trial": study.label(other),
                          "closest_value": other.user_attrs["stats"][target.name],
                          "why": f"trial {study.label(other)} reaches it at a summed distance of {other.value:.2f} "
                                 f"(best {best.value:.2f}): it conflicts with other targets"})
    return found


def summarize(study, trials: list, noise: dict[int, list]) -> dict:
    best = best_trial(trials)
    shipped = next((t for t in trials if t.user_attrs.get("role") == "shipped"), None)
    pool = [t for t in trials if feasible(t)] or trials
    points = [(t.user_attrs["distance"]["gen1"], t.user_attrs["distance"]["last"]) for t in pool]
    front = sorted((pool[i] for i in non_dominated(points)), key=lambda t: t.user_attrs["distance"]["gen1"])
    notes = list(study.notes)
    spread = noise_of(noise[best.number], study.targets)["distance_sd"] if noise.get(best.number) else None
    if spread is not None:
        notes.append(f"seed-to-seed sd of the best setting's summed distance: {spread:.2f} over "
                     f"{len(noise[best.number])} campaign seeds; smaller differences between settings are noise")
    if not feasible(best):
        notes.append("no evaluated setting satisfies the constraints: the best is infeasible, see its violations")
    return {
        "scenario": study.kind, "source": study.source, "objective": OBJECTIVE,
        "budget": {**vars(study.budget), "finished_trials": len(study.finished()), "evaluated": len(trials)},
        "space": [p.to_dict() for p in study.params], "fixed": study.fixed,
        "constraints": sorted(study.constraints),
        "shipped": None if shipped is None else _setting_entry(study, shipped, noise.get(shipped.number)),
        "best": _setting_entry(study, best, noise.get(best.number)),
        "pareto_front": [{"trial": study.label(t), "gen1_distance": t.user_attrs["distance"]["gen1"],
                          "last_distance": t.user_attrs["distance"]["last"], "distance": t.value,
                          "setting": t.params} for t in front],
        "sensitivity": sensitivity(study, trials),
        "unreached": unreached(study, trials, best),
        "notes": notes,
        "files": {"summary": str(study.directory / SUMMARY_FILE), "best_toml": str(study.directory / BEST_FILE)},
    }


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()) + " }"


def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def to_toml(data: dict, prefix: tuple[str, ...] = ()) -> list[str]:
    """A nested mapping as TOML lines (tables for mappings, inline tables inside lists)."""
    lines = [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for key, value in data.items():
        if isinstance(value, dict):
            lines += ["", f"[{'.'.join(_toml_key(p) for p in (*prefix, key))}]", *to_toml(value, (*prefix, key))]
    return lines


def best_scenario(study, setting: dict) -> dict:
    """The study's scenario source with a setting's keys set: `extends` a built-in, or the user's file."""
    from baldwin.experiments.calibration.space import with_setting

    builtin = study.source in BUILTIN_SCENARIOS
    raw = {"extends": study.source} if builtin else tomllib.loads(Path(study.source).read_text("utf-8"))
    return with_setting(raw, setting, create=True)


def write_outputs(directory: Path, summary: dict, study) -> None:
    best = summary["best"]
    header = [f"# Calibrated by `baldwin calibrate {study.source}` into {directory}: trial {best['trial']}, summed "
              f"distance {best['distance']['total']:.3f}{'' if best['feasible'] else ' (INFEASIBLE: see calibration.json)'}.",
              "# Objective: " + OBJECTIVE + ".", ""]
    write_atomically(directory / BEST_FILE, "\n".join(header + to_toml(best_scenario(study, best["setting"]))) + "\n")
    write_atomically(directory / SUMMARY_FILE, json.dumps(summary, indent=1) + "\n")


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def render(summary: dict, console) -> None:
    """The summary as tables on a rich console."""
    from rich.table import Table

    b, best, shipped = summary["budget"], summary["best"], summary["shipped"]
    console.print(f"Calibration of scenario {summary['scenario']}: {b['finished_trials']} settings, each one campaign of "
                  f"{b['campaign_trials']} x {b['generations']} x {b['population']} (seed {b['seed']}); noise over "
                  f"{b['noise_repeats'] + 1} campaign seeds. Objective: {summary['objective']}.")
    old = {row["name"]: row for row in shipped["targets"]} if shipped else {}
    table = Table("target", "thesis", "aim ± tolerance", "shipped (tol.)", f"best, trial {best['trial']} (tol.)",
                  "noise sd", "within", title="Residuals: value (signed distance from the aim in tolerances)")
    for row in best["targets"]:
        before = old.get(row["name"])
        table.add_row(row["name"], _fmt(row["thesis"]), f"{row['aim']:g} {'×÷' if row.get('log') else '±'} {row['tolerance']:g}" + ("" if row["tolerance_stated"] else " (scale)"),
                      "-" if before is None else f"{before['value']:.4g} ({before['residual_tolerances']:+.2f})",
                      f"{row['value']:.4g} ({row['residual_tolerances']:+.2f})", _fmt(row["noise_sd"]),
                      "yes" if row["within"] else "NO")
    console.print(table)
    setting = Table("key", "shipped", "best", title=f"Best setting (summed distance {best['distance']['total']:.3f}"
                    f"{'' if best['feasible'] else ', INFEASIBLE'}; shipped {shipped['distance']['total']:.3f})" if shipped else "Best setting")
    for key, value in best["setting"].items():
        setting.add_row(key, _fmt(shipped["setting"].get(key)) if shipped else "-", _fmt(value))
    console.print(setting)
    front = Table("trial", "gen-1 distance", "last-generation distance", "summed",
                  title="Pareto front of the feasible settings" if best["feasible"] else
                  "Pareto front of all settings (none is feasible)")
    for point in summary["pareto_front"]:
        front.add_row(str(point["trial"]), f"{point['gen1_distance']:.3f}", f"{point['last_distance']:.3f}", f"{point['distance']:.3f}")
    console.print(front)
    parts = [part for part in ("total", *GROUPS) if any(part in row["importance"] for row in summary["sensitivity"]["params"])]
    names = {"total": "importance (summed)", "gen1": "gen 1", "last": "last", "behaviour": "behaviour"}
    sens = Table("key", "best", "good region", *(names[part] for part in parts), title="Sensitivity")
    categorical = {p["key"] for p in summary["space"] if "choices" in p}
    for row in summary["sensitivity"]["params"]:
        share = row["importance"]
        joiner = ", " if row["key"] in categorical else " .. "
        sens.add_row(row["key"], _fmt(row["best"]), joiner.join(_fmt(v) for v in row["good_region"]),
                     *(_fmt(share.get(part)) for part in parts))
    console.print(sens)
    for line in ([f"{'out of reach' if not u['reached_by_any'] else 'missed by the best'}: {u['target']}: {u['why']}"
                  for u in summary["unreached"]] + summary["notes"]
                 + [summary["sensitivity"].get("note", "")]):
        if line:
            console.print(f"- {line}")
    console.print(f"written: {summary['files']['summary']}, {summary['files']['best_toml']}")
