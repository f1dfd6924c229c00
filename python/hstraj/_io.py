"""Problem files (TOML or JSON) and result JSON.

A problem file holds ``waypoints`` (a list of rows, each a via-point with one value per
joint), ``max_velocity``, ``max_acceleration``, ``max_jerk`` (a list per joint, or one
number for all), optionally ``min_position``, ``max_position``, ``time_weight``,
``jerk_weight``, ``free_knots`` (a count for every interval between via-points, or one per
interval), ``start_velocity``, ``start_acceleration``, ``end_velocity``,
``end_acceleration`` (per joint or one number; rest by default), ``via_tolerance`` (one
number or one per joint for the intermediate via-points, or a row per via-point; exact
passage by default), ``joint_names``, ``units``,
and a ``[solver]`` table with any keyword of `hstraj.solve`
(``iterations``, ``seed``, ``method``, ``runs``, ``hms``, ``hmcr``, ``par``, ``bw``,
``variant``, ...).

With ``urdf`` and/or ``joint_limits`` (paths to the robot's URDF and MoveIt
``joint_limits.yaml``, relative to the problem file) the limits come from those files, as in
`Problem.from_robot`: ``joint_names`` is then required, the limit keys become optional
overrides, and ``units`` defaults to ``"rad"`` (the files' unit) instead of ``"deg"``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Tuple

from ._errors import HstrajError, one_line, shown
from ._files import parse_json, parse_toml, read_text
from ._problem import PROBLEM_KEYS, REQUIRED_KEYS, Problem
from ._solve import SEARCH_KEYWORDS

ROBOT_KEYS = {"urdf", "joint_limits"}
#: A problem file's solver keys: the method and a search's settings and time limit (a file
#: has no `config` object and no progress bar).
SOLVER_KEYS = {"method", *SEARCH_KEYWORDS} - {"config", "progress"}


class ProblemFileError(HstrajError):
    """A problem file that cannot be read; the message names the file and the key."""


def _load_mapping(path: Path) -> Dict[str, Any]:
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise ProblemFileError(
            f"{path}: unknown format {one_line(suffix, 40) or '(no extension)'!r}; use .toml or .json"
        )
    try:
        text = read_text(path, "problem")
        data = parse_toml(text, str(path), "problem") if suffix == ".toml" else parse_json(text, str(path), "problem")
    except OSError as err:
        raise ProblemFileError(f"{path}: cannot read: {err.strerror or err}") from None
    except HstrajError as err:
        raise ProblemFileError(str(err), quantity=err.quantity) from None
    if not isinstance(data, dict):
        raise ProblemFileError(f"{path}: the top level must be an object, got {type(data).__name__}")
    return data


def load_problem_file(path) -> Tuple[Problem, Dict[str, Any], str]:
    """`(problem, solver settings, units)` from a TOML or JSON problem file."""
    path = Path(path)
    data = _load_mapping(path)
    solver = data.pop("solver", {})
    robot = {key: data.pop(key) for key in sorted(ROBOT_KEYS & set(data))}
    units = data.pop("units", "rad" if robot else "deg")
    if not isinstance(solver, dict):
        raise ProblemFileError(f"{path}: 'solver' must be a table of settings, got {type(solver).__name__}")
    if not isinstance(units, str):
        raise ProblemFileError(f"{path}: 'units' must be a string, got {shown(units)}")
    for key, value in robot.items():
        if not isinstance(value, str):
            raise ProblemFileError(f"{path}: '{key}' must be a path (a string), got {shown(value)}")
    required = ("waypoints", "joint_names") if robot else REQUIRED_KEYS
    for key in required:
        if key not in data:
            because = " (the limits come from the robot's files, which name the joints)" if robot else ""
            raise ProblemFileError(f"{path}: missing key '{key}'{because}")
    unknown = sorted(set(data) - PROBLEM_KEYS)
    if unknown:
        known = PROBLEM_KEYS | ROBOT_KEYS | {"solver", "units"}
        raise ProblemFileError(f"{path}: unknown key {shown(unknown[0])} (known: {', '.join(sorted(known))})")
    unknown = sorted(set(solver) - SOLVER_KEYS)
    if unknown:
        raise ProblemFileError(
            f"{path}: unknown key {shown('solver.' + unknown[0])} (known: {', '.join(sorted(SOLVER_KEYS))})"
        )
    try:
        if robot:
            files = {key: path.parent / value for key, value in robot.items()}
            waypoints, names = data.pop("waypoints"), data.pop("joint_names")
            problem = Problem.from_robot(waypoints, names, **files, **data)
        else:
            # Its keys are `Problem.to_dict`'s (checked above), so `from_dict` reads them.
            problem = Problem.from_dict(data)
    except HstrajError as err:
        raise ProblemFileError(
            f"{path}: {err}", quantity=err.quantity, index=err.index, joint=err.joint, value=err.value
        ) from None
    return problem, solver, units
