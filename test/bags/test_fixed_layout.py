"""The bulk decoder reads every message type the readers know as the per-message decoders do.

Each message is built with rosbags (the serialiser of any ROS 2 publisher's bytes here) and
decoded three ways: rosbags, :mod:`suspension_ros.cdr` (where it has a decoder), and the fixed
layout learnt from one message and applied to many at once. Layouts that vary (frame ids of every
length, another name list, a foreign publisher's padding and byte order) are not matched, so the
per-message decoders handle them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from suspension_ros import cdr, contract
from suspension_ros.bags import fixed_layout as fl
from suspension_ros.bags.roles import EXTRACTORS, actuator_named
from suspension_ros.bags.typestore import typestore
from suspension_ros.bags.vehicle_reader import _body_values

STORE = typestore()
T = STORE.types
FRAMES = ['', 'a', 'ab', 'abc', 'abcd', 'base_link', 'imu_link_front_left', 'ü-frame']


def _header(stamp_ns: int, frame_id: str) -> object:
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=frame_id
    )


def _joint_state(stamp_ns: int, frame_id: str, names, position, velocity, effort) -> bytes:
    message = T[fl.JOINT_STATE](
        header=_header(stamp_ns, frame_id),
        name=list(names),
        position=np.asarray(position, dtype=float),
        velocity=np.asarray(velocity, dtype=float),
        effort=np.asarray(effort, dtype=float),
    )
    return bytes(STORE.serialize_cdr(message, fl.JOINT_STATE))


def _vector(x: float, y: float, z: float) -> object:
    return T['geometry_msgs/msg/Vector3'](x=x, y=y, z=z)


def _imu(stamp_ns: int, frame_id: str, k: float) -> bytes:
    message = T[fl.IMU](
        header=_header(stamp_ns, frame_id),
        orientation=T['geometry_msgs/msg/Quaternion'](x=k, y=2 * k, z=3 * k, w=1.0),
        orientation_covariance=np.arange(9.0) + k,
        angular_velocity=_vector(0.1 * k, 0.2 * k, 0.3 * k),
        angular_velocity_covariance=np.full(9, -1.0 if k < 2 else 0.5),
        linear_acceleration=_vector(-k, 0.5, 9.80665 + k),
        linear_acceleration_covariance=np.arange(9.0) * k,
    )
    return bytes(STORE.serialize_cdr(message, fl.IMU))


def _pressure(stamp_ns: int, frame_id: str, k: float) -> bytes:
    return cdr.encode_fluid_pressure(stamp_ns, frame_id, 1.0e5 + k, 0.5 * k)


def _odometry(stamp_ns: int, frame_id: str, k: float) -> bytes:
    point = T['geometry_msgs/msg/Point'](x=k, y=0.0, z=0.0)
    pose = T['geometry_msgs/msg/Pose'](
        position=point, orientation=T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)
    )
    twist = T['geometry_msgs/msg/Twist'](
        linear=_vector(10.0 + k, 0.0, 0.0), angular=_vector(0, 0, k)
    )
    message = T[fl.ODOMETRY](
        header=_header(stamp_ns, frame_id),
        child_frame_id='base_' + frame_id,
        pose=T['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=np.zeros(36)),
        twist=T['geometry_msgs/msg/TwistWithCovariance'](twist=twist, covariance=np.ones(36)),
    )
    return bytes(STORE.serialize_cdr(message, fl.ODOMETRY))


def _twist(stamp_ns: int, frame_id: str, k: float) -> bytes:
    twist = T['geometry_msgs/msg/Twist'](
        linear=_vector(5.0 + k, 1.0, 0.0), angular=_vector(0, 0, k)
    )
    message = T[fl.TWIST_STAMPED](header=_header(stamp_ns, frame_id), twist=twist)
    return bytes(STORE.serialize_cdr(message, fl.TWIST_STAMPED))


def _buffer(messages: list[bytes]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The messages one after the other in a padded buffer: (buf, start, size)."""
    sizes = np.asarray([len(m) for m in messages], dtype=np.int64)
    start = np.concatenate(([0], np.cumsum(sizes)[:-1])).astype(np.int64)
    buf = np.frombuffer(b''.join(messages) + bytes(8), dtype=np.uint8)
    return buf, start, sizes


