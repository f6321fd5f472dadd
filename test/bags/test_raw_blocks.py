"""Blocks of raw messages are rosbags' messages, in rosbags' order, whatever the bag's storage.

The chunk reader (bags/mcap_chunks.py) must yield exactly what ``AnyReader.messages`` yields:
the same messages, bytes and log times, in the same order; where it cannot (overlapping chunks,
damage), rosbags reads on, and damage is reported in its words after the same count.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode

from suspension_ros import cdr
from suspension_ros.bags import BAG_VERSION, write_run_bag
from suspension_ros.bags import mcap_chunks as mc
from suspension_ros.bags.errors import BagError
from suspension_ros.bags.opening import open_bag
from suspension_ros.bags.raw_blocks import BATCH_MESSAGES, raw_blocks, raw_messages
from suspension_ros.bags.writer import DurableBagWriter, add_topic_connection
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.scenario import load_scenario

JOINT_STATE = 'sensor_msgs/msg/JointState'


@pytest.fixture(scope='module')
def run_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2.5 s run (12,500 messages, three MCAP chunks) as write_run_bag writes it."""
    scenario = load_scenario(None, ['duration_s:=2.5'])
    path = tmp_path_factory.mktemp('raw') / 'run'
    return write_run_bag(path, simulate(scenario), gravity_m_s2=scenario.plant.gravity_m_s2)


def _compare(path: Path, topics: set[str] | None = None, chunked: bool = True) -> list:
    """Both readings of the bag's messages (on ``topics``); asserts they are equal.

    ``chunked``: whether the chunk reader should have read every block.
    """
    reader = open_bag(path)
    try:
        connections = [c for c in reader.connections if topics is None or c.topic in topics]
        want = [
            (connections.index(c), int(t), bytes(raw))
            for c, t, raw in raw_messages(path, reader, connections)
        ]
        got = []
        for block in raw_blocks(path, reader, connections):
            assert block.first_index == len(got)
            assert block.chunked == chunked
            got += [
                (int(block.connection[i]), int(block.log_ns[i]), block.data(i))
                for i in range(len(block))
            ]
    finally:
        reader.close()
    assert len(got) == len(want)
    assert got == want
    return got


def _chunked_blocks(path: Path) -> int:
    """How many blocks the chunk reader itself yields for the whole bag (no rosbags)."""
    file = path if path.is_file() else next(path.glob('*.mcap'))
    f, summary = mc.open_summary(file)
    with f:
        ids = set(summary.channels)
        return sum(
            1
            for chunk in mc.sequential_chunks(summary.chunks, ids)
            if mc.chunk_messages(f, chunk, ids).start.size
        )


def test_run_bag_by_chunks_equals_rosbags(run_bag: Path) -> None:
    assert _chunked_blocks(run_bag) >= 3
    assert len(_compare(run_bag)) == 12_500
    two = _compare(run_bag, {'/plant/state', '/controller/command'})  # a channel filter
    assert len(two) == 5000
    assert len(_compare(next(run_bag.glob('*.mcap')))) == 12_500  # the bare storage file


def test_sqlite3_bag_reads_through_rosbags_in_batches(tmp_path: Path) -> None:
    scenario = load_scenario(None, ['duration_s:=0.5'])
    bag = write_run_bag(
        tmp_path / 'db', simulate(scenario), gravity_m_s2=9.80665, storage='sqlite3'
    )
    assert len(_compare(bag, chunked=False)) == 2500


def _writer(path: Path, compress: bool = False) -> Writer:
    writer = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
    if compress:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    return writer


def _messages(count: int, stamp: Callable[[int], int]) -> list[bytes]:
    encoder = cdr.joint_state_encoder(('road',))
    return [encoder.encode(stamp(k), (float(k),), (0.0,), (0.0,)) for k in range(count)]


def test_zstd_chunks_are_read(tmp_path: Path) -> None:
    writer = _writer(tmp_path / 'z', compress=True)
    conn = add_topic_connection(writer, '/road/profile', JOINT_STATE)
    for k, data in enumerate(_messages(20_000, lambda k: k * 1000)):
        writer.write(conn, k * 1000, data)
    writer.close()
    f, summary = mc.open_summary(next((tmp_path / 'z').glob('*.mcap')))
    f.close()
    assert {c.compression for c in summary.chunks} == {'zstd'} and len(summary.chunks) > 1
    assert len(_compare(tmp_path / 'z')) == 20_000


def test_messages_out_of_order_in_a_chunk_come_sorted_as_rosbags_sorts_them(
    tmp_path: Path,
) -> None:
    writer = _writer(tmp_path / 'o')
    a = add_topic_connection(writer, '/a', JOINT_STATE)
    b = add_topic_connection(writer, '/b', JOINT_STATE)
    # Ties, a message logged earlier than the one before it, two connections interleaved.
    logs = [5, 3, 3, 9, 1, 9, 7, 7, 2]
    for k, t in enumerate(logs):
        writer.write(a if k % 2 else b, t, _messages(1, lambda _: k)[0])
    writer.close()
    got = _compare(tmp_path / 'o')
    assert [t for _, t, _ in got] == sorted(logs)


