"""Reading a run back from a rosbag2 bag (ours or ``ros2 bag record``'s), with rosbags, no rclpy.

The reader finds the loop topics of :mod:`suspension_ros.contract` (in a namespace if the bag was
recorded per corner), decodes each message through the contract's field functions, and joins the
topics into rows. By default the messages are read a block at a time and those of a fixed layout
decoded in bulk (:mod:`~suspension_ros.bags.raw_blocks`, :mod:`~suspension_ros.bags.role_blocks`,
:mod:`~suspension_ros.bags.block_join`: the same values, rows and counts); ``bulk=False`` decodes
and joins every message by itself, the reference those are tested against.

A lock-step bag (every message of step k carries t_k exactly) is joined on the stamps: row k holds
what every topic published for the step stamped t_k; rows where a topic has no message are
dropped and counted. In a real-time bag each node stamps with its own clock and the stamps of one
step differ; it is joined on the plant-state timeline, every other topic's newest sample held
(zero-order hold, as the nodes themselves do); ``extra['join']`` says which join was used.
"""

from __future__ import annotations

import functools
from array import array
from collections import deque
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader

from suspension_ros import contract
from suspension_ros.bags.errors import BagError
from suspension_ros.bags.opening import open_bag
from suspension_ros.bags.raw_blocks import raw_blocks
from suspension_ros.bags.raw_blocks import raw_messages as _messages
from suspension_ros.bags.role_blocks import ROLE_ORDER, RoleBlock, RoleBlockDecoder
from suspension_ros.bags.roles import (
    CHANNEL_FIELDS,
    ROLE_CHANNELS,
    ROLES,
    STREAMED_FLOW_CHANNELS,
    actuator_named,
    channel_sources,
    decode_message,
    deserialize_cdr_tolerant,
)
from suspension_ros.bags.writer import (
    CUSTOM_GRAVITY,
    CUSTOM_SCENARIO_YAML,
    CUSTOM_SOURCE,
    CUSTOM_STATIC_TIRE_LOAD,
    absolute_topic_name,
    namespaced_custom_key,
)
from suspension_ros.cdr import CdrError, decode_stamp
from suspension_ros.core.plant.params import STANDARD_GRAVITY_M_S2
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.units import NS_PER_S

__all__ = [
    'CHANNEL_FIELDS',
    'EXACT_JOIN_MIN_FRACTION',
    'JOIN_PROBE_MESSAGES',
    'ROLES',
    'ROLE_CHANNELS',
    'STREAMED_FLOW_CHANNELS',
    'RunBagStream',
    'StreamJoiner',
    'channel_sources',
    'deserialize_cdr_tolerant',
    'probe_join',
    'read_run_bag',
    'read_run_bag_stamps',
]


class _Columns:
    """Growing columns of one role: stamps (int64 ns) and one float64 array per channel."""

    def __init__(self, channels: tuple[str, ...]) -> None:
        self.stamps = array('q')
        self.values = tuple(array('d') for _ in channels)
        #: The actuator's own named channels (``mass_flow_kg_s`` ...), NaN where one is missing.
        self.named: dict[str, array] = {}

    def append_named(self, named: Mapping[str, float]) -> None:
        """Model channels of the message just appended (call right after :meth:`append`)."""
        row = len(self.stamps) - 1
        for name, value in named.items():
            column = self.named.get(name)
            if column is None:
                column = self.named[name] = array('d', [float('nan')] * row)
            column.append(value)
        for name, column in self.named.items():
            if len(column) < row + 1:
                column.append(float('nan'))

    def append(self, stamp_ns: int, values: tuple[float, ...]) -> None:
        self.stamps.append(stamp_ns)
        for column, value in zip(self.values, values):
            column.append(value)

    def extend(self, stamps: np.ndarray, values: np.ndarray) -> None:
        """Many messages at once: stamps (n,) int64 ns and values (n, channels)."""
        self.stamps.frombytes(np.ascontiguousarray(stamps, dtype=np.int64).tobytes())
        for column, value in zip(self.values, values.T):
            column.frombytes(np.ascontiguousarray(value, dtype=np.float64).tobytes())

    def extend_named(self, named: Mapping[str, np.ndarray], count: int) -> None:
        """Model channels of the ``count`` messages just extended (NaN where one lacks a name)."""
        before = len(self.stamps) - count
        for name, values in named.items():
            column = self.named.get(name)
            if column is None:
                column = self.named[name] = array('d', [float('nan')] * before)
            column.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
        for name, column in self.named.items():
            if len(column) < before + count:
                column.extend([float('nan')] * (before + count - len(column)))


