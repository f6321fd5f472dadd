"""The one rosbags typestore of the package and the message definitions a bag embeds.

ROS 2 *kilted* is the distribution the nodes are tested with; its standard message types
(sensor_msgs, std_msgs, rosgraph_msgs, ...) are what the topic contract uses. Building a typestore
costs a few milliseconds and its deserialisers are generated lazily per type, so one instance is
shared by the writer and the reader.
"""

from __future__ import annotations

import functools
from typing import Any

from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from suspension_ros.bags.errors import BagError

#: The ROS 2 distribution whose message definitions bags embed.
STORE = Stores.ROS2_KILTED

# Message types a loop bag uses, by their ROS 2 names.
JOINT_STATE = 'sensor_msgs/msg/JointState'
IMU = 'sensor_msgs/msg/Imu'
CLOCK = 'rosgraph_msgs/msg/Clock'
HEADER = 'std_msgs/msg/Header'
TIME = 'builtin_interfaces/msg/Time'
VECTOR3 = 'geometry_msgs/msg/Vector3'
QUATERNION = 'geometry_msgs/msg/Quaternion'


@functools.cache
def typestore() -> Typestore:
    """The shared ROS 2 kilted typestore (built once per process)."""
    return get_typestore(STORE)


def message_class(msgtype: str) -> Any:
    """The rosbags message class of ``msgtype`` (e.g. ``'sensor_msgs/msg/Imu'``).

    Raises
    ------
    BagError
        The type is not a standard ROS 2 kilted message.
    """
    try:
        return typestore().types[msgtype]
    except KeyError:
        raise BagError(f'message type {msgtype!r} is not in the {STORE.name} typestore') from None


@functools.cache
def message_definition(msgtype: str) -> tuple[str, str]:
    """``(msgdef, rihs01)`` of ``msgtype``: what a rosbag2 connection embeds.

    ``msgdef`` is the concatenated ``.msg`` text of the type and its dependencies (the format
    ``ros2 bag record`` writes); ``rihs01`` the ROS 2 type hash, so readers without our typestore
    can deserialise the bag and check that the definition is the one the publisher used.
    """
    message_class(msgtype)  # a clear error for an unknown type
    msgdef, _ = typestore().generate_msgdef(msgtype, ros_version=2)
    return msgdef, typestore().hash_rihs01(msgtype)
