"""The messages of an indexed MCAP file read chunk by chunk, as arrays over each chunk's bytes.

rosbags yields one ``(connection, log time, bytes)`` tuple per message, from a Python loop over
the records of every chunk and a heap merge of the chunks: about 3.4 µs per message here, more
than the analysis needs for everything else. This module reads the same messages as whole
chunks: a chunk's records are located from its message index (one ``np.frombuffer`` per channel)
and returned as offsets into the decompressed chunk, so the fixed-layout decoder
(:mod:`suspension_ros.bags.fixed_layout`) reads their fields with numpy.

The MCAP format (https://mcap.dev/spec): a file is a magic, records (``opcode u8, length u64,
content``), a footer and a magic; the summary section (found from the footer) holds the channel
records and one chunk index per chunk; a chunk holds message records (``channel_id u16, sequence
u32, log_time u64, publish_time u64, data``), followed in the file by one message index per
channel (``(log_time u64, offset u64)`` pairs). Only what rosbags' own reader would yield is
returned, in its order: the messages of the chunks whose index counts a wanted channel, whose log
time lies in the chunk's indexed range, sorted by log time (a stable sort, ties in record order);
the chunks one after the other, which is rosbags' heap merge when their time ranges do not
overlap (checked: :func:`sequential_chunks`).

Anything this reader does not handle exactly (no summary or chunk index, chunks that overlap in
time, an unknown compression, a record that does not parse, a CRC that does not match) raises
:class:`McapChunkError`; the caller then reads the bag with rosbags, which reports damage in its
own words. No rclpy here.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

__all__ = [
    'ChunkMessages',
    'McapChannel',
    'McapChunk',
    'McapChunkError',
    'McapSummary',
    'chunk_messages',
    'open_summary',
    'read_summary',
    'sequential_chunks',
]

_MAGIC = b'\x89MCAP0\r\n'
_FOOTER_BYTES = 9 + 20 + len(_MAGIC)  # opcode, length, summary_start, offset_start, crc
_OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK = 0x02, 0x03, 0x04, 0x05, 0x06
_OP_MESSAGE_INDEX, _OP_CHUNK_INDEX, _OP_SUMMARY_OFFSET = 0x07, 0x08, 0x0E
#: Bytes of a message record before its data: opcode, length, channel, sequence, two times.
_MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8
#: A message record's length counts channel, sequence and the two times before the data.
_MESSAGE_FIELDS = 2 + 4 + 8 + 8
#: Zero bytes after a decompressed chunk: a word read at a message's last byte stays in the buffer.
PAD_BYTES = 8


class McapChunkError(Exception):
    """The file is not an MCAP that this reader can read exactly (the caller uses rosbags)."""


@dataclass(frozen=True)
class McapChannel:
    """A channel record: ``id``, ``topic``, the schema's name (the message type) and encoding."""

    id: int
    topic: str
    schema_name: str
    message_encoding: str


@dataclass(frozen=True)
class McapChunk:
    """A chunk index record (the MCAP spec's names; times in ns, offsets and sizes in bytes).

    ``channel_counts`` is the message count per channel as rosbags derives it from the lengths
    of the chunk's message index records (it reads a chunk only when a wanted channel has one).
    """

    message_start_time: int
    message_end_time: int
    chunk_start_offset: int
    chunk_length: int
    message_index_offsets: dict[int, int]
    message_index_length: int
    compression: str
    compressed_size: int
    uncompressed_size: int
    channel_counts: dict[int, int]


@dataclass(frozen=True)
class McapSummary:
    """What the summary section of an MCAP file holds: channels by id, chunk indexes in order."""

    channels: dict[int, McapChannel]
    chunks: list[McapChunk]


@dataclass(frozen=True)
class ChunkMessages:
    """The wanted messages of one chunk, in rosbags' order, as offsets into the chunk's bytes.

    Attributes
    ----------
    buf : ndarray of uint8, shape (uncompressed_size + PAD_BYTES,)
        The decompressed chunk, followed by :data:`PAD_BYTES` zero bytes.
    channel : ndarray of int64, shape (n,)
        Channel id of each message.
    log_time : ndarray of int64, shape (n,)
        Log time of each message, ns.
    start : ndarray of int64, shape (n,)
        Index in ``buf`` of each message's first data byte (its CDR encapsulation header).
    size : ndarray of int64, shape (n,)
        Bytes of each message's data.
    """

    buf: np.ndarray
    channel: np.ndarray
    log_time: np.ndarray
    start: np.ndarray
    size: np.ndarray