# -- topic resolution ----------------------------------------------------------------------------


def _normalise_overrides(path: Path, topics: Mapping[str, str] | None) -> dict[str, str]:
    """Role -> topic; keyed by role (``'plant_state'``) or default name (``'plant/state'``)."""
    by_name = {topic.name: role for role, topic in ROLES.items()}
    out: dict[str, str] = {}
    for key, name in (topics or {}).items():
        role = key if key in ROLES else by_name.get(key)
        if role is None:
            raise BagError(
                f'{path}: unknown topic role {key!r} in the topic overrides; roles: '
                + ', '.join(f'{r} (default {t.name})' for r, t in ROLES.items())
            )
        if not name:
            raise BagError(f'{path}: empty topic name given for role {role!r}')
        out[role] = name
    return out


def _namespace_of(topic: str, relative: str) -> str:
    """``'/front_left'`` for ``('/front_left/plant/state', 'plant/state')``; ``''`` at the root."""
    return topic[: -len(relative) - 1]


def _loop_namespaces(available: Mapping[str, str | None], wanted: Mapping[str, str]) -> set[str]:
    """Namespaces (``''`` for the root) holding any of the relative ``wanted`` topics."""
    return {
        _namespace_of(t, name)
        for name in wanted.values()
        if not name.startswith('/')
        for t in available
        if t == '/' + name or t.endswith('/' + name)
    }


def _resolve_topics(
    path: Path,
    available: Mapping[str, str | None],
    overrides: dict[str, str],
    namespace: str | None,
) -> tuple[dict[str, str], str]:
    """Role -> topic name in the bag, and the namespace used (``''`` for the root).

    ``available`` maps the bag's topic names to their message types.
    """
    wanted = {role: overrides.get(role, topic.name) for role, topic in ROLES.items()}
    # Which namespaces hold loop topics: a bag recorded per corner has several.
    candidates = sorted(c or '/' for c in _loop_namespaces(available, wanted))
    if namespace is not None:
        ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
    elif len(candidates) > 1:
        example = candidates[-1]
        raise BagError(
            f'{path}: the loop topics are in several namespaces ({", ".join(candidates)}); '
            f'pick one with namespace={example!r} (suspension-analyze --namespace {example})'
        )
    else:
        ns = candidates[0].rstrip('/') if candidates else ''

    resolved = {role: absolute_topic_name(name, ns) for role, name in wanted.items()}
    missing = [role for role, topic in resolved.items() if topic not in available]
    if missing:
        found = ', '.join(f'{t} ({available[t]})' for t in sorted(available)) or 'none'
        names = ', '.join(f'{resolved[r]} ({r}, {ROLES[r].msgtype})' for r in missing)
        hints = []
        if namespace is not None and candidates and (ns or '/') not in candidates:
            hints.append(f'the loop topics are in namespace {", ".join(candidates)}')
        role = missing[0]
        hints.append(
            f"name a topic with --topic {role}=TOPIC (read_run_bag: topics={{'{role}': TOPIC}})"
        )
        raise BagError(
            f'{path}: not in the bag: {names}; topics found: {found}; {"; ".join(hints)}'
        )
    for role, topic in resolved.items():
        expected = ROLES[role].msgtype
        if available[topic] != expected:
            raise BagError(
                f'{path}: topic {topic} ({role}) has type {available[topic]}, expected {expected}'
            )
    return resolved, ns


# -- metadata ------------------------------------------------------------------------------------


