"""Both cores: work done per unit of time by `runs=2` and by two Python threads each calling
`hstraj.solve`, against one solve, on the paper's problem (200,000 iterations a solve).

    python benches/parallel.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import statistics
import threading
import time

import hstraj


def timed(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    p = hstraj.paper_problem()

    def one():
        hstraj.solve(p, method="hs", seed=0)

    def runs2():
        hstraj.solve(p, method="hs", seed=0, runs=2)

    def threads2():
        workers = [threading.Thread(target=hstraj.solve, args=(p,), kwargs={"seed": s}) for s in (0, 1)]
        for w in workers:
            w.start()
        for w in workers:
            w.join()

    one()  # warm-up
    # Interleaved, so that load from elsewhere on the machine hits all three alike.
    samples = {"one solve": [], "runs=2": [], "two threads": []}
    for _ in range(args.repeats):
        samples["one solve"].append(timed(one))
        samples["runs=2"].append(timed(runs2))
        samples["two threads"].append(timed(threads2))
    base = statistics.median(samples["one solve"])
    print("| what | solves | wall time (median) | work per unit time vs one solve |")
    print("|---|---|---|---|")
    for name, walls in samples.items():
        solves = 1 if name == "one solve" else 2
        wall = statistics.median(walls)
        print(f"| {name} | {solves} | {wall * 1e3:.1f} ms | {solves * base / wall:.2f}x |")


if __name__ == "__main__":
    main()
