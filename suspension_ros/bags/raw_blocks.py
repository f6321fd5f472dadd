"""A bag's raw messages in blocks: many messages' bytes in one buffer, in the reader's order.

The readers of this package see a bag through rosbags' ``AnyReader.messages(connections)``: one
``(connection, log time, bytes)`` at a time, in log order. :func:`raw_blocks` yields the same
messages, in the same order, as :class:`RawBlock` s: the bytes of many messages in one numpy
buffer with their connection, log time, start and size as arrays, for the bulk decoder
(:mod:`suspension_ros.bags.fixed_layout`).

- A bag whose storage is one uncompressed-metadata MCAP file with chunk indexes is read chunk by
  chunk (:mod:`suspension_ros.bags.mcap_chunks`): one block per chunk, no Python per message.
- Any other bag (sqlite3, several storage files, per-message or per-file compression, an MCAP
  without index or with chunks overlapping in time) is read with rosbags, in blocks of
  :data:`BATCH_MESSAGES` messages. So is the rest of an MCAP bag from the first chunk the chunk
  reader cannot read exactly (damage, an unknown compression): rosbags is asked again from the
  start and the messages already yielded are skipped, so that damage is reported in rosbags'
  words, after the same count of messages, as before.

No rclpy here.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rosbags.highlevel import AnyReader

from suspension_ros.bags import mcap_chunks
from suspension_ros.bags.errors import BagError

__all__ = ['BATCH_MESSAGES', 'RawBlock', 'raw_blocks', 'raw_messages']

#: Messages per block read through rosbags (the bytes of about 0.2 MB for the loop's messages).
BATCH_MESSAGES = 1024


@dataclass(frozen=True)
class RawBlock:
    """Consecutive messages of a bag, in the reader's order, their bytes in one buffer.

    Attributes
    ----------
    buf : ndarray of uint8
        The messages' bytes (and others'), at least 8 bytes past the last message's start.
    connection : ndarray of int64, shape (n,)
        Index of each message's connection in the list given to :func:`raw_blocks`.
    log_ns : ndarray of int64, shape (n,)
        Log time of each message, ns.
    start, size : ndarray of int64, shape (n,)
        Where each message's bytes are in ``buf``, and how many.
    first_index : int
        How many messages of the bag (on those connections) came before this block.
    chunked : bool
        Whether the block is an MCAP chunk read by the chunk reader (else rosbags read it).
    """

    buf: np.ndarray
    connection: np.ndarray
    log_ns: np.ndarray
    start: np.ndarray
    size: np.ndarray
    first_index: int
    chunked: bool = False

    def __len__(self) -> int:
        return int(self.start.size)

    def data(self, i: int) -> bytes:
        """The bytes of message ``i`` of the block."""
        begin = int(self.start[i])
        return self.buf[begin : begin + int(self.size[i])].tobytes()


def raw_messages(
    path: Path, reader: AnyReader, connections: Sequence[Any]
) -> Iterator[tuple[Any, int, Any]]:
    """``reader.messages(connections)``, damage in the storage turned into one-line BagErrors."""
    count, last_ns = 0, None
    iterator = reader.messages(connections=connections)
    while True:
        try:
            item = next(iterator)
        except StopIteration:
            return
        except Exception as exc:  # noqa: BLE001 - as in opening.open_bag
            detail = ' '.join(str(exc).split()) or type(exc).__name__
            after = (
                f'after {count} messages (last logged at {last_ns} ns)'
                if count
                else 'at the first message'
            )
            raise BagError(
                f'{path}: the storage file is damaged: reading stopped {after}: '
                f'{type(exc).__name__}: {detail}; the messages after that point cannot be read '
                '(re-copy the bag from where it was recorded)'
            ) from None
        count += 1
        last_ns = item[1]
        yield item


def _single_mcap(path: Path) -> Path | None:
    """The bag's one MCAP storage file, if rosbags reads it as it is (else None)."""
    if path.is_file():
        return path if path.suffix == '.mcap' else None
    try:
        info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        files = list(info['relative_file_paths'])
        storage = info['storage_identifier']
        mode = str(info.get('compression_mode', '') or '').lower()
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return None
    if storage != 'mcap' or mode not in ('', 'none') or len(files) != 1:
        return None
    file = path / Path(str(files[0])).name
    return file if file.suffix == '.mcap' and file.is_file() else None