def _custom_data(reader: AnyReader) -> dict[str, str]:
    """custom_data of the bag's metadata.yaml (empty for a bare storage file or a ROS 1 bag)."""
    out: dict[str, str] = {}
    for sub in reader.readers:
        metadata = getattr(getattr(sub, 'storage', None), 'metadata', None)
        custom = getattr(metadata, 'custom', None)
        if isinstance(custom, Mapping):
            out.update({str(k): str(v) for k, v in custom.items()})
    return out


def _float_custom(path: Path, custom: Mapping[str, str], key: str) -> float | None:
    if key not in custom:
        return None
    try:
        return float(custom[key])
    except ValueError:
        raise BagError(f'{path}: custom_data {key} = {custom[key]!r} is not a number') from None


def _static_tire_load(path: Path, custom: Mapping[str, str], namespace: str) -> float | None:
    """Static tire load W of the corner in ``namespace``, N: its own key, else the bag's; or None.

    A vehicle bag holds one per corner (:func:`~suspension_ros.bags.writer.namespaced_custom_key`).
    """
    own = namespaced_custom_key(CUSTOM_STATIC_TIRE_LOAD, namespace)
    return _float_custom(path, custom, own if own in custom else CUSTOM_STATIC_TIRE_LOAD)


# -- the reader ----------------------------------------------------------------------------------

#: ``progress(messages_read, messages_in_bag)``: how far a reader has got.
Progress = Callable[[int, int], None]
#: Messages between two progress calls of a per-message reader.
PROGRESS_EVERY = 8192


def read_run_bag(
    path: str | Path,
    *,
    topics: Mapping[str, str] | None = None,
    gravity_m_s2: float | None = None,
    namespace: str | None = None,
    bulk: bool = True,
    progress: Progress | None = None,
) -> RunRecord:
    """Read a run from a rosbag2 bag (directory, or a bare ``.mcap``/``.db3`` file).

    Parameters
    ----------
    path : str or Path
        The bag. A recording that crashed before writing metadata.yaml can often still be read
        by giving its ``.mcap`` file.
    topics : mapping of str to str, optional
        Topic name overrides, keyed by role (``road``, ``plant_state``, ``body_imu``,
        ``command``, ``actuator_state``) or by the default relative name (``'plant/state'``).
        Absolute names are used as given, relative ones in the namespace.
    gravity_m_s2 : float, optional
        Gravity, m/s^2, used to turn the IMU reading into body acceleration when the bag does not
        record it (``custom_data``); standard gravity 9.80665 otherwise.
    namespace : str, optional
        Namespace of the corner to read (``'front_left'``; ``'/'`` for the root). By default the
        topics are found by suffix, which needs the bag to hold one namespace.
    bulk : bool
        Decode the messages of a fixed layout in bulk (:mod:`~suspension_ros.bags.role_blocks`,
        the same values); False: every message by itself (the reference the bulk decoder is
        tested against).
    progress : callable, optional
        Called as ``progress(messages_read, messages_in_bag)`` now and then while reading.

    Returns
    -------
    RunRecord
        Lock-step bag: one row per stamp that every topic carries, in stamp order; real-time bag:
        one row per plant state, the other topics' newest samples held. ``time_s`` = stamp / 1e9.
        ``label`` is the bag path; ``extra`` holds ``dropped_rows`` (stamps some topic lacks),
        ``namespace``, the topic of each role (``topic.<role>``), ``gravity_source`` and, if
        any, ``duplicate_stamps``, ``padded_messages``, ``source`` and ``scenario_yaml``.

    Raises
    ------
    BagError
        Missing or unreadable bag, a topic missing or of the wrong type, several namespaces and
        none chosen, a message that cannot be decoded, or no stamp shared by all topics.
    """
    return read_run_bag_stamps(
        path,
        topics=topics,
        gravity_m_s2=gravity_m_s2,
        namespace=namespace,
        bulk=bulk,
        progress=progress,
    )[0]


