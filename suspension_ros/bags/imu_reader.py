"""Reading a log from a real vehicle: an IMU (sensor_msgs/Imu) and joint positions, no rclpy.

A bag recorded on a car usually holds an IMU on some topic and little else. :func:`imu_topics`
lists the bag's Imu topics, :func:`choose_imu_topic` picks the one to analyse (the only one, or
the one named; a one-line error listing the candidates otherwise), :func:`read_imu` reads it
whole into arrays and :func:`read_joint_positions` a JointState topic's positions (suspension
travel sensors). Nothing here resamples or judges the data: that is the analysis' job
(:mod:`~suspension_ros.analysis.vehicle_log`).

Time of a sample: its header stamp; when the header stamps do not advance (a driver that leaves
them 0), the bag's log time, and :attr:`ImuLog.stamp_source` says so. A vector the driver marks
as not measured (element 0 of its covariance -1, as the sensor_msgs/Imu definition asks) in every
message is reported as not measured.
"""

from __future__ import annotations

import functools
from array import array
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from suspension_ros import cdr
from suspension_ros.bags import fixed_layout as fl
from suspension_ros.bags.errors import BagError
from suspension_ros.bags.opening import open_bag
from suspension_ros.bags.raw_blocks import raw_blocks, raw_messages
from suspension_ros.bags.roles import deserialize_cdr_tolerant
from suspension_ros.bags.typestore import IMU, JOINT_STATE
from suspension_ros.bags.writer import absolute_topic_name
from suspension_ros.cdr import CdrError
from suspension_ros.core import units

__all__ = [
    'ImuLog',
    'JointLog',
    'choose_imu_topic',
    'imu_topics',
    'joint_state_topics',
    'read_imu',
    'read_joint_positions',
]

#: Stamp sources of a log.
HEADER, LOG_TIME = 'header', 'log time'


def imu_topics(available: Mapping[str, str | None]) -> list[str]:
    """The bag's sensor_msgs/Imu topics, sorted (``available``: topic -> message type)."""
    return sorted(t for t, msgtype in available.items() if msgtype == IMU)


def joint_state_topics(available: Mapping[str, str | None]) -> list[str]:
    """The bag's sensor_msgs/JointState topics, sorted."""
    return sorted(t for t, msgtype in available.items() if msgtype == JOINT_STATE)


def _listed(topics: list[str]) -> str:
    return ', '.join(topics) if topics else 'none'


def choose_imu_topic(
    path: str | Path, available: Mapping[str, str | None], requested: str | None = None
) -> str:
    """The IMU topic to analyse: ``requested`` (checked), or the bag's only Imu topic.

    Parameters
    ----------
    path : str or Path
        The bag, to name it in an error.
    available : mapping of str to str
        The bag's topics -> message types.
    requested : str, optional
        The topic the user named (``--imu-topic``); a relative name is taken from the root.

    Raises
    ------
    BagError
        One line: no Imu topic, several and none named (the candidates are listed), or the
        named topic missing or not an Imu.
    """
    candidates = imu_topics(available)
    if requested is not None:
        topic = absolute_topic_name(requested)
        if topic not in available:
            raise BagError(
                f'{path}: --imu-topic {requested}: not in the bag; IMU topics: '
                f'{_listed(candidates)}'
            )
        if available[topic] != IMU:
            raise BagError(
                f'{path}: --imu-topic {requested}: a {available[topic]}, not a {IMU}; IMU '
                f'topics: {_listed(candidates)}'
            )
        return topic
    if not candidates:
        others = ', '.join(f'{t} ({m})' for t, m in sorted(available.items())) or 'none'
        raise BagError(f'{path}: no {IMU} topic in the bag (topics: {others})')
    if len(candidates) > 1:
        raise BagError(
            f'{path}: {len(candidates)} IMU topics ({", ".join(candidates)}); pick one with '
            f'--imu-topic NAME (e.g. --imu-topic {candidates[0]})'
        )
    return candidates[0]