class _Cursor:
    """Little-endian reads over one record's bytes; running past the end is an McapChunkError."""

    def __init__(self, data: bytes, pos: int = 0, end: int | None = None) -> None:
        self.data = data
        self.pos = pos
        self.end = len(data) if end is None else end

    def take(self, fmt: str) -> tuple:
        size = struct.calcsize(fmt)
        if self.pos + size > self.end:
            raise McapChunkError(f'record ends early at byte {self.pos}')
        values = struct.unpack_from('<' + fmt, self.data, self.pos)
        self.pos += size
        return values

    def u16(self) -> int:
        return self.take('H')[0]

    def u32(self) -> int:
        return self.take('I')[0]

    def u64(self) -> int:
        return self.take('Q')[0]

    def raw(self, size: int) -> bytes:
        if self.pos + size > self.end:
            raise McapChunkError(f'field of {size} bytes runs past its record at byte {self.pos}')
        out = self.data[self.pos : self.pos + size]
        self.pos += size
        return bytes(out)

    def string(self) -> str:
        try:
            return self.raw(self.u32()).decode('utf-8')
        except UnicodeDecodeError as exc:
            raise McapChunkError(f'string not UTF-8: {exc}') from None


def _read_exact(f: BinaryIO, offset: int, size: int) -> bytes:
    f.seek(offset)
    data = f.read(size)
    if len(data) != size:
        raise McapChunkError(f'file ends at byte {offset + len(data)}, {size} bytes wanted')
    return data


def _records(data: bytes | np.ndarray, start: int, end: int) -> Iterator[tuple[int, int, int]]:
    """``(opcode, content start, content end)`` of the records in ``data[start:end]``."""
    pos = start
    while pos < end:
        if pos + 9 > end:
            raise McapChunkError(f'record header cut at byte {pos}')
        op, length = struct.unpack_from('<BQ', data, pos)
        content = pos + 9
        if content + length > end:
            raise McapChunkError(f'record of opcode {op:#x} at byte {pos} runs past its section')
        yield op, content, content + length
        pos = content + length


def _channel_counts(chunk: McapChunk) -> dict[int, int]:
    """Messages per channel from the message index lengths (rosbags' rule, 16 bytes a message)."""
    by_offset = sorted((offset, cid) for cid, offset in chunk.message_index_offsets.items())
    ends = [offset for offset, _ in by_offset[1:]] + [
        chunk.chunk_start_offset + chunk.chunk_length + chunk.message_index_length
    ]
    counts = {}
    for (offset, cid), end in zip(by_offset, ends):
        # A message index record: opcode 1, length 8, channel 2, array length 4, then pairs.
        if count := end - offset - 15:
            counts[cid] = count // 16
    return counts


def read_summary(f: BinaryIO) -> McapSummary:
    """The channels and chunk indexes of the open MCAP file ``f`` (from its summary section).

    Raises
    ------
    McapChunkError
        Not an MCAP file with a summary holding chunk indexes, or a record that does not parse.
    """
    f.seek(0, 2)
    file_size = f.tell()
    if file_size < 2 * len(_MAGIC) + _FOOTER_BYTES:
        raise McapChunkError('too short for an MCAP file with a footer')
    if _read_exact(f, 0, len(_MAGIC)) != _MAGIC:
        raise McapChunkError('no MCAP magic at the start')
    footer = _read_exact(f, file_size - _FOOTER_BYTES, _FOOTER_BYTES)
    if footer[-len(_MAGIC) :] != _MAGIC or footer[:9] != struct.pack('<BQ', _OP_FOOTER, 20):
        raise McapChunkError('no MCAP footer at the end')
    summary_start, summary_offset_start = struct.unpack_from('<QQ', footer, 9)
    footer_start = file_size - _FOOTER_BYTES
    if not summary_start or not len(_MAGIC) <= summary_start <= footer_start:
        raise McapChunkError('no summary section')
    end = summary_offset_start if summary_offset_start else footer_start
    if not summary_start <= end <= footer_start:
        raise McapChunkError('summary offset section outside the file')
    data = _read_exact(f, summary_start, end - summary_start)
    schemas: dict[int, str] = {}
    channels: dict[int, McapChannel] = {}
    chunks: list[McapChunk] = []
    for op, start, stop in _records(data, 0, len(data)):
        c = _Cursor(data, start, stop)
        if op == _OP_SCHEMA:
            key = c.u16()
            schemas[key] = c.string()
        elif op == _OP_CHANNEL:
            key, schema_id = c.u16(), c.u16()
            topic, encoding = c.string(), c.string()
            channels[key] = McapChannel(key, topic, schemas.get(schema_id, ''), encoding)
        elif op == _OP_CHUNK_INDEX:
            start_ns, end_ns, offset, length = c.take('QQQQ')
            index_bytes = c.u32()
            pairs = c.raw(index_bytes)
            if index_bytes % 10:
                raise McapChunkError('message index offsets not in (u16, u64) pairs')
            offsets = dict(struct.iter_unpack('<HQ', pairs))
            index_length = c.u64()
            compression = c.string()
            compressed, uncompressed = c.take('QQ')
            chunk = McapChunk(
                start_ns,
                end_ns,
                offset,
                length,
                offsets,
                index_length,
                compression,
                compressed,
                uncompressed,
                {},
            )
            chunk.channel_counts.update(_channel_counts(chunk))
            chunks.append(chunk)
    if not chunks:
        raise McapChunkError('no chunk index in the summary')
    return McapSummary(channels, chunks)


