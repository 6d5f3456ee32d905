"""Scenario configs: built-ins load, user TOML extends them, bad values are named in one line."""

import pytest

from baldwin.config import config_digest, load_scenario
from baldwin.errors import ConfigError


def test_builtin_a_holds_the_thesis_values():
    cfg = load_scenario("a")
    assert cfg.time.lifetime_ticks == 43200 and cfg.time.phase_ticks == 10800
    assert cfg.time.phases == ["ENV1", "ENV2", "ENV1", "ENV2"]
    assert cfg.battery.capacity_units == 21600
    assert (cfg.arena.width_m, cfg.arena.length_m) == (2.5, 3.5)
    assert cfg.actions.search_cost_per_tick == 0.75 and cfg.actions.wait_cost_per_tick == 0.5
    assert cfg.envs["ENV1"].movement_cost_per_m == 4.0 and cfg.envs["ENV2"].movement_cost_per_m == 15.0
    assert cfg.envs["ENV1"].reactivation_ticks == 200 and cfg.envs["ENV2"].reactivation_ticks == 20
    assert sum(p.env == "ENV1" for p in cfg.packs.layout) == 8 and sum(p.env == "ENV2" for p in cfg.packs.layout) == 2


def test_user_toml_extends_a_builtin(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('extends = "a"\n[packs]\ncapture_gain_units = 41.5\n')
    cfg = load_scenario(str(path))
    assert cfg.packs.capture_gain_units == 41.5 and cfg.packs.capture_radius_m == load_scenario("a").packs.capture_radius_m
    assert config_digest(cfg) != config_digest(load_scenario("a"))


@pytest.mark.parametrize("body, names", [
    ('extends = "a"\n[battery]\ncapacity_units = -3\n', "battery.capacity_units"),
    ('extends = "a"\n[sensor]\ncone_half_angle_deg = 120\n', "sensor.cone_half_angle_deg"),
    ('extends = "a"\n[actions]\nsearch_tickz = 2\n', "search_tickz"),
    ('extends = "a"\n[time]\nphases = ["ENV1", "ENV9", "ENV1", "ENV2"]\n', "ENV9"),
    ('extends = "zz"\n', "extends"),
    ('this is = not toml', "malformed TOML"),
])
def test_bad_values_are_named(tmp_path, body, names):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    with pytest.raises(ConfigError) as err:
        load_scenario(str(path))
    assert names in str(err.value) and "\n" not in str(err.value)


def test_unknown_scenario():
    with pytest.raises(ConfigError, match="unknown scenario 'zz'"):
        load_scenario("zz")


@pytest.mark.parametrize("section, key, default, other", [
    ("reward", "signal", "change", "level"),
    ("actions", "wait_ends_on", "cone", "range"),
    ("fitness", "energy_over", "lived_ticks", "lifetime_ticks"),
])
def test_a_reading_at_its_default_is_not_serialised(section, key, default, other):
    """Scenario A's readings ([A-reward], [A-wait-end], [A-energy-mean]): written out at the schema's
    default a config (and so a stored run's hash) is the one without the key; another value is not."""
    import tomllib
    from importlib import resources

    from baldwin.config import scenario_from_dict

    data = tomllib.loads(resources.files("baldwin.scenarios").joinpath("a.toml").read_text())
    data.setdefault(section, {}).pop(key, None)
    absent = config_digest(scenario_from_dict(data, "test"))
    digest = {value: config_digest(scenario_from_dict({**data, section: {**data[section], key: value}}, "test"))
              for value in (default, other)}
    assert digest[default] == absent != digest[other]