def read_run_bag_stamps(
    path: str | Path,
    *,
    topics: Mapping[str, str] | None = None,
    gravity_m_s2: float | None = None,
    namespace: str | None = None,
    bulk: bool = True,
    progress: Progress | None = None,
) -> tuple[RunRecord, dict[str, np.ndarray]]:
    """:func:`read_run_bag`, and each role's header stamps (int64 ns) in log order.

    The stamps are those of every message read, duplicates and disorder included: what the
    loss accounting counts (:class:`~suspension_ros.bags.loss.LossCounter`).
    """
    path = Path(path)
    overrides = _normalise_overrides(path, topics)
    reader = open_bag(path)
    try:
        return _read(path, reader, overrides, gravity_m_s2, namespace, bulk, progress)
    finally:
        reader.close()


def _read_per_message(
    path: Path,
    reader: AnyReader,
    connections: list[Any],
    role_of: Mapping[str, str],
    columns: dict[str, _Columns],
    progress: Progress | None,
    total: int,
) -> int:
    """Fill ``columns`` decoding every message by itself; the number of padded messages."""
    deserialize = functools.partial(deserialize_cdr_tolerant, reader.typestore)
    padded = 0
    for i, (connection, logtime_ns, rawdata) in enumerate(_messages(path, reader, connections)):
        role = role_of[connection.topic]
        message, was_padded, stamp_ns, values = decode_message(
            path, deserialize, connection, logtime_ns, rawdata, role
        )
        padded += was_padded
        columns[role].append(stamp_ns, values)
        if role == 'actuator_state':
            channels = actuator_named(message)
            if channels:
                columns[role].append_named(channels)
        if progress is not None and i % PROGRESS_EVERY == PROGRESS_EVERY - 1:
            progress(i + 1, total)
    if progress is not None:
        progress(total, total)
    return padded


def _read(
    path: Path,
    reader: AnyReader,
    overrides: dict[str, str],
    gravity_m_s2: float | None,
    namespace: str | None,
    bulk: bool,
    progress: Progress | None,
) -> tuple[RunRecord, dict[str, np.ndarray]]:
    available = {name: info.msgtype for name, info in reader.topics.items()}
    resolved, ns = _resolve_topics(path, available, overrides, namespace)
    role_of = {topic: role for role, topic in resolved.items()}
    connections = [c for c in reader.connections if c.topic in role_of]

    custom = _custom_data(reader)
    bag_gravity = _float_custom(path, custom, CUSTOM_GRAVITY)
    if bag_gravity is not None:
        gravity, gravity_source = bag_gravity, 'bag'
    elif gravity_m_s2 is not None:
        gravity, gravity_source = float(gravity_m_s2), 'argument'
    else:
        gravity, gravity_source = STANDARD_GRAVITY_M_S2, 'standard'

    columns = {role: _Columns(ROLE_CHANNELS[role]) for role in ROLES}
    total = int(sum(c.msgcount for c in connections))
    if bulk:
        # Deserialise with the bag's own definitions (AnyReader builds them from the bag, or from
        # our typestore for a bag that embeds none) where a message is decoded one by one.
        decoder = RoleBlockDecoder(path, reader.typestore, connections, role_of)
        for raw in raw_blocks(path, reader, connections):
            block = decoder.decode(raw)
            for role in ROLES:
                columns[role].extend(block.stamps_of(role), block.values[role])
            columns['actuator_state'].extend_named(
                block.named, block.values['actuator_state'].shape[0]
            )
            if progress is not None:
                progress(raw.first_index + len(raw), total)
        padded = decoder.padded_messages
    else:
        padded = _read_per_message(path, reader, connections, role_of, columns, progress, total)

    record, dropped, duplicates = _join(path, columns, resolved)
    # The contract defines the reading as a + g; remove the offset it adds for zero acceleration
    # so the gravity convention stays in one place.
    imu = record.body_acceleration_m_s2
    record.body_acceleration_m_s2 = contract.body_acceleration_from_imu_z(imu, gravity)
    record.static_tire_load_n = _static_tire_load(path, custom, ns)
    record.label = str(path)
    record.extra['dropped_rows'] = str(dropped)
    record.extra['namespace'] = ns or '/'
    record.extra['gravity_m_s2'] = repr(gravity)
    record.extra['gravity_source'] = gravity_source
    record.extra.update({f'topic.{role}': topic for role, topic in resolved.items()})
    if duplicates:
        record.extra['duplicate_stamps'] = str(duplicates)
    if padded:
        record.extra['padded_messages'] = str(padded)
    if CUSTOM_SOURCE in custom:
        record.extra['source'] = custom[CUSTOM_SOURCE]
    if CUSTOM_SCENARIO_YAML in custom:
        record.extra['scenario_yaml'] = custom[CUSTOM_SCENARIO_YAML]
    stamps = {role: np.frombuffer(columns[role].stamps, dtype=np.int64) for role in ROLES}
    return record, stamps


