"""Reading a whole vehicle's bag: which corners and body it holds, and the body's state (no rclpy).

A vehicle bag (``docs/full_car.md``) has ``<ns>/body/state`` (sensor_msgs/JointState: heave,
pitch, roll) and, per corner, the quarter car's loop topics in ``<ns>/<corner>/``, ``<ns>`` the
vehicle's namespace (root by default). :func:`find_vehicle` recognises one from the bag's topic
list; each corner is then read with the quarter-car reader in its namespace
(:mod:`~suspension_ros.bags.reader`), and the body with :class:`BodyStateStream`, a message or a
block of messages at a time (bounded memory).
"""

from __future__ import annotations

import functools
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from suspension_ros import contract
from suspension_ros.bags import fixed_layout as fl
from suspension_ros.bags.errors import BagError
from suspension_ros.bags.opening import open_bag
from suspension_ros.bags.raw_blocks import raw_blocks, raw_messages
from suspension_ros.bags.roles import deserialize_cdr_tolerant
from suspension_ros.bags.vehicle_writer import corner_namespace
from suspension_ros.bags.writer import absolute_topic_name
from suspension_ros.core import names, units
from suspension_ros.core.plant.body_record import BODY_CHANNELS
from suspension_ros.core.plant.full_car_params import CORNERS

__all__ = [
    'BODY_CHANNEL_FIELDS',
    'BodyStateStream',
    'VehicleTopics',
    'bag_topics',
    'body_channel_sources',
    'find_vehicle',
]

#: Body channel -> field of ``body/state`` it is read from (to name a bad sample).
BODY_CHANNEL_FIELDS: dict[str, str] = {
    'time_s': 'header.stamp',
    'heave_m': 'position[heave]',
    'heave_rate_m_s': 'velocity[heave]',
    'heave_acceleration_m_s2': 'effort[heave]',
    'pitch_rad': 'position[pitch]',
    'pitch_rate_rad_s': 'velocity[pitch]',
    'pitch_acceleration_rad_s2': 'effort[pitch]',
    'roll_rad': 'position[roll]',
    'roll_rate_rad_s': 'velocity[roll]',
    'roll_acceleration_rad_s2': 'effort[roll]',
}


def body_channel_sources(topic: str) -> dict[str, str]:
    """Body channel -> ``'<topic> <field>'`` it came from."""
    return {channel: f'{topic} {fld}' for channel, fld in BODY_CHANNEL_FIELDS.items()}


@dataclass(frozen=True)
class VehicleTopics:
    """Where a vehicle's topics are in a bag.

    Attributes
    ----------
    namespace : str
        The vehicle's namespace, ``''`` for the root.
    body_state : str
        The ``body/state`` topic (``'/body/state'``).
    corners : dict of str to str
        Each corner whose ``plant/state`` is in the bag -> its namespace (``'/front_left'``), in
        the order FL FR RL RR.
    body_imu : str or None
        The ``body/imu`` topic when the bag has it (not read by the analysis: ``body/state``
        carries what it needs).
    message_counts : dict of str to int
        Topic -> messages in the bag (from its metadata), when known.
    """

    namespace: str
    body_state: str
    corners: dict[str, str] = field(default_factory=dict)
    body_imu: str | None = None
    message_counts: dict[str, int] = field(default_factory=dict)


def bag_topics(path: str | Path) -> dict[str, tuple[str | None, int]]:
    """Topic name -> (message type, message count) of a bag (opened and closed again).

    Raises
    ------
    BagError
        The bag cannot be opened (:func:`~suspension_ros.bags.opening.open_bag`).
    """
    reader = open_bag(Path(path))
    try:
        return {name: (info.msgtype, int(info.msgcount)) for name, info in reader.topics.items()}
    finally:
        reader.close()


def _vehicle_namespaces(available: Mapping[str, str | None]) -> list[str]:
    """Namespaces (``''`` root) with a JointState ``body/state`` topic."""
    suffix = '/' + names.BODY_STATE.name
    return sorted(
        topic[: -len(suffix)]
        for topic, msgtype in available.items()
        if topic.endswith(suffix) and msgtype == names.BODY_STATE.msgtype
    )


def find_vehicle(
    available: Mapping[str, str | None], namespace: str | None = None, *, path: str | Path = ''
) -> VehicleTopics | None:
    """The vehicle in a bag's topics, or None when it holds none (a quarter-car bag).

    Parameters
    ----------
    available : mapping of str to str
        The bag's topic names -> message types.
    namespace : str, optional
        The vehicle's namespace; a namespace without ``body/state`` (a corner's, say) gives None,
        so that corner is read as a quarter car. By default the vehicle is found by suffix.
    path : str or Path
        The bag, to name it in an error.

    Raises
    ------
    BagError
        Several vehicles in the bag and no namespace given.
    """
    found = _vehicle_namespaces(available)
    if namespace is not None:
        ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
        if ns not in found:
            return None
    elif len(found) > 1:
        listed = ', '.join(n or '/' for n in found)
        raise BagError(
            f'{path}: the bag holds several vehicles (body/state in {listed}); pick one with '
            f'--namespace {found[-1].strip("/") or "/"}'
        )
    elif not found:
        return None
    else:
        ns = found[0]
    corners = {
        corner: corner_namespace(corner, ns)
        for corner in CORNERS
        if absolute_topic_name(names.PLANT_STATE.name, corner_namespace(corner, ns)) in available
    }
    imu = absolute_topic_name(names.VEHICLE_BODY_IMU.name, ns)
    return VehicleTopics(
        namespace=ns,
        body_state=absolute_topic_name(names.BODY_STATE.name, ns),
        corners=corners,
        body_imu=imu if available.get(imu) == names.VEHICLE_BODY_IMU.msgtype else None,
    )