def _channel_connections(
    summary: mcap_chunks.McapSummary, connections: Sequence[Any]
) -> dict[int, int]:
    """MCAP channel id -> index of its connection in ``connections`` (topic, type, encoding)."""
    out = {}
    for cid, channel in summary.channels.items():
        for k, conn in enumerate(connections):
            encoding = getattr(conn.ext, 'serialization_format', 'cdr')
            if (channel.topic, channel.schema_name, channel.message_encoding) == (
                conn.topic,
                conn.msgtype,
                encoding,
            ):
                out[cid] = k
                break
    return out


def _mcap_blocks(file: Path, connections: Sequence[Any]) -> Iterator[RawBlock]:
    """One block per chunk that holds a wanted message (raises McapChunkError to hand over)."""
    f, summary = mcap_chunks.open_summary(file)
    with f:
        index_of = _channel_connections(summary, connections)
        # Each connection gets the messages rosbags counts for it (a channel matched otherwise
        # than rosbags matches it, a schemaless one, would show here).
        for k, conn in enumerate(connections):
            indexed = sum(
                chunk.channel_counts.get(cid, 0)
                for chunk in summary.chunks
                for cid, j in index_of.items()
                if j == k
            )
            if indexed != conn.msgcount:
                raise mcap_chunks.McapChunkError(
                    f'{conn.topic}: {indexed} messages indexed, the reader counts {conn.msgcount}'
                )
        chunks = mcap_chunks.sequential_chunks(summary.chunks, set(index_of))
        lookup = np.full(max(summary.channels, default=0) + 1, -1, dtype=np.int64)
        for cid, k in index_of.items():
            lookup[cid] = k
        done = 0
        for chunk in chunks:
            msgs = mcap_chunks.chunk_messages(f, chunk, set(index_of))
            if msgs.start.size == 0:
                continue
            yield RawBlock(
                msgs.buf, lookup[msgs.channel], msgs.log_time, msgs.start, msgs.size, done, True
            )
            done += int(msgs.start.size)


def _rosbags_blocks(
    path: Path, reader: AnyReader, connections: Sequence[Any], skip: int, batch: int
) -> Iterator[RawBlock]:
    """Blocks of ``batch`` messages from rosbags, the first ``skip`` messages left out."""
    index_of = {id(conn): k for k, conn in enumerate(connections)}
    conns: list[int] = []
    logs: list[int] = []
    datas: list[bytes] = []
    done = skip

    def block() -> RawBlock:
        sizes = np.fromiter((len(d) for d in datas), dtype=np.int64, count=len(datas))
        starts = np.concatenate(([0], np.cumsum(sizes[:-1]))).astype(np.int64)
        buf = np.frombuffer(b''.join(datas) + bytes(mcap_chunks.PAD_BYTES), dtype=np.uint8)
        return RawBlock(
            buf, np.asarray(conns, dtype=np.int64), np.asarray(logs, np.int64), starts, sizes, done
        )

    for i, (conn, log_ns, data) in enumerate(raw_messages(path, reader, connections)):
        if i < skip:
            continue
        conns.append(index_of[id(conn)])
        logs.append(int(log_ns))
        datas.append(bytes(data))
        if len(datas) >= batch:
            yield block()
            done += len(datas)
            conns, logs, datas = [], [], []
    if datas:
        yield block()


def raw_blocks(
    path: Path,
    reader: AnyReader,
    connections: Sequence[Any],
    *,
    batch_messages: int = BATCH_MESSAGES,
    chunked: bool = True,
) -> Iterator[RawBlock]:
    """The messages of ``connections`` in blocks, in ``reader.messages(connections)``'s order.

    Parameters
    ----------
    path : Path
        The bag (a folder or its storage file), as opened into ``reader``.
    reader : AnyReader
        The open bag.
    connections : sequence of rosbags Connection
        The connections to read (of ``reader``); :attr:`RawBlock.connection` indexes this.
    batch_messages : int
        Messages per block where rosbags reads the bag.
    chunked : bool
        Read a single MCAP file chunk by chunk (module docstring); False: always rosbags.

    Raises
    ------
    BagError
        Damage in the storage (as :func:`raw_messages` reports it).
    """
    done = 0
    file = _single_mcap(path) if chunked else None
    if file is not None:
        try:
            for block in _mcap_blocks(file, connections):
                yield block
                done += len(block)
            return
        except Exception:  # noqa: BLE001 - any trouble of the chunk reader: rosbags reads on
            pass
    yield from _rosbags_blocks(path, reader, connections, done, batch_messages)