@dataclass
class ImuLog:
    """One IMU topic of a bag, every message in log order.

    Attributes
    ----------
    topic : str
        The topic.
    frame_id : str
        ``header.frame_id`` of the first message.
    stamps_ns : ndarray of int64, shape (N,)
        Time of each sample, ns (header stamps, or log times: :attr:`stamp_source`).
    linear_acceleration_m_s2 : ndarray, shape (N, 3)
        ``linear_acceleration`` x, y, z: the specific force, gravity included, m/s^2.
    angular_velocity_rad_s : ndarray, shape (N, 3)
        ``angular_velocity`` x, y, z, rad/s.
    linear_acceleration_measured, angular_velocity_measured : bool
        False when every message marks the vector as not measured (covariance[0] = -1).
    stamp_source : str
        ``'header'``, or ``'log time'`` when the header stamps do not advance.
    padded_messages : int
        Messages read only with the tolerant CDR path.
    """

    topic: str
    frame_id: str
    stamps_ns: np.ndarray
    linear_acceleration_m_s2: np.ndarray
    angular_velocity_rad_s: np.ndarray
    linear_acceleration_measured: bool
    angular_velocity_measured: bool
    stamp_source: str
    padded_messages: int = 0

    def __len__(self) -> int:
        return int(self.stamps_ns.size)


@dataclass
class JointLog:
    """The positions of one JointState topic, every message in log order.

    Attributes
    ----------
    topic : str
        The topic.
    names : tuple of str
        The joints, in the order of the first message's ``name``.
    stamps_ns : ndarray of int64, shape (N,)
        Time of each sample, ns (header stamps, or log times: :attr:`stamp_source`).
    positions : ndarray, shape (N, J)
        ``position`` of each joint, by name (NaN where a message lacks the joint).
    stamp_source : str
        ``'header'`` or ``'log time'``.
    padded_messages : int
        Messages read only with the tolerant CDR path.
    """

    topic: str
    names: tuple[str, ...]
    stamps_ns: np.ndarray
    positions: np.ndarray
    stamp_source: str
    padded_messages: int = 0


def _stamps(header: array, logged: array) -> tuple[np.ndarray, str]:
    """The header stamps, or the log times when the header stamps do not advance."""
    stamps = np.frombuffer(header, dtype=np.int64).copy() if len(header) else np.zeros(0, np.int64)
    if np.unique(stamps).size >= 2 or stamps.size < 2:
        return stamps, HEADER
    return np.frombuffer(logged, dtype=np.int64).copy(), LOG_TIME


#: What one message gives the reader: its values, in a fixed order per topic.
Extractor = Callable[[Any], Sequence[float]]


class _TopicReader:
    """Decodes one topic's messages one by one: ``fast`` first, rosbags where it cannot."""

    def __init__(
        self,
        path: Path,
        topic: str,
        deserialize: Callable[[Any, str], tuple[Any, bool]],
        extract: Callable[[Any], Extractor],
        fast: Callable[[bytes], tuple[int, str, Sequence[float]]] | None,
    ) -> None:
        self.path, self.topic = path, topic
        self._deserialize, self._extract, self._fast = deserialize, extract, fast
        self.values_of: Extractor | None = None
        self.frame_id: str | None = None
        self.padded = 0

    def one(self, connection: Any, logtime_ns: int, rawdata: Any) -> tuple[int, Sequence[float]]:
        """(header stamp ns, values) of one message."""
        if self._fast is not None:
            try:
                stamp_ns, frame, row = self._fast(rawdata)
            except CdrError:
                pass
            else:
                self.frame_id = frame if self.frame_id is None else self.frame_id
                return stamp_ns, row
        try:
            message, was_padded = self._deserialize(rawdata, connection.msgtype)
        except Exception as exc:  # noqa: BLE001 - as the loop reader's decode_message
            detail = ' '.join(str(exc).split()) or type(exc).__name__
            raise BagError(
                f'{self.path}: topic {self.topic}: message logged at {logtime_ns} ns cannot be '
                f'decoded as {connection.msgtype} (damaged or of another type): {detail}'
            ) from None
        if self.values_of is None:
            self.values_of = self._extract(message)
        self.frame_id = str(message.header.frame_id) if self.frame_id is None else self.frame_id
        self.padded += was_padded
        stamp = message.header.stamp
        return units.stamp_ns(stamp.sec, stamp.nanosec), self.values_of(message)

    def plan(self, layout: fl.FixedLayout, probe: Any) -> fl.Columns | None:
        """Where the values of a message of ``layout`` sit (None: decode it one by one)."""
        if self.values_of is not None:
            values_of = self.values_of
        elif self._fast is not None:  # the extractor does not depend on the first message
            values_of = self._extract(probe)
        else:
            return None
        try:
            return fl.Columns.of(layout, tuple(values_of(probe)))
        except (KeyError, IndexError):
            return None