#: An exact join on stamps is used when it keeps at least this fraction of the plant states.
EXACT_JOIN_MIN_FRACTION = 0.9


def _join(
    path: Path, columns: dict[str, _Columns], resolved: dict[str, str]
) -> tuple[RunRecord, int, int]:
    """Join the roles into rows: (record, rows dropped, duplicate stamps ignored).

    Lock-step bags (every topic stamped t_k) are joined exactly on stamps; real-time bags (node
    clocks) on the plant-state timeline, each topic's newest sample held (``extra['join']`` says
    which).

    A stamp that a topic carries twice (a republished message) keeps its first message.
    """
    unique: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    duplicates = 0
    for role, col in columns.items():
        stamps = (
            np.frombuffer(col.stamps, dtype=np.int64) if len(col.stamps) else np.zeros(0, np.int64)
        )
        if stamps.size == 0:
            raise BagError(f'{path}: topic {resolved[role]} ({role}) has no messages')
        # np.unique sorts and, with return_index, gives the first occurrence of each stamp.
        u, first = np.unique(stamps, return_index=True)
        duplicates += stamps.size - u.size
        unique[role] = (u, first)
    common = functools.reduce(np.intersect1d, (u for u, _ in unique.values()))
    every = functools.reduce(np.union1d, (u for u, _ in unique.values()))
    plant_stamps = unique['plant_state'][0]
    if common.size >= EXACT_JOIN_MIN_FRACTION * plant_stamps.size:
        # Lock-step: every topic carries the stamp of its step.
        rows_of = {role: first[np.searchsorted(u, common)] for role, (u, first) in unique.items()}
        timeline, join = common, 'exact'
    else:
        # Real time: each node stamps with its own clock. Hold every topic's newest sample at each
        # plant state (zero-order hold, what the nodes themselves do); rows before every topic
        # has a sample are dropped.
        start = max(u[0] for u, _ in unique.values())
        timeline = plant_stamps[plant_stamps >= start]
        if timeline.size == 0:
            raise BagError(
                f'{path}: the loop topics ({", ".join(resolved.values())}) never overlap in time'
            )
        rows_of = {
            role: first[np.searchsorted(u, timeline, side='right') - 1]
            for role, (u, first) in unique.items()
        }
        join = 'hold'
    record = RunRecord.empty(int(timeline.size))
    record.time_s = timeline / NS_PER_S
    for role, rows in rows_of.items():
        for channel, values in zip(ROLE_CHANNELS[role], columns[role].values):
            target = 'body_acceleration_m_s2' if channel == 'imu_specific_force_z' else channel
            setattr(record, target, np.frombuffer(values, dtype=np.float64)[rows].copy())
    named = columns['actuator_state'].named
    rows = rows_of['actuator_state']
    record.actuator_channels = {
        name: np.frombuffer(values, dtype=np.float64)[rows].copy()
        for name, values in named.items()
    }
    record.extra['join'] = join
    return (
        record,
        int(every.size - timeline.size)
        if join == 'exact'
        else int(plant_stamps.size - timeline.size),
        int(duplicates),
    )


# -- streaming (bounded memory) ------------------------------------------------------------------


