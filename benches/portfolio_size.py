"""Whether a smaller portfolio keeps the free-knot default's optima: the default's last level
(its own four starts, `RANDOM_STARTS` random ones that `COUNTED` and IPOPT follow, and
`NATIVE_RANDOM_STARTS` more solved natively alone) against the same level with the random
starts replaced by k random starts (all followed), by the k shortest of n random starts
(`screened:n:k`), or by the end points of k Harmony Search runs on the level's problem
(`method="hs"`, the issue's "Harmony Search starts"), on the paper's problem and the 18
random problems of `free_knots.py` at e = 1 and 2 (the levels that take random starts).
Per problem and variant: the wall time of one solve and the total time's gap to the
default's. The table of BENCHMARKS.md "Session 22".

    python benches/portfolio_size.py [--variants default random:8 hs:8:5000 screened:1000:8 ...]
"""

from __future__ import annotations

import argparse
import time

import hstraj
from free_knots import RANDOM_SHAPES, benchmark_problem
from hstraj import _continuation

DEFAULT_RANDOM_STARTS = _continuation.random_starts
VARIANTS = ("default", "random:8", "random:16", "random:24", "hs:8:5000", "hs:16:5000", "hs:8:20000")


def starts_of(variant: str):
    """`_continuation.random_starts` as `variant` makes it: the default's, k random starts in
    place of the followed ones and none in place of the native extras (seed 1), or k Harmony
    Search end points likewise."""
    kind, *numbers = variant.split(":")
    if kind == "default":
        return DEFAULT_RANDOM_STARTS

    def starts(problem, count, seed=0):
        if seed == 1:  # `NATIVE_RANDOM_STARTS`: dropped
            return []
        if kind == "random":
            return DEFAULT_RANDOM_STARTS(problem, int(numbers[0]), seed)
        if kind == "screened":  # the k shortest of n random starts (each scaled to feasibility)
            drawn = DEFAULT_RANDOM_STARTS(problem, int(numbers[0]), seed)
            return sorted(drawn, key=lambda z: z[: problem.n_intervals].sum())[: int(numbers[1])]
        runs, iterations = int(numbers[0]), int(numbers[1])
        searched = hstraj.solve(problem, "hs", iterations=iterations, runs=runs, seed=0)
        return [run.x for run in (searched.runs or [searched])]

    return starts


def problems():
    paper = hstraj.paper_problem()
    for e in (1, 2):
        yield f"paper, e = {e}", paper.with_free_knots(e)
    for case, (joints, points) in enumerate(RANDOM_SHAPES):
        for e in (1, 2):
            yield f"random {joints} x {points}, e = {e}", benchmark_problem(case, e)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS))
    variants = parser.parse_args().variants
    hstraj.solve(hstraj.paper_problem())  # the first solve's imports
    cases = list(problems())
    table = {}
    for variant in variants:
        _continuation.random_starts = starts_of(variant)
        for name, problem in cases:
            began = time.perf_counter()
            result = hstraj.solve(problem)
            table[variant, name] = (result.total_time, time.perf_counter() - began)
    _continuation.random_starts = DEFAULT_RANDOM_STARTS
    reference = variants[0]
    print(f"wall time of one solve (ms), and where longer or shorter the gap to {reference!r}\n")
    print("| problem | " + " | ".join(variants) + " |")
    print("|---|" + "---|" * len(variants))
    for name, _ in cases:
        best = table[reference, name][0]
        cells = []
        for variant in variants:
            total, wall = table[variant, name]
            gap = (total - best) / best
            cells.append(f"{wall * 1e3:.0f}" + (f" ({gap:+.1e})" if abs(gap) > 1e-8 else ""))
        print(f"| {name} | " + " | ".join(cells) + " |")
    for variant in variants:
        gaps = [(table[variant, name][0] - table[reference, name][0]) / table[reference, name][0] for name, _ in cases]
        wall = sum(table[variant, name][1] for name, _ in cases)
        longer, shorter = sum(g > 1e-8 for g in gaps), sum(g < -1e-8 for g in gaps)
        print(f"{variant}: longer on {longer}, shorter on {shorter}, {wall:.1f} s in all")


if __name__ == "__main__":
    main()
