"""The command line's help: choices shown as [a|b], flags without a value type, and the help of an
option that sets a config field is that field's docstring (written once, in the record)."""

from __future__ import annotations

import contextlib
import io
import os
import re

import pytest

from baldwin.cli.app import main
from baldwin.cli.options import help_of
from baldwin.evolve.campaign import CampaignConfig
from baldwin.evolve.ga import GAConfig
from baldwin.experiments.scales import SCALES, scale_of
from baldwin.errors import BaldwinError
from baldwin.experiments.protocol import TEST_SEEDS


def help_text(*command: str) -> str:
    """The help at 120 columns (a three-choice metavar such as --training's would wrap at 80)."""
    shown = io.StringIO()
    with contextlib.redirect_stdout(shown), _columns(120):
        try:
            main([*command, "--help"])
        except SystemExit as stop:
            assert stop.code in (0, None)
    return " ".join(shown.getvalue().replace("│", " ").split())


@contextlib.contextmanager
def _columns(width: int):
    before = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(width)
    try:
        yield
    finally:
        if before is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = before


@pytest.mark.parametrize("command", [[], ["simulate"], ["evolve"], ["test"], ["reproduce"], ["replay"], ["calibrate"], ["study", "generalisation"]])
def test_flags_show_no_value_type(command):
    text = help_text(*command)
    assert "<bool>" not in text and re.search(r"--help Show this message", text)


def test_fixed_sets_of_values_are_choices():
    assert "[threads|serial|ray]" in help_text("evolve") and "[fixed|per-generation|fresh-actions]" in help_text("evolve")
    assert "[full|quick]" in help_text("reproduce") and "[threads|serial|ray]" in help_text("test")
    assert "[first|last]" in help_text("replay") and "[first|last]" in help_text("plot-lifetime")


def test_option_help_is_the_config_field_docstring():
    evolve = help_text("evolve")
    for record, field in [(CampaignConfig, "trials"), (CampaignConfig, "generations"), (GAConfig, "population"),
                          (CampaignConfig, "training_seeds"), (CampaignConfig, "training")]:
        assert help_of(record, field) in evolve, field
    assert help_of(CampaignConfig, "trials") == "Independent GA runs (thesis: 10)."
    assert "[GA-training]" in evolve  # the docstring's brackets are text, not rich markup


def test_an_invalid_choice_is_refused_in_one_line(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["reproduce", "--scale", "FULL"])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and len(err.splitlines()) == 1 and "--scale" in err and "'full', 'quick'" in err


def test_the_scales():
    full, quick = scale_of("full"), scale_of("quick")
    assert (full.trials, full.generations, full.population, full.test_seeds) == (10, 50, 100, TEST_SEEDS)
    assert (quick.trials, quick.generations, quick.population) == (5, 20, 40) and set(SCALES) == {"full", "quick"}
    assert full.campaign(7) == CampaignConfig(trials=10, generations=50, seed=7) and full.ga() == GAConfig(population=100)
    with pytest.raises(BaldwinError, match="--scale must be one of full, quick"):
        scale_of("huge")


def test_version_is_the_pyprojects():
    """`baldwin --version` prints the installed version, which is pyproject's; so is `__version__`."""
    from pathlib import Path

    import baldwin

    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib

    pyproject = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())
    shown = io.StringIO()
    with contextlib.redirect_stdout(shown):
        try:
            main(["--version"])
        except SystemExit as stop:
            assert stop.code in (0, None)
    assert shown.getvalue() == f"baldwin {pyproject['project']['version']}\n"
    assert baldwin.__version__ == pyproject["project"]["version"]
