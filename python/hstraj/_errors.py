"""The exceptions of hstraj. Every one is a `ValueError` (`ArgumentTypeError` is also a
`TypeError`), and carries what it is about as attributes, so that code can handle it
without parsing the message:

- ``quantity``: the input at fault (``"max_velocity"``, ``"waypoints"``, ``"hms"``...), or
  None when no single input is (a numerical overflow);
- ``index``: where in it: None for a scalar, an int for a 1-D array (the joint, for a
  per-joint array), a ``(point, joint)`` pair for ``waypoints``;
- ``joint``: the joint the index names, or None;
- ``value``: the offending value (a number, a length, a name), or None.

The Rust core raises these with the messages it composes; the Python layer raises them for
type and shape mistakes. A bug (anything else) is never one of these.
"""

from __future__ import annotations

from typing import Optional, Tuple, Union

Index = Union[None, int, Tuple[int, int]]


class HstrajError(ValueError):
    """Base class of the errors hstraj raises for its inputs."""

    quantity: Optional[str]
    index: Index
    joint: Optional[int]
    value: object

    def __init__(
        self,
        message: str,
        *,
        quantity: Optional[str] = None,
        index: Index = None,
        joint: Optional[int] = None,
        value: object = None,
    ) -> None:
        super().__init__(message)
        self.quantity = quantity
        self.index = index
        self.joint = joint
        self.value = value


class InvalidArgumentError(HstrajError):
    """An argument that is wrong whatever the rest of the problem: NaN, a negative limit, a
    wrong length or shape, an unknown name, a setting outside its range, an option that does
    not apply to the chosen method."""


class ArgumentTypeError(InvalidArgumentError, TypeError):
    """An argument of the wrong type (a string for a number, a float for a count)."""


class InfeasibleProblemError(HstrajError):
    """Valid arguments that together admit no motion: no joint moves, or a via-point lies
    outside the position limits."""


class NumericalRangeError(HstrajError):
    """The spline arithmetic of these values leaves the range of float64 (via-points or
    limits of extreme magnitude): rescale the units."""


def invalid(
    message: str, quantity: str, *, index: Index = None, joint: Optional[int] = None, value: object = None
) -> InvalidArgumentError:
    """An `InvalidArgumentError` for a shape or option mistake found in Python."""
    return InvalidArgumentError(message, quantity=quantity, index=index, joint=joint, value=value)


def wrong_type(message: str, quantity: str, value: object = None) -> ArgumentTypeError:
    return ArgumentTypeError(message, quantity=quantity, value=value)


#: How many characters of a value or of a parser's message an error shows.
SHOWN_CHARACTERS = 200


def shown(value: object, limit: int = SHOWN_CHARACTERS) -> str:
    """`repr(value)` on one line and at most `limit` characters, for error messages (a
    value from a file can be any size)."""
    return one_line(repr(value), limit)


def one_line(text: str, limit: int = SHOWN_CHARACTERS) -> str:
    """`text` with its whitespace runs (newlines included) made single spaces, cut to
    `limit` characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."
