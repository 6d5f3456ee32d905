"""Import paths users rely on keep working after a module moves: every object the API reference
documents imports from the path it is documented under, and the paths of earlier releases name the
same objects as the new ones."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

API = Path(__file__).resolve().parents[1] / "docs" / "reference" / "api.md"
DOCUMENTED = re.findall(r"^::: (baldwin\.[\w.]+)$", API.read_text(), flags=re.M)

# earlier path -> where the object lives now
MOVED = {
    "baldwin.genome.GenomeLayout": "baldwin.config.genome.GenomeLayout",
    "baldwin.genome.load_genome": "baldwin.config.genome.load_genome",
    "baldwin.genome.LAYOUT_A": "baldwin.config.genome.LAYOUT_A",
    "baldwin.evolve.genome.LAYOUT_B": "baldwin.config.genome.LAYOUT_B",
    "baldwin.protocol.run_tests": "baldwin.experiments.protocol.run_tests",
    "baldwin.protocol.parse_seeds": "baldwin.experiments.protocol.parse_seeds",
    "baldwin.protocol.TEST_SEEDS": "baldwin.experiments.protocol.TEST_SEEDS",
    "baldwin.baselines.run_baselines": "baldwin.experiments.baselines.run_baselines",
    "baldwin.baselines.task_design_violations": "baldwin.experiments.baselines.task_design_violations",
    "baldwin.config.load_scenario": "baldwin.config.scenario.load_scenario",
    "baldwin.config.scenario_from_dict": "baldwin.config.scenario.scenario_from_dict",
    "baldwin.config.with_schedule": "baldwin.config.scenario.with_schedule",
    "baldwin.store.Store": "baldwin.store.database.Store",
    "baldwin.simulate.run_population": "baldwin.simulate.lifetimes.run_population",
    "baldwin.simulate.PopulationResult": "baldwin.simulate.lifetimes.PopulationResult",
    "baldwin.simulate.decision_log": "baldwin.simulate.lifetimes.decision_log",
}


def resolve(path: str):
    module, _, name = path.rpartition(".")
    return getattr(importlib.import_module(module), name)


def test_the_reference_documents_objects():
    assert len(DOCUMENTED) >= 20


@pytest.mark.parametrize("path", DOCUMENTED)
def test_a_documented_path_imports(path):
    assert resolve(path) is not None


@pytest.mark.parametrize("old, new", sorted(MOVED.items()))
def test_an_earlier_path_names_the_same_object(old, new):
    assert resolve(old) is resolve(new)


def test_a_missing_name_is_still_an_error():
    with pytest.raises(AttributeError):
        resolve("baldwin.protocol.no_such_function")
