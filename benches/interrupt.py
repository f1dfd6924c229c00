"""How fast Ctrl-C stops a long solve: time from SIGINT to the KeyboardInterrupt reaching
Python, in a child process, for `runs=1` and `runs=2`.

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


def latency(runs: int) -> float:
    child = subprocess.Popen([sys.executable, "-c", CHILD.format(runs=runs)], stdout=subprocess.PIPE, text=True)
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
    print("| runs | SIGINT to KeyboardInterrupt, median | max |")
    print("|---|---|---|")
    for runs in (1, 2):
        samples = [latency(runs) for _ in range(args.repeats)]
        print(f"| {runs} | {statistics.median(samples) * 1e3:.1f} ms | {max(samples) * 1e3:.1f} ms |")


if __name__ == "__main__":
    main()
