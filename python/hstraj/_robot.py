"""Joint limits from a robot's own files: its URDF (``<limit lower upper velocity effort/>``
per joint) and MoveIt's ``joint_limits.yaml``, read with real parsers (the standard
library's XML parser, PyYAML's safe loader), for `Problem.from_robot`.

Both are in SI units: radians (metres for prismatic joints) per second, per second squared,
per second cubed. Where both files give a limit the YAML wins (MoveIt's own rule: it
refines the URDF); a keyword given to `from_robot` wins over both.
"""

from __future__ import annotations

import dataclasses
import math
import re
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import yaml

from ._errors import invalid, one_line, shown, wrong_type
from ._files import read_bytes, read_text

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


def _number(value, where: str, key: str, text: bool = False) -> float:
    """A YAML number, or with `text` an XML attribute's text (a URDF's numbers are attribute
    text; a YAML string is not a number: MoveIt refuses ``max_velocity: "1"``), finite, with
    an error naming the file, joint and key (an infinite limit reached the `Problem`, whose
    error named neither)."""
    if isinstance(value, bool) or (isinstance(value, str) and not text):
        raise wrong_type(f"{where}: {key} must be a number, got {shown(value)}", key, value)
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise wrong_type(f"{where}: {key} must be a number, got {shown(value)}", key, value) from None
    if math.isnan(number):
        raise invalid(f"{where}: {key} is NaN", key, value=number)
    if math.isinf(number):
        raise invalid(f"{where}: {key} is {number} (a limit must be finite)", key, value=number)
    return number


#: The joint types of the URDF specification.
URDF_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


@dataclasses.dataclass(frozen=True)
class UrdfJoint:
    """What a URDF says of one joint: its type, its limits, and the joint it mimics."""

    type: str
    limits: Dict[str, float]
    mimics: Optional[str] = None


def _local(tag: str) -> str:
    """An element's name without its XML namespace (`{uri}robot` is `robot`)."""
    return tag.rsplit("}", 1)[-1]


def _urdf_joint(path: Path, name: str, joint) -> UrdfJoint:
    type_ = joint.get("type")
    if type_ not in URDF_TYPES:
        got = "no type" if type_ is None else f"type {shown(type_)}"
        raise invalid(
            f"{path}: joint {shown(name)} has {got} (a URDF joint is one of {', '.join(URDF_TYPES)})",
            "urdf",
            value=str(path),
        )
    children = {_local(child.tag): child for child in joint}
    entry: Dict[str, float] = {}
    limit = children.get("limit")
    if limit is not None:
        where = f"{path}: joint {shown(name)} <limit>"
        if limit.get("velocity") is not None:
            entry["max_velocity"] = _number(limit.get("velocity"), where, "velocity", text=True)
        # A continuous joint has no position limits whatever its <limit> says. Where one of
        # lower and upper is given the other is the specification's default, 0; where
        # neither is, the URDF gives no position limits.
        given = [limit.get("lower"), limit.get("upper")]
        if type_ != "continuous" and any(v is not None for v in given):
            for attribute, quantity, value in zip(("lower", "upper"), ("min_position", "max_position"), given):
                entry[quantity] = 0.0 if value is None else _number(value, where, attribute, text=True)
    mimic = children.get("mimic")
    return UrdfJoint(type_, entry, None if mimic is None else str(mimic.get("joint", "")))


def read_urdf(path) -> Dict[str, UrdfJoint]:
    """Each joint of a URDF file, by name. A joint defined twice, or of a type the
    specification does not have, makes the file invalid."""
    data = read_bytes(path, "urdf")
    path = Path(path)
    # Entity declarations are how XML expands a few bytes into gigabytes; no URDF has one.
    if b"<!ENTITY" in data:
        raise invalid(f"{path}: XML entity declarations are not allowed in a URDF", "urdf", value=str(path))
    try:
        root = ElementTree.fromstring(data)
    except ElementTree.ParseError as err:
        raise invalid(f"{path}: not valid XML: {one_line(str(err))}", "urdf", value=str(path)) from None
    if _local(root.tag) != "robot":
        raise invalid(
            f"{path}: not a URDF (the root element is <{shown(root.tag)[1:-1]}>, not <robot>)", "urdf", value=str(path)
        )
    joints: Dict[str, UrdfJoint] = {}
    # The robot's own <joint> elements only: <transmission> elements have <joint> children too.
    for joint in (child for child in root if _local(child.tag) == "joint"):
        name = joint.get("name")
        if not name:
            raise invalid(f"{path}: a <joint> without a name", "urdf", value=str(path))
        if name in joints:
            raise invalid(f"{path}: joint {shown(name)} is defined twice", "urdf", value=str(path))
        joints[name] = _urdf_joint(path, name, joint)
    return joints


