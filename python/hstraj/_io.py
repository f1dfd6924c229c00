"""Problem files (TOML or JSON) and result JSON.

A problem file holds ``waypoints`` (a list of rows, each a via-point with one value per
joint), ``max_velocity``, ``max_acceleration``, ``max_jerk`` (a list per joint, or one
number for all), optionally ``min_position``, ``max_position``, ``time_weight``,
``jerk_weight``, ``free_knots`` (a count for every interval between via-points, or one per
interval), ``units``, and a ``[solver]`` table with any keyword of `hstraj.solve`
(``iterations``, ``seed``, ``method``, ``runs``, ``hms``, ``hmcr``, ``par``, ``bw``,
``variant``, ...).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, Dict, Tuple

from ._errors import HstrajError
from ._problem import Problem
from ._solve import HS_SETTINGS

PROBLEM_KEYS = {
    "waypoints",
    "max_velocity",
    "max_acceleration",
    "max_jerk",
    "min_position",
    "max_position",
    "time_weight",
    "jerk_weight",
    "free_knots",
}
REQUIRED_KEYS = ("waypoints", "max_velocity", "max_acceleration", "max_jerk")
SOLVER_KEYS = {"method", "time_limit", *HS_SETTINGS}


class ProblemFileError(HstrajError):
    """A problem file that cannot be read; the message names the file and the key."""


def _load_mapping(path: Path) -> Dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ProblemFileError(f"{path}: cannot read: {err.strerror or err}") from None
    suffix = path.suffix.lower()
    try:
        if suffix == ".toml":
            if sys.version_info >= (3, 11):
                import tomllib
            else:  # pragma: no cover - Python < 3.11
                import tomli as tomllib
            return tomllib.loads(text)
        if suffix == ".json":
            data = json.loads(text)
            if not isinstance(data, dict):
                raise ProblemFileError(f"{path}: the top level must be an object, got {type(data).__name__}")
            return data
    except ValueError as err:  # json.JSONDecodeError and tomllib.TOMLDecodeError
        if isinstance(err, ProblemFileError):
            raise
        raise ProblemFileError(f"{path}: not valid {suffix[1:].upper()}: {err}") from None
    raise ProblemFileError(f"{path}: unknown format {suffix or '(no extension)'!r}; use .toml or .json")


def load_problem_file(path) -> Tuple[Problem, Dict[str, Any], str]:
    """`(problem, solver settings, units)` from a TOML or JSON problem file."""
    path = Path(path)
    data = _load_mapping(path)
    solver = data.pop("solver", {})
    units = data.pop("units", "deg")
    if not isinstance(solver, dict):
        raise ProblemFileError(f"{path}: 'solver' must be a table of settings, got {type(solver).__name__}")
    if not isinstance(units, str):
        raise ProblemFileError(f"{path}: 'units' must be a string, got {units!r}")
    for key in REQUIRED_KEYS:
        if key not in data:
            raise ProblemFileError(f"{path}: missing key '{key}'")
    unknown = sorted(set(data) - PROBLEM_KEYS)
    if unknown:
        raise ProblemFileError(
            f"{path}: unknown key '{unknown[0]}' (known: {', '.join(sorted(PROBLEM_KEYS | {'solver', 'units'}))})"
        )
    unknown = sorted(set(solver) - SOLVER_KEYS)
    if unknown:
        raise ProblemFileError(f"{path}: unknown key 'solver.{unknown[0]}' (known: {', '.join(sorted(SOLVER_KEYS))})")
    try:
        problem = Problem(
            data["waypoints"],
            data["max_velocity"],
            data["max_acceleration"],
            data["max_jerk"],
            min_position=data.get("min_position"),
            max_position=data.get("max_position"),
            time_weight=data.get("time_weight", 1.0),
            free_knots=data.get("free_knots", 0),
            jerk_weight=data.get("jerk_weight", 0.0),
        )
    except HstrajError as err:
        raise ProblemFileError(
            f"{path}: {err}", quantity=err.quantity, index=err.index, joint=err.joint, value=err.value
        ) from None
    return problem, solver, units


def problem_to_dict(problem: Problem) -> Dict[str, Any]:
    return {
        k: (None if v is None else (v.tolist() if hasattr(v, "tolist") else v)) for k, v in problem._arguments().items()
    }


def problem_from_dict(data: Dict[str, Any]) -> Problem:
    arguments = dict(data)
    return Problem(
        arguments.pop("waypoints"),
        arguments.pop("max_velocity"),
        arguments.pop("max_acceleration"),
        arguments.pop("max_jerk"),
        **arguments,
    )
