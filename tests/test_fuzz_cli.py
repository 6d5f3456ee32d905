"""Fuzzing the command line: generated argument lists for every command, each held to the contract
of tests/contract.py (exit 0 with valid output, or exit 2 with one line and nothing changed).

The grammar mixes valid values with hostile ones (empty, negative, huge, non-ASCII digits, NaN,
paths under a file, missing directories, /proc), and now and then drops or adds a token. Sizes are
drawn small where a value is valid, so a case costs milliseconds; the commands whose valid runs
take seconds (bench, reproduce) always get one invalid value.
"""

from __future__ import annotations

from hypothesis import event, example, given, settings
from hypothesis import strategies as st

from contract import check_contract, fresh_copy, run_cli, snapshot

TEXT = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=12)
"""What a shell can pass: any characters but NUL (and no lone surrogates)."""

HOSTILE = ["", "-1", "0", "1e3", "1.5", "nan", "inf", "x", "٣", str(2**63), str(10**30), "--", "-", " 1"]


def valid_or_not(valid: list[str], invalid: list[str]) -> st.SearchStrategy:
    """Half the draws valid, half hostile."""
    return st.one_of(st.sampled_from(valid), st.sampled_from(invalid))


SMALL = valid_or_not(["1", "2", "5", "6"], HOSTILE)
"""Counts: valid ones small, so a valid evolve stays cheap."""
SEED = st.one_of(valid_or_not(["0", "1000", str(2**63 - 1)], HOSTILE), st.integers(-3, 10**6).map(str))
SEEDS = st.one_of(valid_or_not(["1000-1001", "3,5", "1000-1001,7", " 1000 ", "1000-1029"],
                               ["1000-", "0-9223372036854775807", "-4", "1-2-3", "10-5", "0-99999999999"]), TEXT)
OUT = st.one_of(valid_or_not(["o.json", "o.html", "o.png", "o.npz", "o", "new", "adir/o.html", "é ü", "x[/b]y"],
                             ["nodir/o.html", "afile", "afile/x", "adir", "run", "fresh", "/proc/baldwin/o", ".",
                              "run/store.sqlite", "g.json", "t.npz"]), TEXT)
SCENARIO = valid_or_not(["tiny.toml", "tinyb.toml", "a", "b"], ["zz", "A", "missing.toml", "afile", "g.json", "adir",
                                                                "t.npz"])
RUN = valid_or_not(["run", "fresh"], ["missing", "afile", "adir", ".", "run/store.sqlite", "t.npz"])
SOURCE = valid_or_not(["t.npz", "t", "g.json", "tiny.toml", "tinyb.toml", "run"],
                      ["fresh", "missing", "afile", "adir", "missing.json", "missing.npz"])
BACKEND = st.sampled_from(["threads", "serial", "gpu", "", "Threads"])

COMMANDS = {
    "simulate": ([SCENARIO], {"--seed": SEED, "--genome": st.sampled_from(["random", "g.json", "missing.json", "afile",
                                                                           "adir", "t.npz", "tiny.toml"]),
                              "--genome-seed": SEED, "--json": None, "--trace": OUT}, {}),
    "evolve": ([SCENARIO], {"--seed": SEED, "--backend": BACKEND, "--workers": SMALL,
                            "--training": st.sampled_from(["fixed", "per-generation", "x", ""]),
                            "--training-seeds": SMALL, "--quiet": None},
               {"--out": OUT, "--trials": SMALL, "--generations": SMALL,
                "--population": valid_or_not(["5", "6"], ["1", "4"] + HOSTILE)}),
    "export-genome": ([RUN], {"--out": OUT, "--trial": SMALL, "--generation": SMALL, "--rank": SMALL}, {}),
    "test": ([RUN], {"--seeds": SEEDS, "--backend": BACKEND, "--workers": SMALL}, {}),
    "report": ([RUN], {}, {}),
    "replay": ([SOURCE], {"--out": OUT, "--seed": SEED, "--trial": SMALL, "--genome-seed": SEED,
                          "--cohort": st.sampled_from(["first", "last", "zz", ""])}, {}),
    "plot-lifetime": ([SOURCE], {"--out": OUT, "--seed": SEED, "--trial": SMALL,
                                 "--cohort": st.sampled_from(["first", "last", "zz"])}, {}),
    "bench": ([], {"--scenario": SCENARIO, "--reference-ticks": SMALL, "--json": None},
              {"--population": st.sampled_from(["0", "1", "-5", str(10**12), "x", ""])}),
    "reproduce": ([], {"--out": OUT, "--scenario": st.sampled_from(["a", "b", "both", "zz"]), "--seed": SEED},
                  {"--scale": st.sampled_from(["zz", "", "FULL", "quick "])}),
}
"""command -> (positional, optional flags, required flags). bench and reproduce get an invalid
required value: their valid runs take seconds to minutes."""


@st.composite
def argv(draw) -> list[str]:
    name = draw(st.sampled_from(sorted(COMMANDS)))
    positional, optional, required = COMMANDS[name]
    args = [name] + [draw(s) for s in positional if draw(st.integers(0, 9)) > 0]
    chosen = draw(st.lists(st.sampled_from(sorted(optional)), unique=True, max_size=4)) if optional else []
    flags = list(required) + chosen
    for flag in draw(st.permutations(flags)):
        value = required.get(flag, optional.get(flag))
        args += [flag] if value is None else [flag, draw(value)]
    if draw(st.integers(0, 9)) == 0:  # a stray token: an unknown option, a duplicate, text
        args.insert(draw(st.integers(1, len(args))), draw(st.sampled_from(["--nope", "--json", "-x", "--help"]) | TEXT))
    return args


@settings(max_examples=settings.default.max_examples * 3)
@given(args=argv())
@example(args=["test", "run", "--seeds", "1000-"])
@example(args=["evolve", "tiny.toml", "--out", "", "--trials", "1", "--generations", "1", "--population", "5"])
@example(args=["evolve", "tiny.toml", "--out", "x", "--trials", "1", "--generations", "1", "--population", "0"])
@example(args=["report", "missing"])
@example(args=["plot-lifetime", "t.npz", "--out", "adir"])
@example(args=["simulate", "tiny.toml", "--trace", "x[/b]y"])
@example(args=["test", "run", "--seeds", "0-9223372036854775807"])
@example(args=["test", "run"])  # found: refused (other seeds) after opening the store to write, it resealed it
@example(args=["simulate", "tiny.toml", "--trace", "."])  # found: Path('.').with_name raised a ValueError
def test_every_command_line_keeps_the_contract(pristine, tmp_path_factory, args):
    sandbox = fresh_copy(pristine, tmp_path_factory.mktemp("case") / "sandbox")
    before = snapshot(sandbox)
    outcome = run_cli(args, sandbox)
    check_contract(outcome, before, snapshot(sandbox))
    event(f"{args[0]}: exit {outcome.code}")
