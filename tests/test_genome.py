"""The genome layout (Table 4.5): bounds, random draws, JSON round trip, clear rejections."""

import json

import numpy as np
import pytest

from baldwin import rng
from baldwin.errors import BaldwinError
from baldwin.evolve import genome as g
from baldwin.evolve.genome import LAYOUT_A


def test_layout_size_and_meta_indices():
    assert LAYOUT_A.size == 12 + 9 + 15 + 15 + 3 + 15 + 5
    assert [b.name for b in LAYOUT_A.blocks[:12]] == [
        "alpha1", "alpha2", "p1", "p2", "gamma", "en1", "en2", "beta1", "beta2", "beta3", "actor_hidden", "critic_hidden"]
    assert LAYOUT_A.slices["gamma"].start == g.GAMMA and LAYOUT_A.slices["critic_hidden"].start == g.CRITIC_HIDDEN


def test_table_4_5_bounds():
    b = {blk.name: (blk.low, blk.high) for blk in LAYOUT_A.blocks}
    assert b["en1"] == (0.1, 0.6) and b["en2"] == (0.6, 0.9)
    assert b["beta1"] == (1.0, 10.0) and b["beta3"] == (1.0, 15.0)
    assert b["actor_hidden"] == (0, 5) and b["actor_w1"] == (-0.5, 0.5)


def test_random_genomes_respect_bounds_and_cover_hidden_sizes():
    pop = LAYOUT_A.random(rng.derive_key("genome-test"), 2000)
    assert (pop >= LAYOUT_A.low).all() and (pop <= LAYOUT_A.high).all()
    assert set(np.unique(pop[:, g.ACTOR_HIDDEN])) == {0, 1, 2, 3, 4, 5}
    for row in pop[:20]:
        LAYOUT_A.check(row)


def test_json_round_trip_is_exact(tmp_path):
    genome = LAYOUT_A.random(5, 1)[0]
    path = tmp_path / "g.json"
    path.write_text(LAYOUT_A.to_json(genome))
    assert np.array_equal(LAYOUT_A.load(path), genome)
    data = json.loads(path.read_text())
    assert data["scenario"] == "a" and len(data["genes"]["actor_w1"]) == 5


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["genes"].__setitem__("gamma", 1.5), "gamma"),
    (lambda d: d["genes"].__setitem__("actor_hidden", 2.5), "actor_hidden"),
    (lambda d: d["genes"].__setitem__("actor_w1", [[0.0] * 3] * 4), "shape"),
    (lambda d: d["genes"].pop("beta2"), "missing"),
    (lambda d: d["genes"].__setitem__("bogus", 1), "unknown"),
    (lambda d: d.__setitem__("scenario", "b"), "scenario"),
])
def test_bad_genome_files_are_rejected_by_name(tmp_path, edit, message):
    data = LAYOUT_A.to_dict(LAYOUT_A.random(5, 1)[0])
    edit(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(BaldwinError, match=message):
        LAYOUT_A.load(path)