def _bulk(msgtype: str, messages: list[bytes]) -> tuple[fl.FixedLayout, np.ndarray, np.ndarray]:
    """Learn the layout from the first message, check all match, read stamps and doubles."""
    layout = fl.learn_layout(msgtype, messages[0])
    assert layout is not None
    buf, start, size = _buffer(messages)
    assert np.all(size == layout.size)
    assert fl.matching(layout, buf, start).all()
    return layout, fl.stamps(buf, start), fl.doubles(buf, start, layout.double_at)


STAMPS = [0, 1, 999_999_999, 1_000_000_000, 1_234_567_891_011, -1_500_000_000, 7 * 10**17]


@pytest.mark.parametrize('frame_id', FRAMES)
def test_joint_state_in_bulk_equals_rosbags_and_cdr(frame_id: str) -> None:
    names = ('sprung', 'unsprung')
    messages = [
        _joint_state(s, frame_id, names, [k, -k], [0.5 * k, math.pi], [1e300 * k, -0.0])
        for k, s in enumerate(STAMPS)
    ]
    layout, stamps, values = _bulk(fl.JOINT_STATE, messages)
    assert layout.names == names and layout.frame_id == frame_id and layout.lengths == (2, 2, 2)
    for m, stamp, row in zip(messages, stamps, values):
        msg = STORE.deserialize_cdr(m, fl.JOINT_STATE)
        want = [*msg.position, *msg.velocity, *msg.effort]
        assert stamp == msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        assert row.tobytes() == np.asarray(want, dtype=float).tobytes()  # bit for bit, -0.0 too
        s, frame, got_names, p, v, e = cdr.decode_joint_state(m)
        assert (s, frame, got_names) == (stamp, frame_id, names)
        assert tuple(row) == p + v + e


def test_nan_and_infinities_are_read_bit_for_bit() -> None:
    values = [math.nan, math.inf, -math.inf, 5e-324]
    messages = [_joint_state(k, 'x', ('a', 'b', 'c', 'd'), values, values, values) for k in (1, 2)]
    _, _, got = _bulk(fl.JOINT_STATE, messages)
    assert got[0].tobytes() == np.asarray(values * 3).tobytes()


@pytest.mark.parametrize('frame_id', FRAMES)
@pytest.mark.parametrize(
    ('msgtype', 'build', 'count'),
    [(fl.IMU, _imu, 37), (fl.FLUID_PRESSURE, _pressure, 2), (fl.ODOMETRY, _odometry, 85)],
    ids=['imu', 'pressure', 'odometry'],
)
def test_fixed_block_types_in_bulk(msgtype: str, build, count: int, frame_id: str) -> None:
    messages = [build(s, frame_id, float(k)) for k, s in enumerate(STAMPS)]
    layout, stamps, values = _bulk(msgtype, messages)
    assert layout.double_at.size == count and layout.frame_id == frame_id
    for m, stamp, row, k in zip(messages, stamps, values, range(len(STAMPS))):
        if msgtype == fl.IMU:
            assert cdr.decode_imu(m) == (stamp, frame_id, tuple(row))
            msg = STORE.deserialize_cdr(m, msgtype)
            assert (
                row[27] == msg.linear_acceleration.z
                and row[16] == msg.angular_velocity_covariance[0]
            )
        elif msgtype == fl.FLUID_PRESSURE:
            assert cdr.decode_fluid_pressure(m) == (stamp, frame_id, row[0], row[1])
        else:
            assert cdr.decode_odometry_speed(m) == (stamp, row[43])
            assert row[43] == 10.0 + k


@pytest.mark.parametrize('frame_id', FRAMES)
def test_twist_stamped_and_clock_in_bulk(frame_id: str) -> None:
    twists = [_twist(s, frame_id, float(k)) for k, s in enumerate(STAMPS)]
    _, stamps, values = _bulk(fl.TWIST_STAMPED, twists)
    for m, stamp, row in zip(twists, stamps, values):
        assert cdr.decode_twist_stamped_speed(m) == (stamp, row[0])
    clocks = [cdr.encode_clock(s) for s in STAMPS]
    layout, stamps, values = _bulk(fl.CLOCK, clocks)
    assert layout.size == 12 and values.shape == (len(STAMPS), 0)
    assert stamps.tolist() == [cdr.decode_stamp(c) for c in clocks] == STAMPS


