"""A whole bag analysed with the bulk decoder gives the per-message analysis' numbers.

Every path that reads bags (streaming, in memory, a vehicle's corners and body, a vehicle log's
IMU and travel) is run both ways, ``bulk=True`` and ``bulk=False`` (every message decoded and
joined by itself, the analysis before the bulk decoder), on bags whose layout is fixed and on
bags where it varies (frame ids that change length, a foreign publisher's padded and big-endian
messages, lost, repeated and jittered messages). The metrics agree to round-off, everything else
(loss, rows, notes, reading info) exactly; and the bulk decoder did decode in bulk (counted).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from suspension_ros.analysis.bag import analyze_bag
from suspension_ros.analysis.in_memory import analyze_bag_in_memory
from suspension_ros.analysis.streaming import analyze_bag_streaming
from suspension_ros.analysis.vehicle import analyze_vehicle_bag
from suspension_ros.bags import (
    RunBagWriter,
    add_topic_connection,
    open_bag_writer,
    role_blocks,
    typestore,
    write_run_bag,
)
from suspension_ros.bags.imu_reader import read_imu, read_joint_positions
from suspension_ros.bags.reader import RunBagStream
from suspension_ros.core.closed_loop import ClosedLoop, simulate
from suspension_ros.core.scenario import load_scenario

from .imu_bags import ImuSeries, JointSeries, stamps, vertical_sine_imu, write_log_bag

CONFIG = Path(__file__).resolve().parents[2] / 'config'
STORE = typestore()
JOINT_STATE = 'sensor_msgs/msg/JointState'


def _same_metrics(a: dict[str, object], b: dict[str, object]) -> None:
    assert list(a) == list(b)
    for key, x in a.items():
        y = b[key]
        if isinstance(x, str) or isinstance(y, str):
            assert x == y, key
        elif math.isnan(float(x)):  # type: ignore[arg-type]
            assert math.isnan(float(y)), key  # type: ignore[arg-type]
        else:
            assert float(y) == pytest.approx(float(x), rel=1e-12, abs=1e-300), key  # type: ignore[arg-type]


def _same(a, b) -> None:
    _same_metrics(a.metrics, b.metrics)
    assert a.loss == b.loss
    assert a.info == b.info
    assert a.notes == b.notes
    assert a.nonfinite == b.nonfinite


class _OneByOne:
    """Counts the messages the bulk decoder hands to the per-message decoder."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.count = 0
        original = role_blocks.decode_message

        def counted(*args, **kwargs):
            self.count += 1
            return original(*args, **kwargs)

        monkeypatch.setattr(role_blocks, 'decode_message', counted)


def _copy(src: Path, dst: Path, transform: Callable[[str, int, bytes], bytes]) -> Path:
    """The bag's raw messages copied, ``transform(topic, i, raw)`` applied (custom_data kept)."""
    with AnyReader([src]) as reader:
        custom = dict(reader.readers[0].storage.metadata.custom or {})
        writer = open_bag_writer(dst, custom_data=custom)
        conns = {
            c.topic: add_topic_connection(writer, c.topic, c.msgtype) for c in reader.connections
        }
        counts: dict[str, int] = {}
        for conn, t, raw in reader.messages():
            i = counts.get(conn.topic, 0)
            counts[conn.topic] = i + 1
            out = transform(conn.topic, i, bytes(raw))
            if out:
                writer.write(conns[conn.topic], t, out)
    writer.close()
    return dst


@pytest.fixture(scope='module')
def long_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """12 s of skyhook over the bump: ten chunks, Welch segments, longer than the window."""
    scenario = load_scenario(
        CONFIG / 'quarter_car_bump.yaml', ['duration_s:=12.0', 'controller:type:=skyhook']
    )
    return write_run_bag(
        tmp_path_factory.mktemp('bulk') / 'long', simulate(scenario), gravity_m_s2=9.80665
    )


# A short window and chunks: the transient window's edges fall inside the bag, where the
# chunks the accumulators get decide what it keeps.
WINDOW = {'pre_s': 0.4, 'post_s': 3.0, 'chunk_rows': 700, 'segment_s': 2.0}


