"""What a calibration may change: the search space per scenario, `--fix` pins, and applying a setting.

A space maps dotted scenario keys to a range (`low`, `high`, optional `log`) or to `choices`; a
key's type comes from the scenario (an integer key gives an integer range). A `--space FILE.toml`
replaces the built-in table in the same format:

    ["packs.capture_gain_units"]
    low = 10.0
    high = 120.0
    ["sensor.recharging_packs_in_distance"]
    choices = [true, false]

Keys the thesis states (marked `# thesis` in the built-in TOMLs) are refused: a calibration fits
what the thesis leaves open, nothing else. The built-in table only lists keys and choices the
scenario has, so it works before and after a categorical reading lands in the config.
"""

from __future__ import annotations

import copy
import re
import sys
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from baldwin.config import ScenarioConfig, scenario_from_dict
from baldwin.errors import BaldwinError, ConfigError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SPACES: dict[str, dict[str, dict[str, Any]]] = {
    "a": {  # [A-gain], [A-reward], [A-start-energy], [A-capture], [A-sensor]
        "packs.capture_gain_units": {"low": 10.0, "high": 120.0},
        "reward.energy_scale_units": {"low": 5.0, "high": 200.0, "log": True},
        "battery.initial_fraction": {"low": 0.3, "high": 1.0},
        "actions.capture_timeout_ticks": {"low": 40, "high": 256},
        "sensor.recharging_packs_in_distance": {"choices": [True, False]},
        # the readings of Alg. 1 l.17, l.23 and eq. 2.2 ([A-regime]); searched where the scenario names them
        "actions.wait_ends_on": {"choices": ["cone", "range"]},
        "reward.signal": {"choices": ["change", "level", "level_duration"]},
        "fitness.energy_over": {"choices": ["lived_ticks", "lifetime_ticks"]},
    },
    "b": {  # [B-motion], [B-reward], [B-average], [B-search], and the categorical readings of 2.2 / 3.2;
        # capture_rule is not searched: under "nearest" even the rewarded-colour oracle dies ([B-capture-rule])
        "actions.movement_cost_per_m": {"low": 0.0, "high": 1.0},
        "reward.energy_scale_units": {"low": 0.5, "high": 10.0, "log": True},
        "reward.average_rate": {"low": 0.01, "high": 0.5, "log": True},
        "actions.search_timeout_ticks": {"low": 24, "high": 144},
        "learner.beta_input": {"choices": ["performance", "performance_norm", "energy"]},
        "reward.mode": {"choices": ["outcome", "battery"]},
        "actions.search_cost_per": {"choices": ["selection", "tick"]},
        "fitness.phase_energy_over": {"choices": ["lived_ticks", "phase_ticks"]},
        "fitness.score_over": {"choices": ["captures", "max_captures"]},
    },
}


@dataclass(frozen=True)
class Param:
    """One searched key: a float or integer range, or a set of choices."""

    key: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    integer: bool = False
    choices: tuple | None = None

    def suggest(self, trial) -> Any:
        if self.choices is not None:
            return trial.suggest_categorical(self.key, list(self.choices))
        if self.integer:
            return trial.suggest_int(self.key, int(self.low), int(self.high), log=self.log)
        return trial.suggest_float(self.key, float(self.low), float(self.high), log=self.log)

    def to_dict(self) -> dict:
        if self.choices is not None:
            return {"key": self.key, "choices": list(self.choices)}
        return {"key": self.key, "low": self.low, "high": self.high, "log": self.log, "integer": self.integer}


def lookup(data: dict, key: str) -> Any:
    """The value at a dotted key of a scenario mapping; BaldwinError naming the key if absent."""
    node: Any = data
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise BaldwinError(f"{key!r} is not a key of this scenario (dotted, e.g. packs.capture_gain_units)")
        node = node[part]
    if isinstance(node, dict):
        raise BaldwinError(f"{key!r} is a section, not a value: name one of its keys")
    return node


def has_key(data: dict, key: str) -> bool:
    try:
        lookup(data, key)
    except BaldwinError:
        return False
    return True


def with_setting(data: dict, setting: dict[str, Any], create: bool = False) -> dict:
    """A copy of a scenario mapping with dotted-key values replaced (each key must exist, unless
    `create`: then missing sections are made, as in an `extends` file of changed keys only)."""
    data = copy.deepcopy(data)
    for key, value in setting.items():
        if not create:
            lookup(data, key)
        *path, leaf = key.split(".")
        node = data
        for part in path:
            node = node.setdefault(part, {})
        node[leaf] = value
    return data


def with_defaults(data: dict, cfg: ScenarioConfig, keys) -> dict:
    """`data` (a scenario's serialised mapping) with each of `keys` that the config holds at a default
    value, which serialising leaves out (so that stored hashes hold), written back in."""
    missing = {}
    for key in keys:
        if has_key(data, key):
            continue
        node: Any = cfg
        for part in key.split("."):
            node = getattr(node, part, None)
        if node is not None:
            missing[key] = node
    return with_setting(data, missing, create=True)


def apply_setting(base: dict, setting: dict[str, Any], source: str = "calibration setting") -> ScenarioConfig:
    """The validated scenario with a setting applied (ConfigError names the offending key)."""
    shown = ", ".join(f"{k}={v!r}" for k, v in setting.items()) or "no changes"
    return scenario_from_dict(with_setting(base, setting), f"{source} ({shown})")


