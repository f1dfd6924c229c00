"""The native interior-point method against IPOPT (casadi) from the same starts: the paper's
problem with e = 1..4 free knots per interval, from the continuation starts of
tests/data/paper_continuation_starts.txt (the best motion with e - 1, its new knots
inserted), one local solve each. Prints the total time reached, the iterations and the
median wall time of `--repeat` solves, side by side.

    python benches/native.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import hstraj
from hstraj._backends import BACKENDS

STARTS = Path(__file__).resolve().parent.parent / "tests" / "data" / "paper_continuation_starts.txt"
#: shared/spec/problem.md's reference optima.
REFERENCE = {1: 7.874780, 2: 7.713157, 3: 7.670445, 4: 7.664579}


def continuation_starts():
    for line in STARTS.read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        numbers = line.split()
        yield int(numbers[0]), np.array([float(v) for v in numbers[2:]])


def timed(solve, repeat: int):
    walls, result = [], None
    for _ in range(repeat):
        began = time.perf_counter()
        result = solve()
        walls.append(time.perf_counter() - began)
    return result, statistics.median(walls)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    print(
        "| e | reference (s) | IPOPT (s) | IPOPT it | IPOPT wall "
        "| native (s) | native it | native status | native wall | speed-up |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for e, start in continuation_starts():
        problem = hstraj.paper_problem().with_free_knots(e)
        ipopt_solve = BACKENDS["ipopt"].prepare(problem, BACKENDS["ipopt"].options())
        # The core's default variables, one solve per start (the default solves each start in both).
        native_solve = BACKENDS["native"].prepare(problem, BACKENDS["native"].options(variables=("raw",)))
        ipopt, ipopt_wall = timed(lambda solve=ipopt_solve, start=start: solve(start), args.repeat)
        native, native_wall = timed(lambda solve=native_solve, start=start: solve(start), args.repeat)
        assert native.feasible
        status = native.message.rsplit(": ", 1)[-1]
        print(
            f"| {e} | {REFERENCE[e]:.6f} | {ipopt.total_time:.6f} | {ipopt.nit} | {ipopt_wall * 1e3:.1f} ms "
            f"| {native.total_time:.6f} | {native.nit} | {status} | {native_wall * 1e3:.1f} ms "
            f"| {ipopt_wall / native_wall:.1f}x |"
        )


if __name__ == "__main__":
    main()