def _body_values(message: Any) -> tuple[float, ...]:
    body = contract.body_state_from_fields(
        contract.joint_state_fields(
            message.name, message.position, message.velocity, message.effort
        )
    )
    return tuple(getattr(body, name) for name in BODY_CHANNELS)


def _body_plan(layout: fl.FixedLayout, probe: Any) -> fl.Columns | None:
    """Where the body channels sit in ``layout``; None: an entry is missing (one by one, then)."""
    try:
        return fl.Columns.of(layout, _body_values(probe))
    except (KeyError, IndexError):
        return None


class BodyStateStream:
    """A vehicle bag's ``body/state`` opened for streaming; a context manager.

    Parameters
    ----------
    path : str or Path
        The bag.
    topic : str
        The body state topic (:attr:`VehicleTopics.body_state`).

    Attributes
    ----------
    message_count : int
        Messages on the topic (from the bag's metadata).
    padded_messages : int
        Messages read only with the tolerant CDR path so far.

    Raises
    ------
    BagError
        The bag cannot be opened, or the topic is missing or not a JointState.
    """

    def __init__(self, path: str | Path, topic: str) -> None:
        self.path = Path(path)
        self.topic = topic
        self._reader = open_bag(self.path)
        try:
            msgtype = {n: i.msgtype for n, i in self._reader.topics.items()}.get(topic)
            if msgtype != names.BODY_STATE.msgtype:
                raise BagError(
                    f'{self.path}: topic {topic} ({"missing" if msgtype is None else msgtype}): '
                    f'the body state must be a {names.BODY_STATE.msgtype}'
                )
        except BaseException:
            self._reader.close()
            raise
        self._connections = [c for c in self._reader.connections if c.topic == topic]
        self.message_count = int(sum(c.msgcount for c in self._connections))
        self.padded_messages = 0

    def __enter__(self) -> BodyStateStream:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the bag (idempotent)."""
        self._reader.close()

    def _decode(
        self, deserialize: Any, connection: Any, logtime_ns: int, rawdata: Any
    ) -> tuple[int, tuple[float, ...]]:
        """(header stamp ns, values of BODY_CHANNELS) of one message, decoded by itself."""
        try:
            message, padded = deserialize(rawdata, connection.msgtype)
        except Exception as exc:  # noqa: BLE001 - as the quarter-car reader's decode_message
            detail = ' '.join(str(exc).split()) or type(exc).__name__
            raise BagError(
                f'{self.path}: topic {self.topic}: message logged at {logtime_ns} ns cannot '
                f'be decoded as {connection.msgtype} (damaged or of another type): {detail}'
            ) from None
        self.padded_messages += padded
        stamp_ns = units.stamp_ns(message.header.stamp.sec, message.header.stamp.nanosec)
        try:
            values = _body_values(message)
        except (KeyError, IndexError) as exc:
            detail = exc.args[0] if isinstance(exc, KeyError) else 'arrays shorter than names'
            raise BagError(
                f'{self.path}: topic {self.topic}: message stamped {stamp_ns} ns does not '
                f'follow the contract of {names.BODY_STATE.name} (entries '
                f'{", ".join(contract.BODY_STATE_ENTRIES)}): {detail}'
            ) from None
        return stamp_ns, values

    def messages(self) -> Iterator[tuple[int, tuple[float, ...]]]:
        """Yield ``(header stamp ns, values of BODY_CHANNELS)`` per message, in log order.

        Raises
        ------
        BagError
            A message that cannot be decoded, or lacks an entry of the contract.
        """
        deserialize = functools.partial(deserialize_cdr_tolerant, self._reader.typestore)
        for connection, logtime_ns, rawdata in raw_messages(
            self.path, self._reader, self._connections
        ):
            yield self._decode(deserialize, connection, logtime_ns, rawdata)

    def blocks(self, *, chunked: bool = True) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """The messages of :meth:`messages` a block at a time: stamps (n,), values (n, 9).

        Fixed-layout messages are read in bulk (:mod:`~suspension_ros.bags.fixed_layout`, where
        the body's entries sit learnt from ``body_state_from_fields`` itself), the rest one by
        one as :meth:`messages` reads them, with its errors.
        """
        deserialize = functools.partial(deserialize_cdr_tolerant, self._reader.typestore)
        caches = [fl.LayoutCache(c.msgtype, _body_plan) for c in self._connections]
        for raw in raw_blocks(self.path, self._reader, self._connections, chunked=chunked):
            stamps = np.zeros(len(raw), dtype=np.int64)
            values = np.empty((len(raw), len(BODY_CHANNELS)))
            rest = []
            for k in np.unique(raw.connection).tolist():
                where = np.flatnonzero(raw.connection == k)
                found, left = caches[k].split(raw.buf, raw.start[where], raw.size[where])
                for columns, hit in found:
                    starts = raw.start[where[hit]]
                    stamps[where[hit]] = fl.stamps(raw.buf, starts)
                    values[where[hit]] = columns.read(raw.buf, starts)
                rest.append(where[left])
            for i in np.sort(np.concatenate(rest)).tolist():
                connection = self._connections[int(raw.connection[i])]
                stamps[i], values[i] = self._decode(
                    deserialize, connection, int(raw.log_ns[i]), raw.data(i)
                )
            yield stamps, values
