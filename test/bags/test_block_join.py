"""The block join gives StreamJoiner's rows, counts and release points; add_many is add.

Random message streams with lost, repeated, reordered and lagging messages, cut into random
blocks, are joined both ways and compared row for row; the release point of each row (the message
after which StreamJoiner returned it) decides where the streaming analysis cuts its chunks.
"""

from __future__ import annotations

import numpy as np
import pytest

from suspension_ros.bags.block_join import FINAL, BlockJoiner, RowBlock, UnjoinableBlock
from suspension_ros.bags.loss import RECENT_STAMPS, LossCounter
from suspension_ros.bags.reader import StreamJoiner
from suspension_ros.bags.role_blocks import ROLE_ORDER, RoleBlock

DT = 1_000_000
WIDTHS = dict.fromkeys(ROLE_ORDER, 2)

Message = tuple[str, int, tuple[float, float]]


def _stream(
    rng: np.random.Generator,
    steps: int,
    mode: str,
    *,
    drop: float = 0.02,
    repeat: float = 0.02,
    shuffle: float = 0.3,
    max_lag: int = 20,
    stop_at: dict[str, int] | None = None,
) -> list[Message]:
    """Messages of every role in arrival order; each value is unique (its message number)."""
    events = []
    for role in ROLE_ORDER:
        lag = 0 if role == 'plant_state' else int(rng.integers(0, max_lag + 1))
        offset = 0 if mode == 'exact' or role == 'plant_state' else int(rng.integers(1, DT))
        for k in range(steps):
            if stop_at and k >= stop_at.get(role, steps):
                break
            if rng.random() < drop:
                continue
            jitter = 0 if mode == 'exact' else int(rng.integers(0, DT // 10))
            stamp = k * DT + offset + jitter
            key = k + lag + shuffle * rng.standard_normal()
            events.append((key, role, stamp))
            if rng.random() < repeat:
                events.append((key + abs(rng.standard_normal()), role, stamp))
    events.sort(key=lambda e: e[0])
    return [(role, stamp, (float(i), -float(i))) for i, (_, role, stamp) in enumerate(events)]


def _per_message(
    messages: list[Message], mode: str, max_pending: int
) -> tuple[StreamJoiner, list, list[int]]:
    joiner = StreamJoiner(mode, max_pending)
    rows, release = [], []
    for i, (role, stamp, values) in enumerate(messages):
        out = joiner.add(role, stamp, values)
        rows += out
        release += [i] * len(out)
    out = joiner.finish()
    return joiner, rows + out, release + [FINAL] * len(out)


def _blocks(messages: list[Message], cuts: list[int]) -> list[RoleBlock]:
    blocks = []
    for begin, end in zip([0, *cuts], [*cuts, len(messages)]):
        part = messages[begin:end]
        role = np.asarray([ROLE_ORDER.index(r) for r, _, _ in part], dtype=np.int64)
        stamps = np.asarray([s for _, s, _ in part], dtype=np.int64)
        values = {
            r: np.asarray([v for rr, _, v in part if rr == r], dtype=float).reshape(-1, 2)
            for r in ROLE_ORDER
        }
        blocks.append(RoleBlock(begin, role, stamps, values, {}, np.zeros(len(part), bool)))
    return blocks


def _in_blocks(
    messages: list[Message], mode: str, max_pending: int, cuts: list[int]
) -> tuple[BlockJoiner, RowBlock]:
    joiner = BlockJoiner(mode, WIDTHS, max_pending)
    parts = [joiner.add(block, block.values) for block in _blocks(messages, cuts)]
    return joiner, RowBlock.join([*parts, joiner.finish()])


def _cuts(rng: np.random.Generator, n: int) -> list[int]:
    count = int(rng.integers(0, 12))
    return sorted({int(c) for c in rng.integers(1, max(n, 2), size=count)})


def _assert_same(messages: list[Message], mode: str, cuts: list[int], max_pending: int) -> None:
    want_joiner, want_rows, want_release = _per_message(messages, mode, max_pending)
    joiner, got = _in_blocks(messages, mode, max_pending, cuts)
    assert got.stamps.tolist() == [s for s, _ in want_rows]
    for role in ROLE_ORDER:
        assert [tuple(v) for v in got.values[role].tolist()] == [r[role] for _, r in want_rows]
    assert got.release.tolist() == want_release
    assert (joiner.rows, joiner.dropped_rows, joiner.skipped_messages) == (
        want_joiner.rows,
        want_joiner.dropped_rows,
        want_joiner.skipped_messages,
    )


@pytest.mark.parametrize('mode', ['exact', 'hold'])
@pytest.mark.parametrize('seed', range(12))
def test_block_join_equals_the_stream_joiner(mode: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    shuffle = [0.0, 0.3, 1.5][seed % 3]
    messages = _stream(rng, 300, mode, shuffle=shuffle, drop=0.05 * (seed % 2))
    _assert_same(messages, mode, _cuts(rng, len(messages)), max_pending=10_000)
    _assert_same(messages, mode, [], max_pending=10_000)  # one block
    _assert_same(messages, mode, list(range(1, len(messages))), max_pending=10_000)  # 1 each


@pytest.mark.parametrize('mode', ['exact', 'hold'])
def test_a_topic_that_stops_early_or_starts_late(mode: str) -> None:
    rng = np.random.default_rng(7)
    messages = _stream(rng, 200, mode, stop_at={'command': 120}, max_lag=3)
    _assert_same(messages, mode, _cuts(rng, len(messages)), max_pending=10_000)
    late = [m for m in _stream(rng, 200, mode) if not (m[0] == 'road' and m[1] < 50 * DT)]
    _assert_same(late, mode, _cuts(rng, len(late)), max_pending=10_000)


def test_more_waiting_plant_states_than_max_pending_is_refused() -> None:
    """StreamJoiner would decide early there (what it has depends on the arrival order)."""
    rng = np.random.default_rng(3)
    messages = _stream(rng, 200, 'exact', stop_at={'command': 50}, max_lag=2)
    with pytest.raises(UnjoinableBlock):
        _in_blocks(messages, 'exact', 20, _cuts(rng, len(messages)))
    # The same bag within the limit joins as StreamJoiner does.
    _assert_same(messages, 'exact', _cuts(rng, len(messages)), max_pending=10_000)


def test_cut_hands_on_the_rows_where_the_per_message_loop_does() -> None:
    # Held rows: a lagging topic's message after a few lost ones releases several rows at once.
    rng = np.random.default_rng(11)
    messages = _stream(rng, 400, 'hold', drop=0.2, max_lag=25)
    chunk_rows = 16
    # The streaming loop: after each message, once chunk_rows rows wait, all of them go.
    joiner, sizes, waiting = StreamJoiner('hold'), [], 0
    for role, stamp, values in messages:
        waiting += len(joiner.add(role, stamp, values))
        if waiting >= chunk_rows:
            sizes.append(waiting)
            waiting = 0
    sizes.append(waiting + len(joiner.finish()))
    assert max(sizes) > chunk_rows  # some messages released several rows
    block_joiner = BlockJoiner('hold', WIDTHS)
    got, rest = [], RowBlock.empty(WIDTHS)
    for block in _blocks(messages, _cuts(rng, len(messages))):
        chunks, rest = RowBlock.join([rest, block_joiner.add(block, block.values)]).cut(chunk_rows)
        got += [len(c) for c in chunks]
    got.append(len(RowBlock.join([rest, block_joiner.finish()])))
    assert got == sizes


# -- loss counting in blocks ---------------------------------------------------------------------


def _loss_stamps(rng: np.random.Generator, lockstep: bool) -> np.ndarray:
    k = np.arange(3000)
    stamps = k * DT
    if not lockstep:
        stamps = stamps + rng.integers(0, DT // 5, size=k.size)
    keep = rng.random(k.size) > 0.03
    stamps = stamps[keep]
    stamps[rng.integers(0, stamps.size, 5)] += 7  # off the grid
    repeat = rng.integers(0, stamps.size, 20)
    stamps = np.insert(stamps, repeat, stamps[repeat])  # duplicates
    swap = rng.integers(1, stamps.size, 10)
    stamps[swap], stamps[swap - 1] = stamps[swap - 1], stamps[swap].copy()  # disorder
    old = rng.integers(RECENT_STAMPS + 10, stamps.size, 3)
    stamps = np.insert(stamps, old, stamps[old - RECENT_STAMPS - 5])  # beyond the ring
    return stamps


@pytest.mark.parametrize('lockstep', [True, False])
@pytest.mark.parametrize('seed', range(4))
def test_add_many_counts_as_add(lockstep: bool, seed: int) -> None:
    rng = np.random.default_rng(seed)
    stamps = _loss_stamps(rng, lockstep)
    one = LossCounter('/t', DT, lockstep)
    for s in stamps.tolist():
        one.add(s)
    many = LossCounter('/t', DT, lockstep)
    cuts = _cuts(rng, stamps.size) + [100, 101, 2500]
    for part in np.split(stamps, sorted(set(cuts))):
        many.add_many(part)
    assert many.result() == one.result()
    assert one.result().duplicates > 0 and one.result().out_of_order > 0 and one.result().gaps > 0
    # Clean blocks, the fast path only, give the same as well.
    clean = np.arange(0, 5000 * DT, DT)[rng.random(5000) > 0.01]
    a, b = LossCounter('/t', DT, lockstep), LossCounter('/t', DT, lockstep)
    for s in clean.tolist():
        a.add(s)
    for part in np.array_split(clean, 7):
        b.add_many(part)
    b.add(int(clean[-3]))  # a duplicate after the fast path: the ring knows the tail
    a.add(int(clean[-3]))
    assert a.result() == b.result() and a.result().duplicates == 1