def thesis_stated_keys(scenario_id: str) -> set[str]:
    """Dotted keys whose value the built-in TOML marks as given by the thesis (`# thesis`)."""
    stated, section = set(), ""
    for line in resources.files("baldwin.scenarios").joinpath(f"{scenario_id}.toml").read_text("utf-8").splitlines():
        header = re.match(r"\s*\[([^\[\]]+)\]\s*(#.*)?$", line)
        if header:
            section = header.group(1).strip()
            continue
        entry = re.match(r"\s*([A-Za-z0-9_]+)\s*=.*#\s*thesis\b", line)
        if entry:
            stated.add(f"{section}.{entry.group(1)}" if section else entry.group(1))
    return stated


def parse_fixes(items: list[str], base: dict) -> dict[str, Any]:
    """`key=value` pins; the value is read as a TOML value, else taken as a bare string."""
    fixed = {}
    for item in items:
        key, sep, text = item.partition("=")
        key, text = key.strip(), text.strip()
        if not sep or not key or not text:
            raise BaldwinError(f"--fix {item!r}: expected key=value, e.g. --fix battery.initial_fraction=0.5")
        try:
            lookup(base, key)
        except BaldwinError as err:
            raise BaldwinError(f"--fix {item!r}: {err}") from None
        try:
            fixed[key] = tomllib.loads(f"value = {text}")["value"]
        except tomllib.TOMLDecodeError:
            fixed[key] = text
    if fixed:
        apply_setting(base, fixed, "--fix")
    return fixed


def _param(key: str, spec: Any, base: dict, where: str) -> Param:
    if not isinstance(spec, dict) or not ({"choices"} <= spec.keys() or {"low", "high"} <= spec.keys()):
        raise BaldwinError(f"{where}: {key!r} needs low and high, or choices")
    unknown = set(spec) - {"low", "high", "log", "choices"}
    if unknown or ("choices" in spec and len(spec) > 1):
        raise BaldwinError(f"{where}: {key!r}: give either low/high[/log] or choices, not {sorted(spec)}")
    current = lookup(base, key)
    if "choices" in spec:
        choices = spec["choices"]
        if not isinstance(choices, list) or not choices or any(isinstance(c, (dict, list)) for c in choices):
            raise BaldwinError(f"{where}: {key!r}: choices must be a non-empty list of values")
        return Param(key, choices=tuple(choices))
    low, high, log = spec["low"], spec["high"], spec.get("log", False)
    integer = isinstance(current, int) and not isinstance(current, bool)
    if isinstance(current, (bool, str)) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (low, high)):
        raise BaldwinError(f"{where}: {key!r} is not a number in the scenario, or its low/high are not numbers: use choices")
    if integer and not (isinstance(low, int) and isinstance(high, int)):
        raise BaldwinError(f"{where}: {key!r} is an integer: low and high must be integers")
    if not low < high or (log and low <= 0) or not isinstance(log, bool):
        raise BaldwinError(f"{where}: {key!r}: need low < high (and low > 0 with log = true), got {spec}")
    return Param(key, low, high, log, integer)


def resolve_space(scenario_id: str, base: dict, fixed: dict[str, Any],
                  space_file: Path | None = None) -> tuple[list[Param], list[str]]:
    """The searched parameters (pinned keys left out) and notes on what was left out and why.

    The built-in table skips keys and choices the scenario does not have; a user's file must be exact.
    """
    notes = []
    if space_file is None:
        table, where, lenient = SPACES[scenario_id], f"built-in space {scenario_id}", True
    else:
        try:
            table = tomllib.loads(Path(space_file).read_text("utf-8"))
        except (OSError, tomllib.TOMLDecodeError) as err:
            raise BaldwinError(f"--space {space_file}: not a readable TOML file ({err})") from None
        where, lenient = f"--space {space_file}", False
    stated = thesis_stated_keys(scenario_id)
    params = []
    for key, spec in table.items():
        if key in stated:
            raise BaldwinError(f"{where}: {key!r} is stated by the thesis: a calibration may only search open constants")
        if key in fixed:
            notes.append(f"{key} pinned by --fix to {fixed[key]!r}, not searched")
            continue
        if lenient and not has_key(base, key):
            notes.append(f"{key} not searched: the scenario has no such key")
            continue
        param = _param(key, spec, base, where)
        if param.choices is not None:
            param = _valid_choices(param, base, fixed, notes, lenient, where)
        if param is not None:
            params.append(param)
    if not params:
        raise BaldwinError(f"{where}: nothing left to search")
    return params, notes


def _valid_choices(param: Param, base: dict, fixed: dict, notes: list[str], lenient: bool, where: str) -> Param | None:
    valid = []
    for choice in param.choices:
        try:
            apply_setting(base, {**fixed, param.key: choice})
            valid.append(choice)
        except ConfigError as err:
            if not lenient:
                raise BaldwinError(f"{where}: {param.key} = {choice!r} is not accepted: {err}") from None
            notes.append(f"{param.key} = {choice!r} not searched: the scenario's config does not accept it")
    if len(valid) < 2:
        notes.append(f"{param.key} not searched: fewer than two accepted choices")
        return None
    return Param(param.key, choices=tuple(valid))