class _LimitsLoader(yaml.SafeLoader):
    """PyYAML's safe loader, plus the ``!degrees`` and ``!radians`` tags that Universal
    Robots' ur_description uses in its joint_limits.yaml (xacro converts them; so do we),
    and without aliases: nine levels of nine-fold aliases in 345 bytes expand to 4 GB, and
    no joint_limits.yaml needs one."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            raise yaml.composer.ComposerError(
                None, None, "aliases (*name) are not allowed in hstraj's input files", self.peek_event().start_mark
            )
        return super().compose_node(parent, index)


#: A decimal number, as the angle tags take it (not YAML's hex, octal or `.inf` forms).
_DECIMAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def _angle(loader, node, factor: float) -> float:
    text = loader.construct_scalar(node)
    if not isinstance(text, str) or not _DECIMAL.fullmatch(text.strip()):
        raise yaml.constructor.ConstructorError(
            None, None, f"{node.tag} needs a decimal number, got {shown(text)}", node.start_mark
        )
    return float(text) * factor


_LimitsLoader.add_constructor("!degrees", lambda loader, node: _angle(loader, node, math.pi / 180.0))
_LimitsLoader.add_constructor("!radians", lambda loader, node: _angle(loader, node, 1.0))


def read_joint_limits(path) -> Limits:
    """Limits per joint from a MoveIt ``joint_limits.yaml``: only those whose ``has_*`` flag
    is true."""
    text = read_text(path, "joint_limits")
    path = Path(path)
    try:
        data = yaml.load(text, Loader=_LimitsLoader)
    except yaml.YAMLError as err:
        raise invalid(f"{path}: not valid YAML: {one_line(str(err))}", "joint_limits", value=str(path)) from None
    except RecursionError:
        raise invalid(f"{path}: nested too deeply to be a joint limits file", "joint_limits", value=str(path)) from None
    if not isinstance(data, dict) or not isinstance(data.get("joint_limits"), dict):
        raise invalid(
            f"{path}: not a MoveIt joint limits file (expected a top-level 'joint_limits' mapping of joint names)",
            "joint_limits",
            value=str(path),
        )
    limits: Limits = {}
    for name, spec in data["joint_limits"].items():
        where = f"{path}: joint_limits.{one_line(str(name))}"
        if not isinstance(spec, dict):
            raise invalid(f"{where} must be a mapping of limits, got {shown(spec)}", "joint_limits", value=shown(spec))
        entry: Dict[str, float] = {}
        for flag, key, quantity in MOVEIT_KEYS:
            if flag in spec and not isinstance(spec[flag], bool):
                raise wrong_type(
                    f"{where}.{flag} must be true or false, got {shown(spec[flag])}", flag, shown(spec[flag])
                )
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
    joints: Dict[str, UrdfJoint] = {}
    if urdf is not None:
        joints = read_urdf(urdf)
        sources.append((str(urdf), {name: joint.limits for name, joint in joints.items()}))
    if joint_limits is not None:
        sources.append((str(joint_limits), read_joint_limits(joint_limits)))
    files = " or ".join(name for name, _ in sources)
    merged: List[Dict[str, float]] = []
    # The file each limit came from, for the messages.
    origins: List[Dict[str, str]] = []
    for j, name in enumerate(joint_names):
        if not any(name in values for _, values in sources):
            known = sorted({n for _, values in sources for n in values})
            listed = ", ".join(one_line(n, 60) for n in known[:12]) + (", ..." if len(known) > 12 else "")
            raise invalid(
                f"joint {shown(name)} is not in {files} (joints there: {listed})", "joint_names", joint=j, value=name
            )
        joint = joints.get(name)
        if joint is not None and joint.type in STATIC_TYPES:
            raise invalid(
                f"joint {shown(name)} is a {joint.type} joint in {urdf}: it has no single position to plan",
                "joint_names",
                joint=j,
                value=name,
            )
        if joint is not None and joint.mimics is not None:
            raise invalid(
                f"joint {shown(name)} mimics joint {shown(joint.mimics)} in {urdf}: it follows that joint and "
                "cannot be planned on its own (leave it out of joint_names)",
                "joint_names",
                joint=j,
                value=name,
            )
        entry: Dict[str, float] = {}
        origin: Dict[str, str] = {}
        for file, values in sources:
            entry.update(values.get(name, {}))
            origin.update({quantity: file for quantity in values.get(name, {})})
        merged.append(entry)
        origins.append(origin)
    keywords: Dict[str, object] = {}
    for quantity, label, hint in REQUIRED:
        if quantity in overrides:
            continue
        for j, (name, entry) in enumerate(zip(joint_names, merged)):
            if quantity not in entry:
                raise invalid(
                    f"joint {shown(name)} has no {label} limit in {files} ({hint})", quantity, joint=j, value=name
                )
            if not entry[quantity] > 0:
                raise invalid(
                    f"joint {shown(name)} has a {label} limit of {entry[quantity]!r} in {origins[j][quantity]}: "
                    f"a limit must be positive (pass {quantity}= to override it)",
                    quantity,
                    index=j,
                    joint=j,
                    value=entry[quantity],
                )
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
