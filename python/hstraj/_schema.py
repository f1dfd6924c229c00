"""Checked reading of the mappings parsed from hstraj's files (result JSON): each key of the
expected kind, or an `InvalidArgumentError` naming the file and the key (``runs[2].nit``)
with the value, cut short. JSON gives dicts, lists, str, int, float, bool and None; a bool
is never a number.
"""

from __future__ import annotations

import numbers
from typing import Any, Callable, List, Tuple

from ._errors import invalid, shown

#: A check: (the value, or raise ValueError with what was expected).
Check = Callable[[Any], Any]

MISSING = object()


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def number(value):
    if not _is_number(value):
        raise ValueError("a number")
    return float(value)


def count(value):
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError("a non-negative integer")
    return value


def optional_count(value):
    return None if value is None else count(value)


def text(value):
    if not isinstance(value, str):
        raise ValueError("a string")
    return value


def mapping(value):
    if not isinstance(value, dict):
        raise ValueError("an object")
    return value


def one_of(choices: Tuple[str, ...]) -> Check:
    def check(value):
        if value not in choices:
            raise ValueError(f"one of {', '.join(map(repr, choices))}")
        return value

    return check


def integer_in(choices: Tuple[int, ...]) -> Check:
    def check(value):
        if isinstance(value, bool) or value not in choices:
            raise ValueError(f"one of {', '.join(map(str, choices))}")
        return value

    return check


def numbers_list(value):
    if not isinstance(value, list) or not all(_is_number(v) for v in value):
        raise ValueError("a list of numbers")
    return [float(v) for v in value]


def counts_list(value):
    if not isinstance(value, list) or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in value):
        raise ValueError("a list of non-negative integers")
    return value


def rows_of_numbers(value):
    if not isinstance(value, list) or not all(isinstance(row, list) and all(map(_is_number, row)) for row in value):
        raise ValueError("a list of rows of numbers")
    return [[float(v) for v in row] for row in value]


def objects_list(value):
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise ValueError("a list of objects")
    return value


class Reader:
    """The keys of one mapping from the file `source`, at `prefix` in it."""

    def __init__(self, data: dict, source: str, prefix: str = "") -> None:
        self.data, self.source, self.prefix = data, source, prefix

    def key(self, name: str) -> str:
        return f"{self.prefix}{name}"

    def error(self, name: str, message: str, value=MISSING):
        got = "" if value is MISSING else f", got {shown(value)}"
        return invalid(f"{self.source}: key {self.key(name)!r} {message}{got}", self.key(name))

    def get(self, name: str, check: Check, default=MISSING):
        if name not in self.data:
            if default is MISSING:
                raise self.error(name, "is missing")
            return default
        value = self.data[name]
        try:
            return check(value)
        except ValueError as err:
            raise self.error(name, f"must be {err}", value) from None

    def nested(self, name: str, index: int) -> "Reader":
        """The reader of item `index` of the list of objects `name`."""
        return Reader(self.data[name][index], self.source, f"{self.key(name)}[{index}].")

    def nested_list(self, name: str) -> List["Reader"]:
        return [self.nested(name, i) for i in range(len(self.get(name, objects_list)))]
