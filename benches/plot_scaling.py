"""Cost per iteration against problem size, from the criterion results of `cargo bench`
(group "iteration-cost"): prints the table and writes benches/scaling.png (log-log).

    cargo bench --bench core -- iteration-cost && python benches/plot_scaling.py
"""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GROUP = ROOT / "target" / "criterion" / "iteration-cost"
ITERATIONS = 20_000  # per measured search, as in benches/core.rs


def load():
    costs = {}
    for estimates in GROUP.glob("joints=*/*/new/estimates.json"):
        joints = int(estimates.parts[-4].split("=")[1])
        points = int(estimates.parts[-3])
        median_ns = json.loads(estimates.read_text())["median"]["point_estimate"]
        costs[(joints, points)] = median_ns / ITERATIONS
    return costs


def main():
    costs = load()
    if not costs:
        raise SystemExit(f"no criterion results under {GROUP}; run `cargo bench --bench core -- iteration-cost` first")
    joints = sorted({j for j, _ in costs})
    points = sorted({p for _, p in costs})
    print("| joints \\ via-points | " + " | ".join(map(str, points)) + " |")
    print("|---|" + "---|" * len(points))
    for j in joints:
        print(
            f"| {j} | " + " | ".join(f"{costs[(j, p)] / 1e3:.2f} us" if (j, p) in costs else "" for p in points) + " |"
        )
    if (7, 4) in costs and (7, 256) in costs:
        ratio = costs[(7, 256)] / costs[(7, 4)]
        print(
            f"\n7 joints: cost(256 via-points) / cost(4) = {ratio:.1f}; linear bound 1.5 x 257/5 = {1.5 * 257 / 5:.1f}"
        )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for j in joints:
        xs = [p for p in points if (j, p) in costs]
        ax.loglog(xs, [costs[(j, p)] / 1e3 for p in xs], "o-", label=f"{j} joints")
    xs = [points[0], points[-1]]
    base = costs[(joints[0], points[0])] / 1e3
    ax.loglog(xs, [base, base * xs[1] / xs[0]], "k--", lw=0.8, label="slope 1 (linear)")
    ax.set_xlabel("via-points")
    ax.set_ylabel("cost per iteration (µs)")
    ax.set_title("Harmony Search iteration cost (criterion medians)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    out = ROOT / "benches" / "scaling.png"
    fig.savefig(out, dpi=110)
    print(f"\nwritten {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