def test_another_frame_id_or_name_list_is_not_matched() -> None:
    base = _joint_state(5, 'abc', ('x',), [1.0], [2.0], [3.0])
    layout = fl.learn_layout(fl.JOINT_STATE, base)
    assert layout is not None
    others = [
        _joint_state(5, 'abd', ('x',), [1.0], [2.0], [3.0]),  # same length, another frame id
        _joint_state(5, 'abc', ('y',), [1.0], [2.0], [3.0]),  # another name
    ]
    for other in others:
        assert len(other) == len(base)
        buf, start, _ = _buffer([base, other])
        assert fl.matching(layout, buf, start).tolist() == [True, False]


def test_padding_bytes_do_not_count_but_the_counts_do() -> None:
    """Alignment padding (rclpy leaves it uninitialised) is not part of the layout."""
    base = _joint_state(5, 'ab', ('x',), [1.0], [2.0], [3.0])
    layout = fl.learn_layout(fl.JOINT_STATE, base)
    assert layout is not None
    # Bytes: encapsulation 0-3, stamp 4-11, frame_id length 12-15 and 'ab' NUL 16-18, padding
    # 19, name count 20-23, 'x' length 24-27 and 'x' NUL 28-29, padding 30-31, position's
    # count 32-35, its element 36-43.
    dirty = bytearray(base)
    dirty[19] = 0xAB
    dirty[30:32] = b'\xff\xee'
    wrong_count = bytearray(base)
    wrong_count[32] = 2
    buf, start, _ = _buffer([base, bytes(dirty), bytes(wrong_count)])
    assert fl.matching(layout, buf, start).tolist() == [True, True, False]
    assert STORE.deserialize_cdr(bytes(dirty), fl.JOINT_STATE).position.tolist() == [1.0]


def test_foreign_layouts_are_left_to_the_per_message_decoders() -> None:
    # Big endian (rosbags writes it on request), trailing bytes, not CDR at all, too short.
    msg = STORE.deserialize_cdr(_joint_state(5, 'ab', ('x',), [1.0], [2.0], [3.0]), fl.JOINT_STATE)
    big_endian = bytes(STORE.serialize_cdr(msg, fl.JOINT_STATE, little_endian=False))
    assert big_endian[1] == 0
    little = _joint_state(5, 'ab', ('x',), [1.0], [2.0], [3.0])
    for data in (big_endian, little + bytes(4), b'\x00\x03\x00\x00' + little[4:], little[:20]):
        assert fl.learn_layout(fl.JOINT_STATE, data) is None
    assert fl.learn_layout('std_msgs/msg/String', little) is None


def test_empty_arrays_follow_rosbags_alignment() -> None:
    """An empty velocity: rosbags aligns no elements for it, nor does the layout."""
    data = _joint_state(7, 'ab', ('x', 'y'), [1.0, 2.0], [], [3.0, 4.0])
    layout, stamps, values = _bulk(fl.JOINT_STATE, [data, data])
    assert layout.lengths == (2, 0, 2) and stamps.tolist() == [7, 7]
    assert values[0].tolist() == [1.0, 2.0, 3.0, 4.0]
    assert layout.joint_index('effort', 1) == 3


# -- where each role's values sit: the extractors on a probe -------------------------------------

ACTUATOR_NAMES = ('force', 'demand', 'mass_flow_kg_s', 'pressure_pa', 'supply_flow_m3_s')


@pytest.mark.parametrize(
    ('role', 'names'),
    [
        ('road', ('road',)),
        ('plant_state', ('sprung', 'unsprung')),
        ('plant_state', ('unsprung', 'extra', 'sprung')),  # another order, an entry more
        ('command', ('actuator',)),
        ('actuator_state', ('force', 'demand')),
        ('actuator_state', ACTUATOR_NAMES),
        ('actuator_state', ('demand', 'force', 'mass_flow_kg_s', 'mass_flow_kg_s')),  # repeated
    ],
)
def test_joint_state_roles_read_what_their_extractor_reads(role: str, names: tuple) -> None:
    n = len(names)
    rng = np.random.default_rng(n)
    rows = [rng.normal(size=(3, n)) for _ in range(4)]
    messages = [_joint_state(1000 + k, '', names, *r) for k, r in enumerate(rows)]
    layout = fl.learn_layout(fl.JOINT_STATE, messages[0])
    probe = fl.probe_message(layout)
    columns = fl.Columns.of(layout, tuple(EXTRACTORS[role](probe)))
    named = actuator_named(probe) if role == 'actuator_state' else {}
    named_columns = fl.Columns.of(layout, tuple(named.values()))
    buf, start, _ = _buffer(messages)
    got = columns.read(buf, start)
    got_named = named_columns.read(buf, start)
    for m, row, named_row in zip(messages, got, got_named):
        msg = STORE.deserialize_cdr(m, fl.JOINT_STATE)
        assert tuple(row) == EXTRACTORS[role](msg)
        if role == 'actuator_state':
            assert dict(zip(named, named_row)) == actuator_named(msg)


