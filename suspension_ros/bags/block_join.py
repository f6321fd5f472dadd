"""The streaming join of the loop topics into rows, a block of messages at a time (numpy).

:class:`BlockJoiner` gives the rows :class:`~suspension_ros.bags.reader.StreamJoiner` gives for
the same messages in the same order, and the same counts (rows, dropped rows, skipped messages),
from whole :class:`~suspension_ros.bags.role_blocks.RoleBlock` s instead of one message at a
time. With each row it returns the index of the message after which StreamJoiner would have
released it, so that a caller cutting rows into chunks "once ``chunk_rows`` rows are waiting"
cuts them where the per-message loop does (:meth:`RowBlock.cut`).

Why the result is StreamJoiner's: within a topic only messages stamped above the topic's newest
are kept (the same running maximum); a plant state stamped t is decided once every other topic
has kept a stamp >= t, and by then each of them has delivered every message it will keep stamped
<= t, so the row depends only on the stamps: the exact join matches stamp t in every topic (in
the roles' order: a topic's message stays queued when an earlier topic lacks t, and counts as
dropped once a later plant state is decided), the held join takes each topic's newest message
stamped <= t. The one rule this does not reproduce is StreamJoiner's ``max_pending``: when more
plant states wait than that (a topic that stopped while the plant went on), StreamJoiner decides
the oldest with what it has, which depends on the order of arrival; :meth:`BlockJoiner.add`
raises :class:`UnjoinableBlock` instead and the caller joins the bag message by message. No rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from suspension_ros.bags.role_blocks import ROLE_ORDER, RoleBlock

__all__ = ['FINAL', 'BlockJoiner', 'RowBlock', 'UnjoinableBlock']

_PLANT = 'plant_state'
_NEVER = np.iinfo(np.int64).max
#: Stamp below every stamp a message can carry (int32 seconds): "no message kept yet".
_NONE = np.iinfo(np.int64).min
#: Release index of the rows decided when the bag has ended (:meth:`BlockJoiner.finish`).
FINAL = _NEVER


class UnjoinableBlock(Exception):
    """StreamJoiner would decide a plant state early here (``max_pending``): join per message."""


@dataclass(frozen=True)
class RowBlock:
    """Joined rows: stamps (n,), each role's values (n, channels), and when each was released.

    ``release[i]`` is the index (in the bag, from 0) of the message after which
    StreamJoiner would have returned row i (:data:`FINAL` for rows its ``finish`` returns).
    """

    stamps: np.ndarray
    values: dict[str, np.ndarray]
    release: np.ndarray

    def __len__(self) -> int:
        return int(self.stamps.size)

    @classmethod
    def empty(cls, widths: dict[str, int]) -> RowBlock:
        """No rows, ``widths[role]`` channels per role."""
        return cls(
            np.zeros(0, dtype=np.int64),
            {r: np.zeros((0, k)) for r, k in widths.items()},
            np.zeros(0, dtype=np.int64),
        )

    @classmethod
    def join(cls, parts: list[RowBlock]) -> RowBlock:
        """The rows of ``parts`` one after the other."""
        if len(parts) == 1:
            return parts[0]
        return cls(
            np.concatenate([p.stamps for p in parts]),
            {r: np.concatenate([p.values[r] for p in parts]) for r in parts[0].values},
            np.concatenate([p.release for p in parts]),
        )

    def take(self, rows: slice | np.ndarray) -> RowBlock:
        """The rows selected by ``rows``."""
        return RowBlock(
            self.stamps[rows], {r: v[rows] for r, v in self.values.items()}, self.release[rows]
        )

    def cut(self, chunk_rows: int) -> tuple[list[RowBlock], RowBlock]:
        """Chunks as the per-message loop feeds them, and the rows still waiting.

        The loop hands its rows on once ``chunk_rows`` are waiting after a message: every row
        released by that message goes with them.
        """
        out = []
        rest = self
        while len(rest) >= chunk_rows and rest.release[chunk_rows - 1] != FINAL:
            end = int(np.searchsorted(rest.release, rest.release[chunk_rows - 1], side='right'))
            out.append(rest.take(slice(0, end)))
            rest = rest.take(slice(end, None))
        return out, rest


class BlockJoiner:
    """StreamJoiner's join for blocks of messages (module docstring).

    Parameters
    ----------
    mode : {'exact', 'hold'}
        As for StreamJoiner.
    widths : dict of str to int
        Channels per role in :attr:`RoleBlock.values` (as fed to :meth:`add`).
    max_pending : int
        StreamJoiner's ``max_pending``: beyond it, :class:`UnjoinableBlock`.
    """

    def __init__(self, mode: str, widths: dict[str, int], max_pending: int = 10_000) -> None:
        if mode not in ('exact', 'hold'):
            raise ValueError(f"BlockJoiner: mode must be 'exact' or 'hold', got {mode!r}")
        self.mode = mode
        self.max_pending = max_pending
        self.widths = dict(widths)
        self._others = [r for r in ROLE_ORDER if r != _PLANT]
        # Per role: messages kept and not yet taken (stamps, values); the plant's are the
        # undecided plant states.
        self._stamps = {r: np.zeros(0, dtype=np.int64) for r in ROLE_ORDER}
        self._values = {r: np.zeros((0, widths[r])) for r in ROLE_ORDER}
        self._last = dict.fromkeys(ROLE_ORDER, _NONE)
        self._held: dict[str, tuple[int, np.ndarray] | None] = dict.fromkeys(ROLE_ORDER)
        self.rows = 0
        self.dropped_rows = 0
        self.skipped_messages = 0

    def add(self, block: RoleBlock, values: dict[str, np.ndarray]) -> RowBlock:
        """The rows StreamJoiner releases while it is fed ``block``'s messages.

        ``values`` are the block's values per role (``block.values``, or with more columns).

        Raises
        ------
        UnjoinableBlock
            StreamJoiner would have decided a plant state by ``max_pending`` here.
        """
        index = block.first_index + np.arange(len(block), dtype=np.int64)
        kept: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        last_before = dict(self._last)
        for i, role in enumerate(ROLE_ORDER):
            at = np.flatnonzero(block.role == i)
            stamps = block.stamps[at]
            previous = np.maximum.accumulate(np.concatenate(([self._last[role]], stamps)))[:-1]
            keep = stamps > previous  # not above the topic's newest: a duplicate or late message
            self.skipped_messages += int(at.size - np.count_nonzero(keep))
            kept[role] = (stamps[keep], index[at][keep], values[role][keep])
            if np.any(keep):
                self._last[role] = int(kept[role][0][-1])
        new_plant, arrived, new_values = kept[_PLANT]
        carried = self._stamps[_PLANT].size
        plant = np.concatenate((self._stamps[_PLANT], new_plant))
        plant_values = np.concatenate((self._values[_PLANT], new_values))
        # When each plant state can be decided: it has arrived and every other topic has kept a
        # stamp >= it; in order (the queue is first in, first out).
        ready = np.concatenate((np.full(carried, -1, dtype=np.int64), arrived))
        for role in self._others:
            stamps, at, _ = kept[role]
            when = np.full(plant.size, _NEVER, dtype=np.int64)
            if stamps.size:
                j = np.searchsorted(stamps, plant, side='left')
                when[j < stamps.size] = at[j[j < stamps.size]]
            when[last_before[role] >= plant] = -1
            ready = np.maximum(ready, when)
        release = np.maximum.accumulate(ready) if ready.size else ready
        decided = int(np.searchsorted(release, _NEVER, side='left'))
        if arrived.size:
            # StreamJoiner decides the oldest plant state early when more than max_pending wait.
            waiting = (
                carried
                + np.arange(1, arrived.size + 1)
                - np.searchsorted(release[:decided], arrived, side='left')
            )
            if int(waiting.max()) > self.max_pending:
                raise UnjoinableBlock(
                    f'more than {self.max_pending} plant states wait for another topic'
                )
        for role in self._others:
            stamps, _, vals = kept[role]
            self._stamps[role] = np.concatenate((self._stamps[role], stamps))
            self._values[role] = np.concatenate((self._values[role], vals))
        self._stamps[_PLANT], self._values[_PLANT] = plant[decided:], plant_values[decided:]
        return self._decide(plant[:decided], plant_values[:decided], release[:decided])

    def finish(self) -> RowBlock:
        """Decide every waiting plant state (the bag has ended); their release is FINAL."""
        plant, values = self._stamps[_PLANT], self._values[_PLANT]
        self._stamps[_PLANT] = plant[:0]
        self._values[_PLANT] = values[:0]
        return self._decide(plant, values, np.full(plant.size, FINAL, dtype=np.int64))

    def _decide(
        self, plant: np.ndarray, plant_values: np.ndarray, release: np.ndarray
    ) -> RowBlock:
        """The rows of the plant states ``plant`` (decided, in order), the queues taken from."""
        if plant.size == 0:
            return RowBlock.empty(self.widths)
        last = plant[-1]
        complete = np.ones(plant.size, dtype=bool)
        out = {_PLANT: plant_values}
        for role in self._others:
            stamps, values = self._stamps[role], self._values[role]
            if self.mode == 'exact':
                j = np.searchsorted(stamps, plant, side='left')
                jj = np.minimum(j, max(stamps.size - 1, 0))
                has = np.zeros(plant.size, dtype=bool)
                if stamps.size:
                    has = (j < stamps.size) & (stamps[jj] == plant)
                matched = has & complete  # a row that died at an earlier topic takes nothing
                # Messages stamped below the last decided plant state were taken or dropped.
                below = int(np.count_nonzero(stamps < last))
                self.dropped_rows += below - int(np.count_nonzero(matched[:-1]))
                stay = stamps >= last
                if matched[-1]:
                    stay[jj[-1]] = False
                out[role] = values[jj] if stamps.size else np.zeros((plant.size, values.shape[1]))
                complete &= has
            else:
                j = np.searchsorted(stamps, plant, side='right') - 1
                rows = np.zeros((plant.size, values.shape[1]))
                rows[j >= 0] = values[j[j >= 0]]
                held = self._held[role]
                if held is not None:
                    rows[j < 0] = held[1]
                else:
                    complete &= j >= 0
                out[role] = rows
                stay = stamps > last
                if j[-1] >= 0:
                    self._held[role] = (int(stamps[j[-1]]), values[j[-1]])
            self._stamps[role], self._values[role] = stamps[stay], values[stay]
        n = int(np.count_nonzero(complete))
        self.rows += n
        self.dropped_rows += plant.size - n
        values = {r: v[complete] for r, v in out.items()}
        return RowBlock(plant[complete], values, release[complete])
