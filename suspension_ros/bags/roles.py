"""The loop's roles in a run bag and how one message of each is decoded (rosbags, no rclpy).

A role is what a topic carries for the analysis (``road``, ``plant_state``, ``body_imu``,
``command``, ``actuator_state``, :data:`ROLES`); each has an extractor that reads its record
channels (:data:`ROLE_CHANNELS`) from a deserialised message through the contract's field
functions. :func:`decode_message` is the per-message decoder every reader falls back to; the bulk
decoder (:mod:`suspension_ros.bags.role_blocks`) learns from the same extractors where their
values sit in a fixed-layout message.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from rosbags.serde import SerdeError
from rosbags.typesys.store import Typestore

from suspension_ros import contract
from suspension_ros.bags.errors import BagError
from suspension_ros.core import names, units

#: Role -> contract topic. ``topics=`` overrides are keyed by role or by the default relative name.
ROLES: dict[str, names.Topic] = {
    'road': names.ROAD_PROFILE,
    'plant_state': names.PLANT_STATE,
    'body_imu': names.BODY_IMU,
    'command': names.CONTROLLER_COMMAND,
    'actuator_state': names.ACTUATOR_STATE,
}

#: Record channels each role fills, in the order its extractor returns them.
ROLE_CHANNELS: dict[str, tuple[str, ...]] = {
    'road': ('road_height_m', 'road_rate_m_s'),
    'plant_state': (
        'sprung_position_m',
        'sprung_velocity_m_s',
        'unsprung_position_m',
        'unsprung_velocity_m_s',
        'suspension_force_n',
        'tire_force_n',
    ),
    'body_imu': ('imu_specific_force_z',),
    'command': ('command_n',),
    'actuator_state': ('actuator_force_n', 'actuator_demand_n'),
}

#: Record channel -> (role, field of the role's message) it is read from, to name a bad sample.
CHANNEL_FIELDS: dict[str, tuple[str, str]] = {
    'time_s': ('plant_state', 'header.stamp'),
    'road_height_m': ('road', 'position[road]'),
    'road_rate_m_s': ('road', 'velocity[road]'),
    'sprung_position_m': ('plant_state', 'position[sprung]'),
    'sprung_velocity_m_s': ('plant_state', 'velocity[sprung]'),
    'unsprung_position_m': ('plant_state', 'position[unsprung]'),
    'unsprung_velocity_m_s': ('plant_state', 'velocity[unsprung]'),
    'suspension_force_n': ('plant_state', 'effort[sprung]'),
    'tire_force_n': ('plant_state', 'effort[unsprung]'),
    'body_acceleration_m_s2': ('body_imu', 'linear_acceleration.z'),
    'command_n': ('command', 'effort[actuator]'),
    'actuator_force_n': ('actuator_state', 'position[force]'),
    'actuator_demand_n': ('actuator_state', 'position[demand]'),
}


def channel_sources(topics: Mapping[str, str]) -> dict[str, str]:
    """Record channel -> ``'<topic> <field>'`` it came from, for messages about its samples.

    ``topics`` maps roles to the bag's topic names (``RunBagStream.topics``, or the record's
    ``extra['topic.<role>']``); a role it lacks is named by its default topic.
    """
    return {
        channel: f'{topics.get(role, "/" + ROLES[role].name)} {fld}'
        for channel, (role, fld) in CHANNEL_FIELDS.items()
    }


# Largest trailing excess a tolerant read accepts, bytes: rclpy aligns an empty trailing float64[]
# to 8 (4 bytes after its length), and CDR pads a message to 4; anything longer is not padding.
_MAX_PADDING_BYTES = 7


def deserialize_cdr_tolerant(
    store: Typestore, rawdata: bytes | memoryview, msgtype: str
) -> tuple[object, bool]:
    """Deserialise a CDR message, accepting the trailing padding rclpy adds.

    rclpy (Fast CDR) aligns the elements of an empty trailing ``float64[]`` (a JointState with
    ``effort=[]``) to 8 bytes, so the buffer carries 4 bytes after the last sequence length that
    rosbags counts as a "CDR message size mismatch". Such a message is read again with the
    type's generated deserialiser, which returns where it stopped, and accepted if what is left
    is shorter than one alignment unit. The padding bytes are not checked: rclpy leaves them
    uninitialised.

    Parameters
    ----------
    store : Typestore
        Typestore that knows ``msgtype``.
    rawdata : bytes or memoryview
        Serialised message, 4-byte encapsulation header included.
    msgtype : str
        ROS 2 type name.

    Returns
    -------
    (message, padded) : tuple of object and bool
        ``padded`` is True when the message was accepted only by the tolerant path.

    Raises
    ------
    rosbags.serde.SerdeError
        The message is not a valid ``msgtype`` even with padding allowed.
    """
    try:
        return store.deserialize_cdr(rawdata, msgtype), False
    except SerdeError as exc:
        if 'size mismatch' not in str(exc):
            raise
        msgdef = store.get_msgdef(msgtype)
        little_endian = bool(rawdata[1])
        func = msgdef.deserialize_cdr_le if little_endian else msgdef.deserialize_cdr_be
        message, pos = func(memoryview(rawdata)[4:], 0, msgdef.cls, store)
        excess = len(rawdata) - 4 - pos
        if excess > _MAX_PADDING_BYTES:
            raise SerdeError(
                f'CDR message size mismatch for {msgtype!r}: {excess} bytes after the message, '
                f'more than alignment padding ({_MAX_PADDING_BYTES}); is the message type right?'
            ) from exc
        return message, True


# -- per-role decoding (all field mapping goes through the contract) -----------------------------


def joint_state_fields_of(msg: Any) -> contract.JointStateFields:
    """The contract's fields of a JointState message (rosbags' or a probe's)."""
    return contract.joint_state_fields(msg.name, msg.position, msg.velocity, msg.effort)