def _read(
    path: Path,
    topic: str,
    msgtype: str,
    extract: Callable[[Any], Extractor],
    fast: Callable[[bytes], tuple[int, str, Sequence[float]]] | None = None,
    bulk: bool = True,
) -> tuple[np.ndarray, array, array, int, str]:
    """(values (N, K), header stamps, log times, padded count, first frame_id) of one topic.

    ``extract(first_message)`` gives the function that turns each decoded message into its K
    values, so only numbers are kept (not the decoded messages). ``fast``, when given, decodes
    the raw bytes into (stamp, frame_id, the same K values) without rosbags (several times
    quicker); a message it cannot read (:class:`~suspension_ros.cdr.CdrError`) is decoded by
    rosbags instead. With ``bulk``, the topic's first message is decoded so and every later one
    of a fixed layout in bulk (:mod:`~suspension_ros.bags.fixed_layout`, where its values sit
    learnt from the same extractor), the rest one by one.
    """
    reader = open_bag(path)
    try:
        types = {name: info.msgtype for name, info in reader.topics.items()}
        if types.get(topic) != msgtype:
            found = 'missing' if topic not in types else f'a {types[topic]}'
            raise BagError(f'{path}: topic {topic} is {found}; expected a {msgtype}')
        connections = [c for c in reader.connections if c.topic == topic]
        deserialize = functools.partial(deserialize_cdr_tolerant, reader.typestore)
        one = _TopicReader(path, topic, deserialize, extract, fast)
        values = array('d')
        header, logged = array('q'), array('q')
        if not bulk:
            for connection, logtime_ns, rawdata in raw_messages(path, reader, connections):
                stamp_ns, row = one.one(connection, logtime_ns, rawdata)
                header.append(stamp_ns)
                logged.append(int(logtime_ns))
                values.extend(row)
        else:
            caches = [fl.LayoutCache(c.msgtype, one.plan) for c in connections]
            width = 0
            for raw in raw_blocks(path, reader, connections):
                todo = np.arange(len(raw))
                first = None
                if not header and not width:  # the topic's first message, by itself
                    first = one.one(
                        connections[int(raw.connection[0])], int(raw.log_ns[0]), raw.data(0)
                    )
                    width = len(first[1])
                    todo = todo[1:]
                stamps = np.zeros(len(raw), dtype=np.int64)
                rows = np.empty((len(raw), width))
                if first is not None:
                    stamps[0], rows[0] = first
                rest = []
                for k in np.unique(raw.connection[todo]).tolist():
                    where = todo[raw.connection[todo] == k]
                    found, left = caches[k].split(raw.buf, raw.start[where], raw.size[where])
                    for columns, hit in found:
                        starts = raw.start[where[hit]]
                        stamps[where[hit]] = fl.stamps(raw.buf, starts)
                        rows[where[hit]] = columns.read(raw.buf, starts)
                    rest.append(where[left])
                for i in np.sort(np.concatenate(rest)).tolist() if rest else []:
                    connection = connections[int(raw.connection[i])]
                    stamps[i], rows[i] = one.one(connection, int(raw.log_ns[i]), raw.data(i))
                header.frombytes(stamps.tobytes())
                logged.frombytes(raw.log_ns.astype(np.int64).tobytes())
                values.frombytes(rows.tobytes())
    finally:
        reader.close()
    if not header:
        raise BagError(f'{path}: topic {topic} has no messages')
    columns = np.frombuffer(values, dtype=np.float64).reshape(len(header), -1).copy()
    return columns, header, logged, one.padded, one.frame_id or ''