def test_body_state_and_imu_roles_read_what_their_extractor_reads() -> None:
    names = ('roll', 'heave', 'pitch')
    messages = [_joint_state(k, 'body', names, [k, 2, 3], [4, 5, k], [7, k, 9]) for k in (1, 2)]
    layout = fl.learn_layout(fl.JOINT_STATE, messages[0])
    columns = fl.Columns.of(layout, _body_values(fl.probe_message(layout)))
    buf, start, _ = _buffer(messages)
    for m, row in zip(messages, columns.read(buf, start)):
        assert tuple(row) == _body_values(STORE.deserialize_cdr(m, fl.JOINT_STATE))
    imus = [_imu(k, 'imu', float(k)) for k in (1, 2, 3)]
    layout = fl.learn_layout(fl.IMU, imus[0])
    columns = fl.Columns.of(layout, EXTRACTORS['body_imu'](fl.probe_message(layout)))
    buf, start, _ = _buffer(imus)
    for m, row in zip(imus, columns.read(buf, start)):
        assert tuple(row) == EXTRACTORS['body_imu'](STORE.deserialize_cdr(m, fl.IMU))


def test_constants_of_the_contract_come_through_the_probe() -> None:
    # An empty velocity is read as zeros by the contract, a missing flow as NaN.
    data = _joint_state(3, '', ('sprung', 'unsprung'), [1.0, 2.0], [], [5.0, 6.0])
    layout = fl.learn_layout(fl.JOINT_STATE, data)
    columns = fl.Columns.of(layout, EXTRACTORS['plant_state'](fl.probe_message(layout)))
    buf, start, _ = _buffer([data])
    assert columns.read(buf, start)[0].tolist() == [1.0, 0.0, 2.0, 0.0, 5.0, 6.0]
    assert tuple(columns.read(buf, start)[0]) == EXTRACTORS['plant_state'](
        STORE.deserialize_cdr(data, fl.JOINT_STATE)
    )
    nan = fl.Columns.of(layout, (math.nan, 0.0))
    assert np.isnan(nan.read(buf, start)[0, 0]) and nan.read(buf, start)[0, 1] == 0.0


def test_a_layout_the_contract_refuses_is_left_to_the_per_message_decoder() -> None:
    data = _joint_state(3, '', ('wheel',), [1.0], [2.0], [3.0])
    layout = fl.learn_layout(fl.JOINT_STATE, data)
    with pytest.raises(KeyError):
        EXTRACTORS['plant_state'](fl.probe_message(layout))
    with pytest.raises(KeyError):
        contract.road_from_fields(contract.joint_state_fields(('x',), (1.0,), (1.0,), (1.0,)))


def test_layout_cache_splits_mixed_layouts_and_leaves_the_rest() -> None:
    def plan(layout: fl.FixedLayout, probe: object) -> fl.Columns | None:
        try:
            return fl.Columns.of(layout, EXTRACTORS['road'](probe))
        except KeyError:
            return None

    cache = fl.LayoutCache(fl.JOINT_STATE, plan)
    short = [_joint_state(k, 'a', ('road',), [k], [0.0], [0.0]) for k in range(3)]
    long = [_joint_state(k, 'longer_frame', ('road',), [k], [0.0], [0.0]) for k in range(3)]
    padded = _joint_state(9, 'a', ('road',), [9.0], [0.0], []) + bytes(4)
    wrong = _joint_state(9, 'a', ('lane',), [9.0], [0.0], [0.0])
    messages = [short[0], long[0], padded, short[1], wrong, long[1], short[2], long[2]]
    buf, start, size = _buffer(messages)
    groups, rest = cache.split(buf, start, size)
    assert sorted(hit.tolist() for _, hit in groups) == [[0, 3, 6], [1, 5, 7]]
    assert rest.tolist() == [2, 4]
    # Learnt once: a second block needs no learning, the refused layouts stay out.
    groups, rest = cache.split(buf, start, size)
    assert len(groups) == 2 and rest.tolist() == [2, 4]