def test_streaming_in_bulk_equals_per_message(
    long_bag: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    one_by_one = _OneByOne(monkeypatch)
    bulk = analyze_bag_streaming(long_bag, clearances=(0.03, 0.03), **WINDOW)
    assert one_by_one.count == 0  # every message read at fixed offsets
    per_message = analyze_bag_streaming(long_bag, clearances=(0.03, 0.03), bulk=False, **WINDOW)
    _same(bulk, per_message)
    assert len(bulk.record) == len(per_message.record) < 12_000
    assert np.array_equal(bulk.record.time_s, per_message.record.time_s)
    assert bulk.spectra.segments == per_message.spectra.segments > 0


def test_in_memory_in_bulk_equals_per_message(long_bag: Path) -> None:
    _same(analyze_bag_in_memory(long_bag), analyze_bag_in_memory(long_bag, bulk=False))
    _same(analyze_bag(long_bag), analyze_bag(long_bag, bulk=False))


def test_the_blocks_are_the_messages(long_bag: Path) -> None:
    with RunBagStream(long_bag) as stream:
        per_message = list(stream.messages())
        got = []
        for block in stream.blocks():
            rank = dict.fromkeys(role_blocks.ROLE_ORDER, 0)
            for r, stamp in zip(block.role.tolist(), block.stamps.tolist()):
                role = role_blocks.ROLE_ORDER[r]
                values = tuple(block.values[role][rank[role]])
                if role == 'actuator_state':
                    nan = float('nan')
                    values += tuple(
                        block.named[n][rank[role]] if n in block.named else nan
                        for n in ('mass_flow_kg_s', 'supply_flow_m3_s')
                    )
                rank[role] += 1
                got.append((role, stamp, values))
        assert stream.bulk_messages == stream.message_count == len(per_message)
    assert len(got) == len(per_message)
    for (r1, s1, v1), (r2, s2, v2) in zip(got, per_message):
        assert (r1, s1) == (r2, s2)
        assert np.array_equal(v1, v2, equal_nan=True)


def _varied(src: Path, dst: Path) -> Path:
    """A bag of mixed publishers: layouts that change, padding, big endian, loss, repeats."""

    def transform(topic: str, i: int, raw: bytes) -> bytes:
        if topic == '/plant/body_imu' and i >= 3000:
            msg = STORE.deserialize_cdr(raw, 'sensor_msgs/msg/Imu')
            msg.header.frame_id = 'imu_link' if i < 8000 else 'x'  # another length, twice
            return bytes(STORE.serialize_cdr(msg, 'sensor_msgs/msg/Imu'))
        if topic == '/controller/command' and 5000 <= i < 5400:
            # A foreign rclpy controller publishing velocity and effort... and position=[]
            # aligned as Fast CDR does (4 bytes after the empty trailing sequence).
            msg = STORE.deserialize_cdr(raw, JOINT_STATE)
            msg.position = np.zeros(0)
            return bytes(STORE.serialize_cdr(msg, JOINT_STATE))
        if topic == '/road/profile' and i % 1000 == 7:
            msg = STORE.deserialize_cdr(raw, JOINT_STATE)
            return bytes(STORE.serialize_cdr(msg, JOINT_STATE, little_endian=False))
        if topic == '/actuator/state' and i % 997 == 0:
            return b''  # lost
        return raw

    out = _copy(src, dst, transform)
    return _repeat(out, dst.with_name(dst.name + '_rep'), '/plant/state', 1500)


def _repeat(src: Path, dst: Path, topic: str, every: int) -> Path:
    """Each ``every``-th message of ``topic`` written a second time (a republished message)."""
    with AnyReader([src]) as reader:
        custom = dict(reader.readers[0].storage.metadata.custom or {})
        writer = open_bag_writer(dst, custom_data=custom)
        conns = {
            c.topic: add_topic_connection(writer, c.topic, c.msgtype) for c in reader.connections
        }
        i = 0
        for conn, t, raw in reader.messages():
            writer.write(conns[conn.topic], t, bytes(raw))
            if conn.topic == topic:
                if i % every == 3:
                    writer.write(conns[conn.topic], t, bytes(raw))
                i += 1
    writer.close()
    return dst


def test_varied_layouts_fall_back_per_message_and_agree(
    long_bag: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    bag = _varied(long_bag, tmp_path / 'varied')
    one_by_one = _OneByOne(monkeypatch)
    whole = analyze_bag_in_memory(bag)
    # The big-endian road messages only: every other layout is learnt and read in bulk.
    assert one_by_one.count == 12
    _same(whole, analyze_bag_in_memory(bag, bulk=False))
    bulk = analyze_bag_streaming(bag, **WINDOW)
    assert 12 < one_by_one.count < 12 + 12 + 5  # and those of the first blocks, for the probe
    per_message = analyze_bag_streaming(bag, bulk=False, **WINDOW)
    _same(bulk, per_message)
    assert bulk.loss['plant_state'].duplicates == 8
    assert bulk.loss['actuator_state'].missing == 13


def test_rclpy_padding_is_counted_as_before(long_bag: Path, tmp_path: Path) -> None:
    def pad(topic: str, i: int, raw: bytes) -> bytes:
        if topic != '/controller/command' or not 2000 <= i < 2600:
            return raw
        msg = STORE.deserialize_cdr(raw, JOINT_STATE)
        msg.effort = np.zeros(0)
        body = bytes(STORE.serialize_cdr(msg, JOINT_STATE))
        return body + b'\x20\x22\x3c\x3c'  # what rclpy leaves after an empty trailing float64[]

    bag = _copy(long_bag, tmp_path / 'padded', pad)
    bulk = analyze_bag_streaming(bag, **WINDOW)
    per_message = analyze_bag_streaming(bag, bulk=False, **WINDOW)
    _same(bulk, per_message)
    assert any('trailing CDR padding' in note for note in bulk.notes)
    _same(analyze_bag_in_memory(bag), analyze_bag_in_memory(bag, bulk=False))


def test_real_time_bag_with_jitter_and_loss(long_bag: Path, tmp_path: Path) -> None:
    offsets = {
        '/road/profile': 150_000,
        '/controller/command': 300_000,
        '/actuator/state': 450_000,
    }

    def shift(topic: str, i: int, raw: bytes) -> bytes:
        if topic == '/plant/state' and i in (2000, 2001, 7000):
            return b''
        delta = offsets.get(topic, 0) + (i * 7919 % 13) * 10_000
        if not delta:
            return raw
        sec, nsec = struct.unpack_from('<iI', raw, 4)
        total = sec * 1_000_000_000 + nsec + delta
        out = bytearray(raw)
        struct.pack_into('<iI', out, 4, total // 1_000_000_000, total % 1_000_000_000)
        return bytes(out)

    bag = _copy(long_bag, tmp_path / 'rt', shift)
    bulk = analyze_bag_streaming(bag, **WINDOW)
    assert bulk.info['join'] == 'hold'
    _same(bulk, analyze_bag_streaming(bag, bulk=False, **WINDOW))
    _same(analyze_bag_in_memory(bag), analyze_bag_in_memory(bag, bulk=False))


@pytest.mark.parametrize(
    ('config', 'key'),
    [
        ('seed000_mass_flow.yaml', 'air_consumed_kg'),
        ('seed003_hydraulic_truck.yaml', 'oil_consumed_m3'),
    ],
)
def test_actuator_channels_and_consumption(tmp_path: Path, config: str, key: str) -> None:
    scenario = load_scenario(CONFIG / config, ['duration_s:=1.5'])
    loop = ClosedLoop(scenario)
    bag = tmp_path / 'bag'
    with RunBagWriter(bag, gravity_m_s2=scenario.plant.gravity_m_s2) as writer:
        for _ in range(1500):
            writer.add_step(loop.step())
    bulk = analyze_bag_streaming(bag)
    assert key in bulk.metrics and bulk.metrics[key] > 0
    _same(bulk, analyze_bag_streaming(bag, bulk=False))
    whole, one = analyze_bag_in_memory(bag), analyze_bag_in_memory(bag, bulk=False)
    _same(whole, one)
    assert list(whole.record.actuator_channels) == list(one.record.actuator_channels)
    for name, values in whole.record.actuator_channels.items():
        assert np.array_equal(values, one.record.actuator_channels[name], equal_nan=True)


def test_sqlite3_bag(tmp_path: Path) -> None:
    scenario = load_scenario(None, ['duration_s:=1.5'])
    bag = write_run_bag(
        tmp_path / 'db', simulate(scenario), gravity_m_s2=9.80665, storage='sqlite3'
    )
    _same(analyze_bag_streaming(bag, **WINDOW), analyze_bag_streaming(bag, bulk=False, **WINDOW))


def test_vehicle_bag_in_bulk_equals_per_message(passive_vehicle) -> None:
    _, bag = passive_vehicle
    for streaming in ('never', 'always'):
        bulk = analyze_vehicle_bag(bag, streaming=streaming)
        per_message = analyze_vehicle_bag(bag, streaming=streaming, bulk=False)
        assert list(bulk.corners) == list(per_message.corners) and bulk.corners
        for corner in bulk.corners:
            _same(bulk.corners[corner], per_message.corners[corner])
        _same(bulk.body, per_message.body)
        assert np.array_equal(bulk.body.record.time_s, per_message.body.record.time_s)


def test_imu_log_and_travel_in_bulk_equal_per_message(tmp_path: Path) -> None:
    imu = vertical_sine_imu(200.0, 15.0, 0.5, 2.0)
    other = ImuSeries(
        imu.stamps_ns[:3000],
        imu.acceleration_m_s2[:3000],
        imu.angular_velocity_rad_s[:3000],
        frame_id='chassis',
    )
    st = stamps(100.0, 15.0)
    travel = JointSeries(st, ('fl', 'fr'), np.column_stack([np.sin(st / 1e9), np.cos(st / 1e9)]))
    bag = write_log_bag(tmp_path / 'log', {'/imu': imu, '/imu2': other}, {'/travel': travel})

    def frame(topic: str, i: int, raw: bytes) -> bytes:
        if topic == '/imu' and 1000 <= i < 1500:
            msg = STORE.deserialize_cdr(raw, 'sensor_msgs/msg/Imu')
            msg.header.frame_id = 'imu_link_renamed'
            return bytes(STORE.serialize_cdr(msg, 'sensor_msgs/msg/Imu'))
        if topic == '/travel' and i % 400 == 9:
            msg = STORE.deserialize_cdr(raw, JOINT_STATE)
            msg.name = ['fr', 'fl', 'rl']  # another order, a joint more
            msg.position = np.array([msg.position[1], msg.position[0], 0.0])
            return bytes(STORE.serialize_cdr(msg, JOINT_STATE))
        return raw

    varied = _copy(bag, tmp_path / 'varied', frame)
    for path in (bag, varied):
        a, b = read_imu(path, '/imu'), read_imu(path, '/imu', bulk=False)
        assert (a.frame_id, a.stamp_source, a.padded_messages) == (
            b.frame_id,
            b.stamp_source,
            b.padded_messages,
        )
        assert np.array_equal(a.stamps_ns, b.stamps_ns)
        assert np.array_equal(a.linear_acceleration_m_s2, b.linear_acceleration_m_s2)
        assert np.array_equal(a.angular_velocity_rad_s, b.angular_velocity_rad_s)
        assert (a.linear_acceleration_measured, a.angular_velocity_measured) == (
            b.linear_acceleration_measured,
            b.angular_velocity_measured,
        )
        j, k = (
            read_joint_positions(path, '/travel'),
            read_joint_positions(path, '/travel', bulk=False),
        )
        assert j.names == k.names == ('fl', 'fr')
        assert np.array_equal(j.stamps_ns, k.stamps_ns)
        assert np.array_equal(j.positions, k.positions, equal_nan=True)