class RunBagStream:
    """A run bag opened for streaming: messages by role, in the bag's log order, one at a time.

    Resolves topics, namespace, gravity and the static load exactly as :func:`read_run_bag`, but
    builds no arrays, so a one-hour 1 kHz bag is read in bounded memory. Use as a context manager.

    Parameters
    ----------
    path, topics, gravity_m_s2, namespace
        As :func:`read_run_bag`.

    Attributes
    ----------
    topics : dict of str to str
        Role -> topic name in the bag.
    namespace : str
        Namespace used (``'/'`` for the root).
    gravity_m_s2 : float
        Gravity taken off the IMU reading, m/s^2; ``gravity_source`` says where it came from.
    static_tire_load_n : float or None
        Static tire load W from custom_data, N.
    message_count : int
        Messages on the loop topics (from the bag's metadata).
    padded_messages : int
        Messages read only with the tolerant CDR path so far.
    bulk_messages : int
        Messages of the last :meth:`blocks` pass decoded in bulk (at fixed offsets).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        topics: Mapping[str, str] | None = None,
        gravity_m_s2: float | None = None,
        namespace: str | None = None,
    ) -> None:
        self.path = Path(path)
        overrides = _normalise_overrides(self.path, topics)
        self._reader = open_bag(self.path)
        try:
            available = {name: info.msgtype for name, info in self._reader.topics.items()}
            self.topics, ns = _resolve_topics(self.path, available, overrides, namespace)
            self.namespace = ns or '/'
            self.custom = _custom_data(self._reader)
            bag_gravity = _float_custom(self.path, self.custom, CUSTOM_GRAVITY)
            if bag_gravity is not None:
                self.gravity_m_s2, self.gravity_source = bag_gravity, 'bag'
            elif gravity_m_s2 is not None:
                self.gravity_m_s2, self.gravity_source = float(gravity_m_s2), 'argument'
            else:
                self.gravity_m_s2, self.gravity_source = STANDARD_GRAVITY_M_S2, 'standard'
            self.static_tire_load_n = _static_tire_load(self.path, self.custom, ns)
        except BaseException:
            self._reader.close()
            raise
        self._role_of = {topic: role for role, topic in self.topics.items()}
        self._connections = [c for c in self._reader.connections if c.topic in self._role_of]
        self.message_count = int(sum(c.msgcount for c in self._connections))
        self.padded_messages = 0
        self.bulk_messages = 0

    def __enter__(self) -> RunBagStream:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the bag (idempotent)."""
        self._reader.close()

    def messages(self) -> Iterator[tuple[str, int, tuple[float, ...]]]:
        """Yield ``(role, header stamp in ns, channel values)`` per message, in log order.

        The values are those of ``ROLE_CHANNELS[role]``; the IMU value is the raw reading (body
        acceleration plus gravity), as in the bag. Each call starts from the bag's beginning.

        Raises
        ------
        BagError
            A message that cannot be decoded or does not follow the contract.
        """
        deserialize = functools.partial(deserialize_cdr_tolerant, self._reader.typestore)
        for connection, logtime_ns, rawdata in _messages(
            self.path, self._reader, self._connections
        ):
            role = self._role_of[connection.topic]
            message, was_padded, stamp_ns, values = decode_message(
                self.path, deserialize, connection, logtime_ns, rawdata, role
            )
            self.padded_messages += was_padded
            if role == 'actuator_state':
                # The flow channels that give air or oil consumed (NaN where the model has none).
                named = actuator_named(message)
                values = values + tuple(
                    named.get(name, float('nan')) for name in STREAMED_FLOW_CHANNELS
                )
            yield role, stamp_ns, values

    def blocks(self, *, chunked: bool = True) -> Iterator[RoleBlock]:
        """The same messages as :meth:`messages`, decoded a block at a time.

        Fixed-layout messages are read in bulk (:class:`~suspension_ros.bags.role_blocks.
        RoleBlockDecoder`), the rest one by one; :attr:`RoleBlock.values` of ``actuator_state``
        holds force and demand, :attr:`RoleBlock.named` the actuator's own channels. Each call
        starts from the bag's beginning; ``chunked`` as for
        :func:`~suspension_ros.bags.raw_blocks.raw_blocks`.

        Raises
        ------
        BagError
            As :meth:`messages`, for the first such message in log order.
        """
        decoder = RoleBlockDecoder(
            self.path, self._reader.typestore, self._connections, self._role_of
        )
        base = self.padded_messages
        for raw in raw_blocks(self.path, self._reader, self._connections, chunked=chunked):
            block = decoder.decode(raw)
            self.padded_messages = base + decoder.padded_messages
            self.bulk_messages = decoder.bulk_messages
            yield block

    def stamps(self) -> Iterator[tuple[str, int]]:
        """Yield ``(role, header stamp in ns)`` per message, in log order, without deserialising.

        Every loop type (JointState, Imu) starts with a std_msgs/Header, whose stamp (int32 sec,
        uint32 nanosec) follows the 4-byte CDR encapsulation header; reading just those 8 bytes
        (:func:`suspension_ros.cdr.decode_stamp`) is several times faster than decoding the
        message (for loss accounting).

        Raises
        ------
        BagError
            A message too short for a stamp or not in plain CDR, or damage in the storage.
        """
        for connection, logtime_ns, rawdata in _messages(
            self.path, self._reader, self._connections
        ):
            try:
                stamp_ns = decode_stamp(rawdata)
            except CdrError as exc:
                raise BagError(
                    f'{self.path}: topic {connection.topic}: message logged at {logtime_ns} ns '
                    f'has no header stamp: {exc}'
                ) from None
            yield self._role_of[connection.topic], stamp_ns