def sequential_chunks(chunks: Iterable[McapChunk], channel_ids: set[int]) -> list[McapChunk]:
    """The chunks rosbags reads for ``channel_ids``, in its order, if it reads them one by one.

    rosbags merges the chunks by log time (ties by chunk offset). When each chunk starts no
    earlier than the one before ends (and lies after it in the file), that merge is the chunks one
    after the other.

    Raises
    ------
    McapChunkError
        Two chunks overlap in time (the merge would interleave their messages).
    """
    wanted = [c for c in chunks if any(c.channel_counts.get(cid, 0) for cid in channel_ids)]
    for before, after in zip(wanted, wanted[1:]):
        if after.message_start_time < before.message_end_time or (
            after.message_start_time == before.message_end_time
            and after.chunk_start_offset <= before.chunk_start_offset
        ):
            raise McapChunkError(
                f'chunks at bytes {before.chunk_start_offset} and {after.chunk_start_offset} '
                'overlap in time'
            )
    return wanted


def _decompressor(compression: str) -> Callable[[bytes], bytes]:
    if compression == '':
        return lambda data: data
    if compression == 'zstd':
        try:
            from compression import zstd  # type: ignore[import-not-found]
        except ImportError:
            from backports import zstd  # type: ignore[import-not-found,no-redef]
        return zstd.decompress
    if compression == 'lz4':
        from lz4.frame import decompress  # type: ignore[import-untyped]

        return decompress
    raise McapChunkError(f'chunk compression {compression!r} not handled here')


def _chunk_records(f: BinaryIO, chunk: McapChunk) -> np.ndarray:
    """The decompressed records of ``chunk`` and :data:`PAD_BYTES` zeros; sizes and CRC checked."""
    head_size = 9 + 28 + 4 + len(chunk.compression.encode('utf-8')) + 8
    head = _read_exact(f, chunk.chunk_start_offset, head_size)
    if head[0] != _OP_CHUNK:
        raise McapChunkError(f'no chunk record at byte {chunk.chunk_start_offset}')
    (length,) = struct.unpack_from('<Q', head, 1)
    c = _Cursor(head, 9)
    _, _, uncompressed_size, crc = c.take('QQQI')
    compression = c.string()
    compressed_size = c.u64()
    if (compression, compressed_size, uncompressed_size) != (
        chunk.compression,
        chunk.compressed_size,
        chunk.uncompressed_size,
    ) or head_size + compressed_size > 9 + length:
        raise McapChunkError(f'chunk at byte {chunk.chunk_start_offset} disagrees with its index')
    buf = np.zeros(uncompressed_size + PAD_BYTES, dtype=np.uint8)
    records = memoryview(buf)[:uncompressed_size]
    if compression == '':
        f.seek(chunk.chunk_start_offset + head_size)
        if f.readinto(records) != uncompressed_size:
            raise McapChunkError(f'file ends inside the chunk at byte {chunk.chunk_start_offset}')
    else:
        data = _read_exact(f, chunk.chunk_start_offset + head_size, compressed_size)
        try:
            out = _decompressor(compression)(data)
        except McapChunkError:
            raise
        except Exception as exc:  # noqa: BLE001 - each decompressor raises its own type
            raise McapChunkError(f'chunk does not decompress: {exc}') from None
        if len(out) != uncompressed_size:
            raise McapChunkError('decompressed chunk size differs from its record')
        records[:] = out
    if crc and zlib.crc32(records) != crc:
        raise McapChunkError('chunk CRC mismatch')
    return buf


