"""One `solve` call's time limit, shared by every stage it runs: Harmony Search, the native
method's solves, IPOPT's, and the free-knot continuation between them each ask `remaining`
for the seconds left, so that `solve(p, time_limit=t)` returns by about `t` with the best
motion found, whatever strategy the problem takes. (Before, the limit reached Harmony Search
alone: with free knots `time_limit=0.03` took 508 ms on the paper's problem at e = 1.)

The deadline is the calling thread's (solves on other threads, `solve_many`'s, have their
own), so a stage that runs on a thread of its own (`_strategies.auto_small`'s search) is
given its share before it starts."""

from __future__ import annotations

import contextlib
import threading
import time
from typing import Iterator, Optional

_local = threading.local()

#: The shortest time limit a stage is given: the core refuses a time limit that is not
#: positive, and a stage started just before the deadline stops at its first check.
SHORTEST = 1e-3


@contextlib.contextmanager
def deadline(seconds: Optional[float]) -> Iterator[None]:
    """Within it, this thread's solve stages share a deadline `seconds` from now (None: no
    new one; within an enclosing deadline, the earlier of the two)."""
    enclosing = getattr(_local, "at", None)
    if seconds is not None:
        at = time.perf_counter() + seconds
        _local.at = at if enclosing is None else min(at, enclosing)
    try:
        yield
    finally:
        _local.at = enclosing


def remaining() -> Optional[float]:
    """The seconds left before this thread's deadline: None where there is none, 0 once it
    has passed."""
    at = getattr(_local, "at", None)
    return None if at is None else max(at - time.perf_counter(), 0.0)


def passed() -> bool:
    """Whether this thread's deadline has passed (never, where there is none)."""
    left = remaining()
    return left is not None and left <= 0.0


def stage_limit(own: Optional[float] = None) -> Optional[float]:
    """The time limit of a stage that would take `own` seconds at most (None: no limit of its
    own): the smaller of that and the time left, and at least `SHORTEST`; None where
    neither limits it."""
    left = remaining()
    if left is None:
        return own
    limit = left if own is None else min(own, left)
    return max(limit, SHORTEST)