#: Messages looked at before streaming to decide between the exact and the held join.
JOIN_PROBE_MESSAGES = 5000


def _first_stamps(stream: RunBagStream, count: int, bulk: bool) -> Iterator[tuple[str, int]]:
    """(role, header stamp ns) of the bag's first ``count`` messages, in log order."""
    if not bulk:
        for i, (role, stamp_ns, _) in enumerate(stream.messages()):
            if i >= count:
                return
            yield role, stamp_ns
        return
    # Count padded messages as the loop over messages() above does: the probe's, and the one
    # message it decodes before it stops (not the rest of the blocks).
    done, padded = 0, stream.padded_messages
    for block in stream.blocks():
        padded += int(np.count_nonzero(block.padded[: count + 1 - done]))
        stream.padded_messages = padded
        take = min(len(block), count - done)
        for r, stamp_ns in zip(block.role[:take].tolist(), block.stamps[:take].tolist()):
            yield ROLE_ORDER[r], stamp_ns
        done += len(block)
        if done > count:
            return


def probe_join(
    stream: RunBagStream, probe_messages: int = JOIN_PROBE_MESSAGES, *, bulk: bool = False
) -> tuple[str, int]:
    """Join mode (``'exact'`` or ``'hold'``) and sample period (ns) from the bag's first messages.

    Same rule as :func:`read_run_bag` on the whole bag: exact when the stamps shared by every
    topic cover at least ``EXACT_JOIN_MIN_FRACTION`` of the plant states; here judged on the
    plant states of the first ``probe_messages`` messages that every topic has had time to
    answer (the last 10 % of the probe is left out). The period (1 ns resolution) is the median
    step of the plant-state stamps in lock-step, their mean step in real time. ``bulk``: the
    messages are read in blocks (:meth:`RunBagStream.blocks`), the same stamps.
    """
    seen: dict[str, set[int]] = {role: set() for role in ROLES}
    plant: list[int] = []
    for role, stamp_ns in _first_stamps(stream, probe_messages, bulk):
        seen[role].add(stamp_ns)
        if role == 'plant_state':
            plant.append(stamp_ns)
    if len(plant) < 2:
        raise BagError(
            f'{stream.path}: topic {stream.topics["plant_state"]} has fewer than 2 messages'
        )
    plant_sorted = np.unique(np.asarray(plant, dtype=np.int64))
    judged = plant_sorted[: max(1, int(plant_sorted.size * 0.9))]
    shared = sum(all(s in seen[r] for r in ROLES) for s in judged)
    mode = 'exact' if shared >= EXACT_JOIN_MIN_FRACTION * judged.size else 'hold'
    if plant_sorted.size < 2:
        return mode, 0
    if mode == 'exact':
        # Lock-step: every step is dt exactly; the median ignores a lost step.
        period_ns = int(np.median(np.diff(plant_sorted)))
    else:
        # Real time: node clocks jitter; the mean step is the rate (the median of a skewed
        # jitter is not).
        period_ns = int(round((plant_sorted[-1] - plant_sorted[0]) / (plant_sorted.size - 1)))
    return mode, period_ns


