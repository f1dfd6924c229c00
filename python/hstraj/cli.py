"""The `hstraj` command.

    hstraj demo [--plot FILE] [--iterations N] [--seed S]      the paper's benchmark
    hstraj solve PROBLEM [--method auto|hs|sqp|ipopt|hybrid] [--output result.json]
                 [--csv samples.csv] [--dt STEP] [--plot FILE] [--rosbag DIR] ...
                                                               a problem file (TOML or JSON)

Exit status: 0 on success, 1 when the result is not feasible, 2 on bad input, 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import sys
from typing import Optional, Sequence

from ._core import HarmonyConfig
from ._errors import HstrajError
from ._io import load_problem_file
from ._paper import PAPER_RESULTS, paper_problem
from ._result import Result
from ._rosbag import check_new_bag, check_topic
from ._solve import METHODS, solve
from .plotting import check_figure_path

EXIT_OK, EXIT_INFEASIBLE, EXIT_BAD_INPUT = 0, 1, 2

#: Flags that write a figure: their files' formats are checked before any solving.
FIGURE_FLAGS = ("plot", "comparison", "convergence")

#: Flags that need an optional extra: the flag, the module it imports, the extra to install.
FLAG_EXTRAS = (
    ("plot", "matplotlib.pyplot", "plot"),
    ("comparison", "matplotlib.pyplot", "plot"),
    ("convergence", "matplotlib.pyplot", "plot"),
    ("rosbag", "rosbags.rosbag2", "ros"),
)


def missing_extra(args: argparse.Namespace) -> Optional[str]:
    """The error line for the first requested output whose optional extra is not installed,
    checked before any solving (a long search should not end in an ImportError)."""
    for flag, module, extra in FLAG_EXTRAS:
        if getattr(args, flag, None):
            try:
                importlib.import_module(module)
            except ImportError:
                return f'--{flag} needs {module.split(".")[0]}: pip install "hstraj[{extra}]"'
    return None


def format_limits_table(result: Result, units: str = "deg") -> str:
    """Peak velocity, acceleration and jerk of each joint against its limit, and, with
    position limits, the range the joint moves through against them (a motion outside a
    position limit is infeasible however its peaks compare)."""
    p, e = result.problem, result.evaluation
    lowest, highest = p.min_position, p.max_position
    header = (
        f"{'joint':>5}  {'|v| peak / limit (' + units + '/s)':>28}  {'|a| peak / limit (' + units + '/s^2)':>30}  "
        f"{'|j| peak / limit (' + units + '/s^3)':>30}"
    )
    lines = [header + (f"  {'position range / limits (' + units + ')':>44}" if lowest is not None else "")]
    for j in range(p.n_joints):
        cells = [
            f"{peak:10.4f} / {limit:<8g} {100 * peak / limit:5.1f}%"
            for peak, limit in [
                (e.peak_velocity[j], p.max_velocity[j]),
                (e.peak_acceleration[j], p.max_acceleration[j]),
                (e.peak_jerk[j], p.max_jerk[j]),
            ]
        ]
        line = f"{j + 1:>5}  {cells[0]:>28}  {cells[1]:>30}  {cells[2]:>30}"
        if lowest is not None and highest is not None:
            low, high = e.lowest_position[j], e.highest_position[j]
            outside = low < lowest[j] or high > highest[j]
            cell = f"[{low:.4f}, {high:.4f}] / [{lowest[j]:g}, {highest[j]:g}]"
            line += f"  {cell:>44}" + ("  OUTSIDE" if outside else "")
        lines.append(line)
    return "\n".join(lines)


def wants_progress(iterations: int, runs: int = 1) -> bool:
    """A bar for long runs, and only where someone watches (stderr is a terminal)."""
    return sys.stderr.isatty() and (iterations * runs >= 1_000_000 or runs > 1)


def demo(args: argparse.Namespace) -> int:
    problem = paper_problem()
    # The paper's method, as the paper runs it: Harmony Search alone.
    result = solve(
        problem, method="hs", iterations=args.iterations, seed=args.seed, progress=wants_progress(args.iterations)
    )
    print("Paper benchmark (Tangpattanakul & Artrit 2009): 6 joints, 4 via-points, Tables II and III\n")
    print(f"{'method':<52} {'total time (s)':>14}")
    for name, value in PAPER_RESULTS.items():
        print(f"{'paper: ' + name:<52} {value:>14.4f}")
    label = f"hstraj: HS {result.settings['variant']}, {result.nit:,} iterations, seed {args.seed}"
    print(f"{label:<52} {result.total_time:>14.6f}")
    print(f"{'':<52} ({result.wall_time * 1e3:.1f} ms, feasible: {result.feasible})")
    if args.free_knots:
        # Beyond the paper: the same via-points and limits, with free knots.
        free = solve(problem.with_free_knots(args.free_knots), iterations=args.iterations, seed=args.seed)
        label = f"hstraj: {args.free_knots} free knots per interval ({free.method})"
        print(f"{label:<52} {free.total_time:>14.6f}")
        print(f"{'':<52} ({free.wall_time * 1e3:.1f} ms, feasible: {free.feasible})")
        if args.comparison:
            from .plotting import plot_side_by_side

            labels = ["the paper's spline (Harmony Search)", f"{args.free_knots} free knots per interval"]
            plot_side_by_side([result, free], args.comparison, labels=labels)
            print(f"\nside-by-side figure written to {args.comparison}")
    print()
    return report(result, args)


def report(result: Result, args: argparse.Namespace) -> int:
    """Intervals and peaks on stdout, the requested files, and the exit status."""
    print("interval times (s): " + "  ".join(f"{h:.6f}" for h in result.intervals))
    if result.problem.n_free:
        print(f"free knot positions ({result.problem.n_free} x {result.problem.n_joints}), row by row:")
        for row in result.free_positions:
            print("  " + "  ".join(f"{q:10.4f}" for q in row))
    if result.problem.tolerant_entries.size:
        print(f"where the motion passes the via-points (within via_tolerance, {args.units}), row by row:")
        for row in result.via_positions:
            print("  " + "  ".join(f"{q:10.4f}" for q in row))
    print()
    print(format_limits_table(result, args.units))
    write_outputs(result, args)
    return EXIT_OK if result.feasible else EXIT_INFEASIBLE


@contextlib.contextmanager
def naming(path):
    """An OSError while writing `path` names it: a write that fails at close (`--csv
    /proc/version`: EIO) raised one without a file name, and the error line said only
    ": Input/output error"."""
    try:
        yield
    except OSError as err:
        if err.filename is None:
            err.filename = os.fspath(path)
        raise


def write_outputs(result: Result, args: argparse.Namespace) -> None:
    if getattr(args, "output", None):
        with naming(args.output):
            result.to_json(args.output)
        print(f"result written to {args.output}")
    if getattr(args, "csv", None):
        with naming(args.csv):
            rows = result.trajectory.to_csv(args.csv, dt=args.dt)
        print(f"{rows} samples (dt = {args.dt} s) written to {args.csv}")
    if args.plot:
        with naming(args.plot):
            result.trajectory.plot(args.plot, units=args.units)
        print(f"figure written to {args.plot}")
    if getattr(args, "rosbag", None):
        # ROS expects radians: a problem in degrees is converted.
        degrees = args.units == "deg"
        with naming(args.rosbag):
            result.trajectory.to_rosbag(args.rosbag, topic=args.topic, convert_degrees=degrees)
        converted = " (converted from degrees)" if degrees else ""
        print(f"ROS 2 bag written to {args.rosbag}: one JointTrajectory on {args.topic}{converted}")
    if getattr(args, "convergence", None):
        with naming(args.convergence):
            result.plot_convergence(args.convergence)
        print(f"convergence figure written to {args.convergence}")


def solve_file(args: argparse.Namespace) -> int:
    if args.rosbag:
        # Before the solve: the bag must be new and the topic valid.
        check_new_bag(args.rosbag)
        check_topic(args.topic)
    problem, settings, units = load_problem_file(args.problem)
    if args.free_knots is not None:
        problem = problem.with_free_knots(args.free_knots)
    if args.method is not None and args.method != settings.get("method"):
        settings["method"] = args.method
        # The file's settings were for its own method: drop those the new one does not take.
        for key in [key for key in settings if key != "method" and key not in METHODS[args.method].keywords]:
            del settings[key]
    for key in ("iterations", "seed", "runs", "time_limit"):
        value = getattr(args, key)
        if value is not None:
            settings[key] = value
    if args.units is None:
        args.units = units
    requested = settings.get("method") or "auto"
    # An unknown method (a file's) is for `solve` to refuse, with its message.
    method = METHODS.get(requested) if isinstance(requested, str) else None
    if method is not None and "progress" in method.keywords:
        defaults = HarmonyConfig()
        iterations, runs = settings.get("iterations", defaults.iterations), settings.get("runs", defaults.runs)
        # Only counts that are ints decide on a bar; anything else is for `solve` to refuse.
        if all(isinstance(v, int) and not isinstance(v, bool) for v in (iterations, runs)):
            settings["progress"] = wants_progress(iterations, runs)
    result = solve(problem, **settings)
    free = f", {problem.n_free} free knots" if problem.n_free else ""
    print(f"{args.problem}: {problem.n_joints} joints, {problem.n_points} via-points{free}, method {result.method}")
    print(f"total time: {result.total_time:.8f} s  (feasible: {result.feasible}, {result.wall_time * 1e3:.1f} ms)")
    return report(result, args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hstraj", description="Minimum-time joint trajectories through via-points.")
    commands = parser.add_subparsers(dest="command", required=True)
    d = commands.add_parser("demo", help="solve the paper's benchmark and compare with its figures")
    d.add_argument("--iterations", type=int, default=HarmonyConfig().iterations, help="Harmony Search iterations")
    d.add_argument("--seed", type=int, default=0, help="random seed")
    d.add_argument("--plot", metavar="FILE", help="write the trajectory figure (PNG, PDF, SVG)")
    d.add_argument(
        "--free-knots",
        dest="free_knots",
        type=int,
        default=4,
        metavar="E",
        help="also solve with E free knots per interval (default 4; 0: the paper's spline only)",
    )
    d.add_argument("--comparison", metavar="FILE", help="write the paper's motion and the free-knot one side by side")
    d.add_argument("--units", default="deg", help="unit of the joint positions, for labels (default: deg)")
    d.set_defaults(run=demo)

    s = commands.add_parser(
        "solve",
        help="solve a problem file (TOML or JSON)",
        description="Solve a problem file. Keys: waypoints (rows are via-points), max_velocity, "
        "max_acceleration, max_jerk; optional min_position, max_position, time_weight, jerk_weight, "
        "free_knots, start_velocity, start_acceleration, end_velocity, end_acceleration, via_tolerance, joint_names, "
        "units, "
        "and a [solver] table of hstraj.solve settings. With urdf = and/or "
        "joint_limits = (the robot's URDF and MoveIt joint_limits.yaml, paths relative to the file) the limits "
        "come from those files and joint_names is required. Flags override the file.",
    )
    s.add_argument("problem", help="problem file, .toml or .json")
    s.add_argument("--iterations", type=int, help="Harmony Search iterations (default 200,000)")
    s.add_argument("--seed", type=int, help="random seed (default 0)")
    s.add_argument(
        "--method",
        choices=METHODS,
        help="auto (default: the optimum; hybrid when the file gives Harmony Search settings), hs, sqp, ipopt, hybrid",
    )
    s.add_argument(
        "--free-knots",
        dest="free_knots",
        type=int,
        metavar="E",
        help="free knots in every interval between via-points (shorter motions; default: the file's, else 0)",
    )
    s.add_argument("--runs", type=int, help="independent searches in parallel; the best is kept")
    s.add_argument(
        "--time-limit",
        dest="time_limit",
        type=float,
        metavar="SECONDS",
        help="stop there with the best motion so far (the whole solve; with --method hs, its search)",
    )
    s.add_argument("--output", metavar="FILE", help="write the result as JSON")
    s.add_argument("--csv", metavar="FILE", help="write samples of the trajectory as CSV")
    s.add_argument("--dt", type=float, default=0.01, help="sample step of --csv in seconds (default 0.01)")
    s.add_argument("--plot", metavar="FILE", help="write the trajectory figure")
    s.add_argument("--convergence", metavar="FILE", help="write the convergence figure")
    s.add_argument(
        "--rosbag",
        metavar="DIR",
        help='write a ROS 2 bag (a new directory) with the trajectory as one JointTrajectory (needs "hstraj[ros]")',
    )
    s.add_argument("--topic", default="/joint_trajectory", help="topic of --rosbag (default /joint_trajectory)")
    s.add_argument("--units", help="unit of the joint positions, for labels (default: the file's, else deg)")
    s.set_defaults(run=solve_file)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    missing = missing_extra(args)
    if missing:
        print(f"hstraj: error: {missing}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        for flag in FIGURE_FLAGS:
            if getattr(args, flag, None):
                check_figure_path(getattr(args, flag), f"--{flag}")
        return args.run(args)
    except HstrajError as err:  # bad input, the problem file's included; anything else is a bug
        print(f"hstraj: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # the reader left (`hstraj demo | head`): nothing to report
        sys.stdout = open(os.devnull, "w")
        return EXIT_OK
    except OSError as err:  # an output file that cannot be written
        print(f"hstraj: error: {err.filename or ''}: {err.strerror or err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("hstraj: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