def _imu_values(message: Any) -> tuple[float, ...]:
    a, w = message.linear_acceleration, message.angular_velocity
    return (
        a.x,
        a.y,
        a.z,
        w.x,
        w.y,
        w.z,
        float(message.linear_acceleration_covariance[0]),
        float(message.angular_velocity_covariance[0]),
    )


def _imu_fast(rawdata: bytes) -> tuple[int, str, tuple[float, ...]]:
    """:func:`_imu_values` of the raw bytes (:func:`~suspension_ros.cdr.decode_imu`)."""
    stamp_ns, frame_id, block = cdr.decode_imu(rawdata)
    w, a = cdr.IMU_ANGULAR_VELOCITY, cdr.IMU_LINEAR_ACCELERATION
    return (
        stamp_ns,
        frame_id,
        (
            *block[a : a + 3],
            *block[w : w + 3],
            block[cdr.IMU_LINEAR_ACCELERATION_COVARIANCE],
            block[cdr.IMU_ANGULAR_VELOCITY_COVARIANCE],
        ),
    )


def read_imu(path: str | Path, topic: str, *, bulk: bool = True) -> ImuLog:
    """Read every message of the Imu ``topic`` of the bag at ``path`` (whole arrays).

    Memory: 80 bytes per message while reading, 64 after (an hour at 1 kHz: about 300 MB).
    Messages are decoded from their plain-CDR bytes (:func:`~suspension_ros.cdr.decode_imu`),
    or by rosbags where those cannot be read so; with ``bulk``, those of a fixed layout many at
    a time with numpy (the same values).

    Raises
    ------
    BagError
        The bag cannot be opened, the topic is missing, not an Imu or empty, or a message
        cannot be decoded.
    """
    path = Path(path)
    columns, header, logged, padded, frame_id = _read(
        path, topic, IMU, lambda _: _imu_values, _imu_fast, bulk
    )
    stamps, source = _stamps(header, logged)
    return ImuLog(
        topic=topic,
        frame_id=frame_id,
        stamps_ns=stamps,
        linear_acceleration_m_s2=columns[:, 0:3].copy(),
        angular_velocity_rad_s=columns[:, 3:6].copy(),
        linear_acceleration_measured=bool(np.any(columns[:, 6] != -1.0)),
        angular_velocity_measured=bool(np.any(columns[:, 7] != -1.0)),
        stamp_source=source,
        padded_messages=padded,
    )


def _joint_names(message: Any) -> tuple[str, ...]:
    return tuple(str(n) for n in message.name[: len(message.position)])


def _positions_by_name(names: tuple[str, ...]) -> Extractor:
    """The positions of ``names`` in a message, by name (NaN for a joint it lacks)."""

    def values(message: Any) -> list[float]:
        index = {name: k for k, name in enumerate(_joint_names(message))}
        return [float(message.position[index[n]]) if n in index else float('nan') for n in names]

    return values


def read_joint_positions(path: str | Path, topic: str, *, bulk: bool = True) -> JointLog:
    """Read the joint positions of the JointState ``topic`` of the bag at ``path``.

    The joints are those the first message names; a later message's positions are taken by
    name (NaN for a joint it does not name, or names without a position). ``bulk`` as for
    :func:`read_imu`.

    Raises
    ------
    BagError
        The bag cannot be opened, the topic is missing, not a JointState, empty, or its first
        message names no joint with a position.
    """
    path = Path(path)

    names: tuple[str, ...] = ()

    def extractor(first: Any) -> Extractor:
        nonlocal names
        names = _joint_names(first)
        if not names:
            raise BagError(
                f'{path}: topic {topic}: the first message names no joint with a position '
                f'(name {list(first.name)}, {len(first.position)} positions)'
            )
        return _positions_by_name(names)

    columns, header, logged, padded, _ = _read(path, topic, JOINT_STATE, extractor, None, bulk)
    stamps, source = _stamps(header, logged)
    return JointLog(topic, names, stamps, columns, source, padded)
