"""How fast Ctrl-C stops a long solve: time from SIGINT to the KeyboardInterrupt reaching
Python, in a child process: Harmony Search with `runs=1` and `runs=2`, and an IPOPT solve of
200 via-points x 7 joints (the signal sent after the model is built).

    python benches/interrupt.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import signal
import statistics
import subprocess
import sys
import time

CHILD = """
import sys, time, hstraj
print("started", flush=True)
try:
    hstraj.solve(hstraj.paper_problem(), method="hs", iterations=10**11, runs={runs})
except KeyboardInterrupt:
    print(time.time(), flush=True)
"""


IPOPT_CHILD = """
import time, numpy as np, hstraj
from hstraj._backends import BACKENDS
rng = np.random.default_rng(0)
problem = hstraj.Problem(np.cumsum(rng.uniform(-30, 30, size=(200, 7)), axis=0), 100.0, 60.0, 70.0)
ipopt = BACKENDS["ipopt"]
solve = ipopt.prepare(problem, ipopt.options())  # the model built before the signal
print("started", flush=True)
run = solve(None)  # a back end returns a Ctrl-C as its run's status
print(time.time() if run.interrupted else "finished", flush=True)
"""


def latency(code: str) -> float:
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "started"
    time.sleep(0.5)
    sent = time.time()
    child.send_signal(signal.SIGINT)
    caught = float(child.stdout.readline())
    child.wait(timeout=30)
    return caught - sent


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print("| solve | SIGINT to KeyboardInterrupt, median | max |")
    print("|---|---|---|")
    cases = [(f"Harmony Search, runs={runs}", CHILD.format(runs=runs)) for runs in (1, 2)]
    cases.append(("IPOPT, 200 via-points x 7 joints", IPOPT_CHILD))
    for name, code in cases:
        samples = [latency(code) for _ in range(args.repeats)]
        print(f"| {name} | {statistics.median(samples) * 1e3:.1f} ms | {max(samples) * 1e3:.1f} ms |")


if __name__ == "__main__":
    main()
