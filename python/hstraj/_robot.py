"""Joint limits from a robot's own files: its URDF (``<limit lower upper velocity effort/>``
per joint) and MoveIt's ``joint_limits.yaml``, read with real parsers (the standard
library's XML parser, PyYAML's safe loader), for `Problem.from_robot`.

Both are in SI units: radians (metres for prismatic joints) per second, per second squared,
per second cubed. Where both files give a limit the YAML wins (MoveIt's own rule: it
refines the URDF); a keyword given to `from_robot` wins over both.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import yaml

from ._errors import invalid, wrong_type

#: Limits per joint name: quantity (a `Problem` keyword) -> value.
Limits = Dict[str, Dict[str, float]]

#: The limits `Problem` needs for every joint, with what to tell a user who lacks one.
REQUIRED = (
    ("max_velocity", "velocity", "a URDF gives it as <limit velocity=...>, MoveIt as has_velocity_limits/max_velocity"),
    (
        "max_acceleration",
        "acceleration",
        "a URDF has no acceleration limits; MoveIt's joint_limits.yaml gives them as "
        "has_acceleration_limits/max_acceleration",
    ),
    (
        "max_jerk",
        "jerk",
        "a URDF has no jerk limits and few joint_limits.yaml files give one "
        "(has_jerk_limits/max_jerk); pass max_jerk= (one value, or one per joint)",
    ),
)

#: MoveIt's keys: (flag, value key, Problem keyword).
MOVEIT_KEYS = (
    ("has_velocity_limits", "max_velocity", "max_velocity"),
    ("has_acceleration_limits", "max_acceleration", "max_acceleration"),
    ("has_jerk_limits", "max_jerk", "max_jerk"),
    ("has_position_limits", "min_position", "min_position"),
    ("has_position_limits", "max_position", "max_position"),
)

#: The bound given to a joint without position limits (a continuous joint) when the other
#: joints have them: `Problem` takes position limits for all joints or none, and no motion
#: reaches this (a quarter of the largest float, so that the span of the two stays finite).
UNBOUNDED = 0.25 * 1.7976931348623157e308

#: Joint types that cannot move, and so cannot be planned for.
STATIC_TYPES = ("fixed", "floating", "planar")


def _number(value, where: str, key: str) -> float:
    """A YAML or XML number, with an error naming the file, joint and key."""
    if isinstance(value, bool):
        raise wrong_type(f"{where}: {key} must be a number, got {value!r}", key, value)
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise wrong_type(f"{where}: {key} must be a number, got {value!r}", key, value) from None
    if math.isnan(number):
        raise invalid(f"{where}: {key} is NaN", key, value=number)
    return number


def read_urdf(path) -> Tuple[Limits, Dict[str, str]]:
    """Limits per joint from a URDF file, and each joint's type."""
    path = Path(path)
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as err:
        raise invalid(f"{path}: not valid XML: {err}", "urdf", value=str(path)) from None
    if root.tag != "robot":
        raise invalid(f"{path}: not a URDF (the root element is <{root.tag}>, not <robot>)", "urdf", value=str(path))
    limits: Limits = {}
    types: Dict[str, str] = {}
    # The robot's own <joint> elements only: <transmission> elements have <joint> children too.
    for joint in root.findall("joint"):
        name = joint.get("name")
        if not name:
            raise invalid(f"{path}: a <joint> without a name", "urdf", value=str(path))
        types[name] = joint.get("type", "")
        entry: Dict[str, float] = {}
        limit = joint.find("limit")
        if limit is not None:
            where = f"{path}: joint {name!r} <limit>"
            if limit.get("velocity") is not None:
                entry["max_velocity"] = _number(limit.get("velocity"), where, "velocity")
            # A continuous joint has no position limits whatever its <limit> says.
            if types[name] != "continuous":
                for attribute, quantity in (("lower", "min_position"), ("upper", "max_position")):
                    if limit.get(attribute) is not None:
                        entry[quantity] = _number(limit.get(attribute), where, attribute)
        limits[name] = entry
    return limits, types


class _LimitsLoader(yaml.SafeLoader):
    """PyYAML's safe loader, plus the ``!degrees`` and ``!radians`` tags that Universal
    Robots' ur_description uses in its joint_limits.yaml (xacro converts them; so do we)."""


def _degrees(loader, node):
    return math.radians(float(loader.construct_scalar(node)))


