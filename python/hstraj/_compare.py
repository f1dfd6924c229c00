"""`hstraj.compare`: every method on one problem, over several seeds, as a table."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from ._errors import invalid, wrong_type
from ._paper import PAPER_MAX_ACCELERATION, PAPER_MAX_JERK, PAPER_MAX_VELOCITY, PAPER_RESULTS, PAPER_WAYPOINTS
from ._problem import Problem
from ._result import Result
from ._solve import solve
from ._validate import as_int

#: Most seeds a comparison takes: each seed costs three 200,000-iteration searches (about a
#: tenth of a second on the paper's problem), so 10,000 seeds are already an hour's work; a
#: larger count is a mistake, refused before any solve.
MAX_SEEDS = 10_000


@dataclass(frozen=True)
class MethodSummary:
    """Total times (s) and wall times (s) of one method over the seeds."""

    name: str
    total_times: np.ndarray
    wall_times: np.ndarray
    feasible: bool

    @property
    def best(self) -> float:
        return float(np.min(self.total_times))

    @property
    def median(self) -> float:
        return float(np.median(self.total_times))

    @property
    def worst(self) -> float:
        return float(np.max(self.total_times))

    @property
    def median_wall_time(self) -> float:
        return float(np.median(self.wall_times))


@dataclass(frozen=True)
class Comparison:
    """The methods' summaries, the best total time any of them found, and the paper's
    figures when the problem is the paper's."""

    methods: List[MethodSummary]
    best_total_time: float
    paper: Optional[dict] = field(default=None)

    def gap(self, value: float) -> float:
        """Relative gap of a total time to the best found."""
        return value / self.best_total_time - 1.0

    def __getitem__(self, name: str) -> MethodSummary:
        for m in self.methods:
            if m.name == name:
                return m
        raise KeyError(f"no method {name!r}; have {[m.name for m in self.methods]}")

    def table(self) -> str:
        lines = [
            "| method | runs | best (s) | median (s) | worst (s) | gap of median | gap of worst "
            "| median wall time | feasible |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for m in self.methods:
            lines.append(
                f"| {m.name} | {len(m.total_times)} | {m.best:.8f} | {m.median:.8f} | {m.worst:.8f} | "
                f"{self.gap(m.median):.1e} | {self.gap(m.worst):.1e} | {m.median_wall_time * 1e3:.1f} ms "
                f"| {m.feasible} |"
            )
        for name, value in (self.paper or {}).items():
            lines.append(f"| paper: {name} | | {value:.4f} | | | {self.gap(value):.1e} | | | |")
        return "\n".join(lines)

    def __str__(self) -> str:
        return f"best total time found: {self.best_total_time:.10f} s\n\n{self.table()}"


def _is_paper_problem(problem: Problem) -> bool:
    return (
        problem.waypoints.shape == PAPER_WAYPOINTS.shape
        and np.array_equal(problem.waypoints, PAPER_WAYPOINTS)
        and np.array_equal(problem.max_velocity, PAPER_MAX_VELOCITY)
        and np.array_equal(problem.max_acceleration, PAPER_MAX_ACCELERATION)
        and np.array_equal(problem.max_jerk, PAPER_MAX_JERK)
        and problem.min_position is None
        and problem.jerk_weight == 0.0
        and problem.n_free == 0
    )


def _outcome(result: Result) -> Tuple[float, float, bool]:
    """What a comparison keeps of a solve (a result also holds its search's history and its
    trajectory: up to `MAX_SEEDS` of them at once would be memory for nothing)."""
    return result.total_time, result.wall_time, result.feasible


def compare(problem: Problem, seeds: int = 20, *, verbose: bool = True) -> Comparison:
    """Run HS at 10,000 and at 200,000 iterations, SQP from the naive start and the hybrid
    (HS 200,000 then SLSQP) with seeds ``0 .. seeds - 1`` (SQP is deterministic: once), and
    summarise best, median and worst total time and wall time; `verbose` prints the table."""
    if not isinstance(problem, Problem):
        raise wrong_type(f"problem must be an hstraj.Problem, got {type(problem).__name__}", "problem")
    count = as_int("seeds", seeds)
    if not 1 <= count <= MAX_SEEDS:
        raise invalid(f"seeds must be in [1, {MAX_SEEDS}], got {count}", "seeds", value=count)
    plans: List[Tuple[str, Dict[str, Any], int]] = [
        ("HS, 10,000 iterations", dict(method="hs", iterations=10_000), count),
        ("HS, 200,000 iterations", dict(method="hs", iterations=200_000), count),
        (
            "SQP (continuation start, SLSQP polish)" if problem.n_free else "SQP (SLSQP, naive start)",
            dict(method="sqp"),
            1,
        ),
        (
            "hybrid (HS 200,000, then continuation)" if problem.n_free else "hybrid (HS 200,000 + SLSQP)",
            dict(method="hybrid", iterations=200_000),
            count,
        ),
    ]
    summaries = []
    for name, settings, repeats in plans:
        seeded = settings["method"] != "sqp"  # SLSQP is deterministic and takes no seed
        seed_options: List[Dict[str, Any]] = [{"seed": s} if seeded else {} for s in range(repeats)]
        total_times, wall_times, feasible = zip(*(_outcome(solve(problem, **settings, **o)) for o in seed_options))
        summaries.append(MethodSummary(name, np.array(total_times), np.array(wall_times), all(feasible)))
    best = min(m.best for m in summaries if m.feasible) if any(m.feasible for m in summaries) else float("nan")
    comparison = Comparison(summaries, best, dict(PAPER_RESULTS) if _is_paper_problem(problem) else None)
    if verbose:
        print(comparison)
    return comparison
