"""A planned trajectory as a ROS 2 bag: one ``trajectory_msgs/msg/JointTrajectory`` message,
written with the `rosbags` library (pure Python, no ROS installation; the ``hstraj[ros]``
extra), in rosbag2's sqlite3 storage, which every ROS 2 distribution reads."""

from __future__ import annotations

import errno
import inspect
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import numpy as np

from ._errors import invalid, one_line, shown, wrong_type
from ._validate import as_path

if TYPE_CHECKING:
    from ._trajectory import Trajectory

MESSAGE_TYPE = "trajectory_msgs/msg/JointTrajectory"
#: rosbag2's metadata version where the library lets us choose (rosbags >= 0.10 writes 8 or
#: 9): the older one, for older readers.
BAG_VERSION = 8


def _rosbags():
    try:
        from rosbags.rosbag2 import Writer, WriterError
        from rosbags.typesys import Stores, get_typestore
    except ImportError as err:
        raise ImportError('writing a ROS 2 bag needs rosbags: pip install "hstraj[ros]"') from err
    # JointTrajectory and its parts are the same message in every ROS 2 distribution.
    return Writer, WriterError, get_typestore(Stores.ROS2_HUMBLE)


#: The longest fully qualified topic name ROS 2 takes: rmw's `RMW_TOPIC_MAX_NAME_LENGTH`
#: (255, less 8 reserved for the middleware's prefixes).
TOPIC_MAX_LENGTH = 255 - 8


def check_topic(topic) -> str:
    """A ROS 2 topic name: ``/``-separated tokens of letters, digits and underscores, none
    starting with a digit, no empty token, at most `TOPIC_MAX_LENGTH` characters fully
    qualified (the rules of rmw's and rcl's topic name validation that apply to a fully
    qualified name, without substitutions)."""
    if not isinstance(topic, str):
        raise wrong_type(f"topic must be a string, got {shown(topic)}", "topic", topic)
    qualified = topic if topic.startswith("/") else "/" + topic
    if len(qualified) > TOPIC_MAX_LENGTH:
        raise invalid(
            f"topic {shown(topic)} is {len(qualified)} characters long fully qualified; ROS 2 takes at most"
            f" {TOPIC_MAX_LENGTH}",
            "topic",
            value=shown(topic),
        )
    for token in qualified[1:].split("/"):
        if not token or token[0].isdigit() or not all(c.isascii() and (c.isalnum() or c == "_") for c in token):
            raise invalid(
                f"topic {shown(topic)} is not a valid ROS 2 topic name (tokens of letters, digits and underscores, "
                "separated by '/', none empty or starting with a digit)",
                "topic",
                value=topic,
            )
    return qualified


def check_new_bag(path) -> Path:
    """`path` as a bag directory to create: rosbag2 never overwrites a bag, so an existing
    path is a `FileExistsError` (an OSError, which the CLI reports), raised before any work."""
    path = as_path("path", path)
    # lexists: a dangling symbolic link exists too (rosbag2 cannot create a bag through it).
    if os.path.lexists(path):
        raise FileExistsError(errno.EEXIST, "a ROS 2 bag is a new directory, and this exists already", str(path))
    return path


def write_rosbag(
    trajectory: "Trajectory",
    path,
    *,
    topic: str = "/joint_trajectory",
    dt: Optional[float] = None,
    joint_names=None,
    convert_degrees: bool = False,
) -> Path:
    """Write the trajectory as one JointTrajectory message to a new bag directory `path`;
    returns the path. See `Trajectory.to_rosbag`."""
    topic = check_topic(topic)
    message = trajectory.to_joint_trajectory(dt, joint_names, convert_degrees=convert_degrees)
    path = check_new_bag(path)
    Writer, WriterError, store = _rosbags()
    types = store.types
    stamp = time.time_ns()
    msg = types[MESSAGE_TYPE](
        header=types["std_msgs/msg/Header"](
            stamp=types["builtin_interfaces/msg/Time"](sec=stamp // 1_000_000_000, nanosec=stamp % 1_000_000_000),
            frame_id="",
        ),
        joint_names=message["joint_names"],
        points=[
            types["trajectory_msgs/msg/JointTrajectoryPoint"](
                positions=np.asarray(point["positions"], dtype=np.float64),
                velocities=np.asarray(point["velocities"], dtype=np.float64),
                accelerations=np.asarray(point["accelerations"], dtype=np.float64),
                effort=np.zeros(0, dtype=np.float64),
                time_from_start=types["builtin_interfaces/msg/Duration"](**point["time_from_start"]),
            )
            for point in message["points"]
        ],
    )
    # rosbags 0.9 (the last for Python 3.9) has no version argument and writes its own.
    options = {"version": BAG_VERSION} if "version" in inspect.signature(Writer).parameters else {}
    try:
        with Writer(path, **options) as writer:
            connection = writer.add_connection(topic, MESSAGE_TYPE, typestore=store)
            writer.write(connection, stamp, store.serialize_cdr(msg, MESSAGE_TYPE))
    except WriterError as err:  # a directory that cannot be made there (its parent missing, ...)
        raise OSError(errno.EIO, f"cannot write the bag: {one_line(str(err))}", str(path)) from None
    return path