class StreamJoiner:
    """Joins messages by role into rows on the fly, with bounded state.

    Feed ``(role, stamp_ns, values)`` in log order with :meth:`add`; completed rows come out of
    :meth:`add` and :meth:`finish` as lists of ``(stamp_ns, {role: values})`` in stamp order.

    - ``'exact'`` (lock-step): a row is the plant state stamped t_k and every other topic's
      message stamped t_k; a plant state is decided once every topic has shown a stamp >= t_k
      (or the bag ended); without all messages at t_k the row is dropped.
    - ``'hold'`` (real time): a row per plant state, every other topic's newest message stamped
      <= t_k held (zero-order hold); plant states before every topic has a sample are dropped.

    Within a topic, a message whose stamp is not above that topic's previous one (a duplicate or
    out-of-order message) is skipped: the first message of a stamp is kept, as in
    :func:`read_run_bag`; loss accounting reports them. If some topic stops while the plant goes
    on, at most ``max_pending`` plant states wait before they are decided with what is known.
    """

    def __init__(self, mode: str, max_pending: int = 10_000) -> None:
        if mode not in ('exact', 'hold'):
            raise ValueError(f"StreamJoiner: mode must be 'exact' or 'hold', got {mode!r}")
        self.mode = mode
        self.max_pending = max_pending
        self._others = [r for r in ROLES if r != 'plant_state']
        self._queues: dict[str, deque[tuple[int, tuple[float, ...]]]] = {r: deque() for r in ROLES}
        self._last: dict[str, int | None] = {r: None for r in ROLES}
        self._held: dict[str, tuple[int, tuple[float, ...]] | None] = {r: None for r in ROLES}
        self.rows = 0
        self.dropped_rows = 0
        self.skipped_messages = 0

    def add(
        self, role: str, stamp_ns: int, values: tuple[float, ...]
    ) -> list[tuple[int, dict[str, tuple[float, ...]]]]:
        last = self._last[role]
        if last is not None and stamp_ns <= last:
            self.skipped_messages += 1
            return []
        self._last[role] = stamp_ns
        self._queues[role].append((stamp_ns, values))
        return self._drain(final=False)

    def finish(self) -> list[tuple[int, dict[str, tuple[float, ...]]]]:
        """Decide every waiting plant state (the bag has ended)."""
        return self._drain(final=True)

    def _drain(self, final: bool) -> list[tuple[int, dict[str, tuple[float, ...]]]]:
        out: list[tuple[int, dict[str, tuple[float, ...]]]] = []
        plant = self._queues['plant_state']
        while plant:
            stamp, values = plant[0]
            force = final or len(plant) > self.max_pending
            if not force and any(
                self._last[r] is None or self._last[r] < stamp for r in self._others
            ):
                break  # some topic may still deliver a message stamped <= t_k
            plant.popleft()
            row: dict[str, tuple[float, ...]] | None = {'plant_state': values}
            for r in self._others:
                q = self._queues[r]
                if self.mode == 'exact':
                    while q and q[0][0] < stamp:
                        q.popleft()
                        self.dropped_rows += 1  # a stamp this topic has and the plant has not
                    if q and q[0][0] == stamp and row is not None:
                        row[r] = q.popleft()[1]
                    elif row is not None:
                        row = None
                else:
                    while q and q[0][0] <= stamp:
                        self._held[r] = q.popleft()
                    held = self._held[r]
                    if held is None:
                        row = None
                    elif row is not None:
                        row[r] = held[1]
            if row is None or len(row) != len(ROLES):
                self.dropped_rows += 1
                continue
            self.rows += 1
            out.append((stamp, row))
        return out