def _index_offsets(f: BinaryIO, chunk: McapChunk) -> np.ndarray | None:
    """Record offsets (int64, sorted) of every message the chunk's message indexes list."""
    if not chunk.message_index_length:
        return None
    start = chunk.chunk_start_offset + chunk.chunk_length
    data = _read_exact(f, start, chunk.message_index_length)
    parts = []
    for op, begin, stop in _records(data, 0, len(data)):
        if op != _OP_MESSAGE_INDEX:
            continue
        c = _Cursor(data, begin, stop)
        c.u16()
        size = c.u32()
        if size % 16 or c.pos + size > stop:
            raise McapChunkError('message index entries not in (u64, u64) pairs')
        pairs = np.frombuffer(data, dtype='<u8', count=size // 8, offset=c.pos)
        parts.append(pairs[1::2].astype(np.int64))
    return np.sort(np.concatenate(parts)) if parts else None


def _walk(records: np.ndarray, start: int, end: int) -> list[int]:
    """Offsets of the message records in ``records[start:end]`` (every record parsed)."""
    return [pos - 9 for op, pos, _ in _records(records, start, end) if op == _OP_MESSAGE]


def _message_offsets(buf: np.ndarray, size: int, indexed: np.ndarray | None) -> np.ndarray:
    """Offsets of every message record in the chunk, from its index where that is complete.

    The indexed offsets are trusted only where they chain: each is a message record and the
    bytes between consecutive ones are whole records of other kinds (the schema and channel
    records at a chunk's start); otherwise the whole chunk is walked record by record.
    """
    records = buf[:size]
    if indexed is None or indexed.size == 0:
        return np.asarray(_walk(records, 0, size), dtype=np.int64)
    if indexed[0] < 0 or indexed[-1] + 9 > size or np.any(np.diff(indexed) <= 0):
        return np.asarray(_walk(records, 0, size), dtype=np.int64)
    if np.any(buf[indexed] != _OP_MESSAGE):
        return np.asarray(_walk(records, 0, size), dtype=np.int64)
    lengths = _u64_at(buf, indexed + 1)
    ends = indexed + 9 + lengths.astype(np.int64)
    if np.any(lengths < _MESSAGE_FIELDS) or ends[-1] > size or np.any(ends[:-1] > indexed[1:]):
        return np.asarray(_walk(records, 0, size), dtype=np.int64)
    gap_starts = np.concatenate(([0], ends))
    gap_ends = np.concatenate((indexed, [size]))
    for begin, stop in zip(*(a[gap_starts != gap_ends] for a in (gap_starts, gap_ends))):
        if _walk(records, int(begin), int(stop)):  # a message the index does not list
            return np.asarray(_walk(records, 0, size), dtype=np.int64)
    return indexed


def _u64_at(buf: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The little-endian uint64 at each byte index ``at`` of ``buf`` (unaligned reads)."""
    view = np.ndarray((buf.size - 7,), dtype='<u8', buffer=buf, offset=0, strides=(1,))
    return view[at]


def chunk_messages(f: BinaryIO, chunk: McapChunk, channel_ids: set[int]) -> ChunkMessages:
    """The messages of ``chunk`` on ``channel_ids`` that rosbags would yield, in its order.

    Raises
    ------
    McapChunkError
        The chunk or its records cannot be read exactly (the caller reads the bag with rosbags).
    """
    buf = _chunk_records(f, chunk)
    offsets = _message_offsets(buf, chunk.uncompressed_size, _index_offsets(f, chunk))
    if offsets.size:
        head = np.ndarray((buf.size - 1,), dtype='<u2', buffer=buf, offset=0, strides=(1,))
        channel = head[offsets + 9].astype(np.int64)
        log_time = _u64_at(buf, offsets + 15).astype(np.int64)
        size = _u64_at(buf, offsets + 1).astype(np.int64) - _MESSAGE_FIELDS
        if np.any(size < 0):
            raise McapChunkError('a message record shorter than its fixed fields')
    else:
        channel = log_time = size = np.zeros(0, dtype=np.int64)
    # rosbags: a wanted channel, the log time in the chunk's indexed range, stable by log time.
    keep = np.isin(channel, np.fromiter(channel_ids, dtype=np.int64, count=len(channel_ids)))
    keep &= (log_time >= chunk.message_start_time) & (log_time <= chunk.message_end_time)
    offsets, channel, log_time, size = offsets[keep], channel[keep], log_time[keep], size[keep]
    order = np.argsort(log_time, kind='stable')
    return ChunkMessages(
        buf, channel[order], log_time[order], offsets[order] + _MESSAGE_HEAD, size[order]
    )


def open_summary(path: Path) -> tuple[BinaryIO, McapSummary]:
    """The file at ``path`` opened for reading and its summary (the caller closes the file).

    Raises
    ------
    McapChunkError
        As :func:`read_summary`; an OSError is one too (rosbags then says what is wrong).
    """
    try:
        f = path.open('rb')
    except OSError as exc:
        raise McapChunkError(f'cannot open: {exc}') from None
    try:
        return f, read_summary(f)
    except BaseException:
        f.close()
        raise