def _radians(loader, node):
    return float(loader.construct_scalar(node))


_LimitsLoader.add_constructor("!degrees", _degrees)
_LimitsLoader.add_constructor("!radians", _radians)


def read_joint_limits(path) -> Limits:
    """Limits per joint from a MoveIt ``joint_limits.yaml``: only those whose ``has_*`` flag
    is true."""
    path = Path(path)
    try:
        data = yaml.load(path.read_text(encoding="utf-8"), Loader=_LimitsLoader)
    except yaml.YAMLError as err:
        raise invalid(f"{path}: not valid YAML: {err}", "joint_limits", value=str(path)) from None
    if not isinstance(data, dict) or not isinstance(data.get("joint_limits"), dict):
        raise invalid(
            f"{path}: not a MoveIt joint limits file (expected a top-level 'joint_limits' mapping of joint names)",
            "joint_limits",
            value=str(path),
        )
    limits: Limits = {}
    for name, spec in data["joint_limits"].items():
        where = f"{path}: joint_limits.{name}"
        if not isinstance(spec, dict):
            raise invalid(f"{where} must be a mapping of limits, got {spec!r}", "joint_limits", value=spec)
        entry: Dict[str, float] = {}
        for flag, key, quantity in MOVEIT_KEYS:
            if flag in spec and not isinstance(spec[flag], bool):
                raise wrong_type(f"{where}.{flag} must be true or false, got {spec[flag]!r}", flag, spec[flag])
            if spec.get(flag):
                if key not in spec:
                    raise invalid(f"{where}: {flag} is true but {key} is missing", key)
                entry[quantity] = _number(spec[key], where, key)
        limits[str(name)] = entry
    return limits


def robot_limits(
    joint_names: Sequence[str], urdf=None, joint_limits=None, overrides: Optional[dict] = None
) -> Dict[str, object]:
    """`Problem` keywords for these joints, in their order: the limits from the files, then
    `overrides` (any keyword of `Problem`) on top."""
    overrides = dict(overrides or {})
    if urdf is None and joint_limits is None:
        raise invalid("from_robot needs urdf=, joint_limits= or both (paths to the robot's files)", "urdf")
    sources: List[Tuple[str, Limits]] = []  # in rising precedence
    types: Dict[str, str] = {}
    if urdf is not None:
        urdf_values, types = read_urdf(urdf)
        sources.append((str(urdf), urdf_values))
    if joint_limits is not None:
        sources.append((str(joint_limits), read_joint_limits(joint_limits)))
    files = " or ".join(name for name, _ in sources)
    merged: List[Dict[str, float]] = []
    for j, name in enumerate(joint_names):
        if not any(name in values for _, values in sources):
            known = sorted({n for _, values in sources for n in values})
            shown = ", ".join(known[:12]) + (", ..." if len(known) > 12 else "")
            raise invalid(
                f"joint {name!r} is not in {files} (joints there: {shown})", "joint_names", joint=j, value=name
            )
        if types.get(name) in STATIC_TYPES:
            raise invalid(
                f"joint {name!r} is a {types[name]} joint in {urdf}: it has no single position to plan",
                "joint_names",
                joint=j,
                value=name,
            )
        entry: Dict[str, float] = {}
        for _, values in sources:
            entry.update(values.get(name, {}))
        merged.append(entry)
    keywords: Dict[str, object] = {}
    for quantity, label, hint in REQUIRED:
        if quantity in overrides:
            continue
        for j, (name, entry) in enumerate(zip(joint_names, merged)):
            if quantity not in entry:
                raise invalid(f"joint {name!r} has no {label} limit in {files} ({hint})", quantity, joint=j, value=name)
        keywords[quantity] = [entry[quantity] for entry in merged]
    for quantity, sign in (("min_position", -1.0), ("max_position", 1.0)):
        if quantity not in overrides and any(quantity in entry for entry in merged):
            keywords[quantity] = [entry.get(quantity, sign * UNBOUNDED) for entry in merged]
    if ("min_position" in keywords) != ("max_position" in keywords):
        # One side from the files, the other from neither: that side is unbounded.
        missing = "max_position" if "min_position" in keywords else "min_position"
        if missing not in overrides:
            sign = 1.0 if missing == "max_position" else -1.0
            keywords[missing] = [sign * UNBOUNDED] * len(merged)
    keywords.update(overrides)
    return keywords