def _road(msg: Any) -> tuple[float, ...]:
    sample = contract.road_from_fields(joint_state_fields_of(msg))
    return (sample.height_m, sample.rate_m_s)


def _plant_state(msg: Any) -> tuple[float, ...]:
    state, suspension_force_n, tire_force_n = contract.plant_state_from_fields(
        joint_state_fields_of(msg)
    )
    return (
        state.sprung_position_m,
        state.sprung_velocity_m_s,
        state.unsprung_position_m,
        state.unsprung_velocity_m_s,
        suspension_force_n,
        tire_force_n,
    )


def _body_imu(msg: Any) -> tuple[float, ...]:
    return (float(msg.linear_acceleration.z),)


def _command(msg: Any) -> tuple[float, ...]:
    return (contract.command_from_fields(joint_state_fields_of(msg)),)


def _actuator_state(msg: Any) -> tuple[float, ...]:
    output = contract.actuator_from_fields(joint_state_fields_of(msg))
    return (output.force_n, output.demand_n)


EXTRACTORS: dict[str, Callable[[Any], tuple[float, ...]]] = {
    'road': _road,
    'plant_state': _plant_state,
    'body_imu': _body_imu,
    'command': _command,
    'actuator_state': _actuator_state,
}


#: Actuator channels the streaming path carries after ``actuator_state``'s own (air, then oil).
STREAMED_FLOW_CHANNELS = ('mass_flow_kg_s', 'supply_flow_m3_s')


def decode_message(
    path: Path,
    deserialize: Callable[[Any, str], tuple[Any, bool]],
    connection: Any,
    logtime_ns: int,
    rawdata: Any,
    role: str,
) -> tuple[Any, bool, int, tuple[float, ...]]:
    """(message, whether it was padded, header stamp in ns, the role's channel values).

    Raises
    ------
    BagError
        The message cannot be decoded, or does not follow the contract of its role.
    """
    try:
        message, was_padded = deserialize(rawdata, connection.msgtype)
    except Exception as exc:  # noqa: BLE001 - SerdeError, or struct/Unicode/Memory errors on damaged bytes
        detail = ' '.join(str(exc).split()) or type(exc).__name__
        raise BagError(
            f'{path}: topic {connection.topic}: message logged at {logtime_ns} ns cannot be '
            f'decoded as {connection.msgtype} (damaged or of another type): {detail}'
        ) from None
    stamp_ns = units.stamp_ns(message.header.stamp.sec, message.header.stamp.nanosec)
    try:
        values = EXTRACTORS[role](message)
    except (KeyError, IndexError) as exc:
        # KeyError: an entry name is missing; IndexError: arrays shorter than the names.
        detail = exc.args[0] if isinstance(exc, KeyError) else 'arrays shorter than the name list'
        raise BagError(
            f'{path}: topic {connection.topic}: message stamped {stamp_ns} ns does not follow the '
            f'contract of {ROLES[role].name}: {detail}'
        ) from None
    return message, was_padded, stamp_ns, values


def actuator_named(message: Any) -> dict[str, float]:
    """An ``actuator/state`` message's own channels (every entry after force and demand).

    A name given twice keeps its last value (a dict of the contract's channel pairs).
    """
    return dict(contract.actuator_from_fields(joint_state_fields_of(message)).channels)