def test_chunks_overlapping_in_time_are_left_to_rosbags(tmp_path: Path) -> None:
    writer = _writer(tmp_path / 'overlap')
    conn = add_topic_connection(writer, '/road/profile', JOINT_STATE)
    # Two chunks' worth logged from 0, then as much again logged from the middle of the first.
    data = _messages(24_000, lambda k: k)
    for k in range(24_000):
        writer.write(conn, k if k < 12_000 else k - 6_000, data[k])
    writer.close()
    file = next((tmp_path / 'overlap').glob('*.mcap'))
    f, summary = mc.open_summary(file)
    f.close()
    with pytest.raises(mc.McapChunkError, match='overlap'):
        mc.sequential_chunks(summary.chunks, set(summary.channels))
    got = _compare(tmp_path / 'overlap', chunked=False)  # rosbags' heap merge
    times = [t for _, t, _ in got]
    assert len(times) == 24_000 and times == sorted(times)


def test_durable_writer_bag_with_many_small_chunks(tmp_path: Path, run_bag: Path) -> None:
    reader = open_bag(run_bag)
    try:
        messages = [(c, t, bytes(raw)) for c, t, raw in reader.messages()]
    finally:
        reader.close()
    writer = DurableBagWriter(tmp_path / 'durable', flush_interval_s=3600.0)
    conns = {}
    for c, t, raw in messages[:3000]:
        if c.topic not in conns:
            conns[c.topic] = writer.add_connection(c.topic, c.msgtype)
        writer.write(conns[c.topic], t, raw)
        if t % 50_000_000 == 0:
            writer.flush()  # a chunk and a custom_data record between chunks
        writer.set_custom_data('suspension_ros.gravity_m_s2', repr(float(t)))
    writer.close()
    assert _chunked_blocks(tmp_path / 'durable') > 5
    assert len(_compare(tmp_path / 'durable')) == 3000


def test_a_damaged_chunk_is_reported_by_rosbags_after_the_same_count(
    tmp_path: Path, run_bag: Path
) -> None:
    damaged = tmp_path / 'damaged'
    damaged.mkdir()
    for part in run_bag.iterdir():
        (damaged / part.name).write_bytes(part.read_bytes())
    file = next(damaged.glob('*.mcap'))
    f, summary = mc.open_summary(file)
    with f:
        chunk = summary.chunks[1]
        f.seek(next(iter(chunk.message_index_offsets.values())))
        index = f.read(9 + 2 + 4 + 16 * 4)
    # The third message of the channel in the second chunk: its record length, made absurd.
    message_offset = struct.unpack_from('<Q', index, 9 + 2 + 4 + 16 * 2 + 8)[0]
    head = 9 + 28 + 4 + len(chunk.compression) + 8
    raw = bytearray(file.read_bytes())
    at = chunk.chunk_start_offset + head + message_offset + 1
    raw[at : at + 8] = struct.pack('<Q', 10**9)
    file.write_bytes(bytes(raw))

    def outcome(read) -> str:
        reader = open_bag(damaged)
        try:
            with pytest.raises(BagError) as caught:
                read(reader)
        finally:
            reader.close()
        return str(caught.value)

    def per_message(reader) -> None:
        for _ in raw_messages(damaged, reader, reader.connections):
            pass

    sizes = []

    def in_blocks(reader) -> None:
        for block in raw_blocks(damaged, reader, reader.connections):
            sizes.append(len(block))

    want = outcome(per_message)
    assert 'the storage file is damaged: reading stopped after' in want
    assert outcome(in_blocks) == want
    assert sizes[0] > BATCH_MESSAGES  # the first chunk came from the chunk reader


def test_walking_a_chunk_finds_what_its_index_lists(run_bag: Path) -> None:
    f, summary = mc.open_summary(next(run_bag.glob('*.mcap')))
    with f:
        for chunk in summary.chunks:
            buf = mc._chunk_records(f, chunk)
            indexed = mc._index_offsets(f, chunk)
            walked = mc._message_offsets(buf, chunk.uncompressed_size, None)
            assert np.array_equal(
                mc._message_offsets(buf, chunk.uncompressed_size, indexed), walked
            )
            # An index that lists one message too few is not trusted: the chunk is walked.
            assert np.array_equal(
                mc._message_offsets(buf, chunk.uncompressed_size, indexed[1:]), walked
            )


def test_files_that_are_not_indexed_mcap_are_refused(tmp_path: Path) -> None:
    for content in (b'', b'not an mcap file at all, longer than the footer is ' * 2):
        path = tmp_path / 'x.mcap'
        path.write_bytes(content)
        with pytest.raises(mc.McapChunkError):
            mc.open_summary(path)
