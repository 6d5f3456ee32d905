"""Number fields with a stated range, for the typed configs.

`number(low, high)` is a pydantic field type that accepts a finite int or float (an int only, with
`integer=True`) inside the range, and nothing else: no NaN or infinity, no bool for a number, no
string, no float for an integer. Its error states the range, e.g. "must be a number in (0, 1000]",
and the config loader adds the field and the value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from pydantic import BeforeValidator


@dataclass(frozen=True)
class NumberRange:
    """What `number` accepts, kept in the field's metadata for the generated key reference."""

    kind: str  # "an integer" or "a number"
    span: str  # e.g. "(0, 1000]"


def _shown(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e16 else repr(x)


def number(low: float, high: float, *, integer: bool = False, low_open: bool = False, high_open: bool = False):
    """A float (or int) field that must be a finite number, never a bool or a string, in the range."""
    kind = "an integer" if integer else "a number"
    span = f"{'(' if low_open else '['}{_shown(low)}, {_shown(high)}{')' if high_open else ']'}"

    def check(value):
        typed = isinstance(value, int) if integer else isinstance(value, (int, float))
        if (isinstance(value, bool) or not typed or value != value or value < low or value > high
                or (low_open and value == low) or (high_open and value == high)):
            raise ValueError(f"must be {kind} in {span}")
        return value

    return Annotated[int if integer else float, BeforeValidator(check), NumberRange(kind, span)]
