"""hstraj beside ruckig (time-optimal jerk-limited motion between two states, Berscheid &
Kroeger 2021) on the paper's problem: ruckig plans each segment between consecutive
via-points, from the state (position, velocity, acceleration) hstraj's motion has at the
first via-point to the state it has at the next, all joints synchronised; the sum of the
segments' durations is beside hstraj's own total, for the paper's spline (e = 0) and for the
free-knot optima.

    pip install ".[peers]" && python benches/peers.py
"""

from __future__ import annotations

import platform

import numpy as np

import hstraj


def ruckig_through(result: hstraj.Result) -> float:
    """Total duration of ruckig's segments between the via-point states of `result`."""
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    problem, tr = result.problem, result.trajectory
    at = tr.sample(tr.knot_times[tr.knot_kinds == "via"])
    # hstraj's states lie on active limits to within rounding (1e-9); ruckig wants them
    # inside, so they are pulled in by that much.
    inside = 1 - 1e-9
    velocity = np.clip(at.velocity, -problem.max_velocity * inside, problem.max_velocity * inside)
    acceleration = np.clip(at.acceleration, -problem.max_acceleration * inside, problem.max_acceleration * inside)
    dofs = problem.n_joints
    otg = Ruckig(dofs)
    total = 0.0
    for k in range(problem.n_points - 1):
        inp = InputParameter(dofs)
        inp.current_position, inp.target_position = at.position[k].tolist(), at.position[k + 1].tolist()
        inp.current_velocity, inp.target_velocity = velocity[k].tolist(), velocity[k + 1].tolist()
        inp.current_acceleration = acceleration[k].tolist()
        inp.target_acceleration = acceleration[k + 1].tolist()
        inp.max_velocity = problem.max_velocity.tolist()
        inp.max_acceleration = problem.max_acceleration.tolist()
        inp.max_jerk = problem.max_jerk.tolist()
        segment = Trajectory(dofs)
        outcome = otg.calculate(inp, segment)
        if outcome not in (Result.Working, Result.Finished):
            raise RuntimeError(f"ruckig could not plan segment {k}: {outcome}")
        total += segment.duration
    return total


def main() -> None:
    import ruckig

    print(f"Python {platform.python_version()}, hstraj {hstraj.__version__}, ruckig {ruckig.__version__}\n")
    print("| via-point states from | hstraj total time (s) | ruckig through the same states (s) |")
    print("|---|---|---|")
    base = hstraj.paper_problem()
    for e in range(5):
        r = hstraj.solve(base.with_free_knots(e), method=None if e else "sqp")
        print(f"| hstraj, {e} free knots per interval | {r.total_time:.6f} | {ruckig_through(r):.6f} |")


if __name__ == "__main__":
    main()
