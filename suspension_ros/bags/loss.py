"""Message loss accounting per topic from header stamps: count, gaps, duplicates, disorder.

Two rules, chosen per bag:

- **Lock-step** (``lockstep=True``): every message of step k is stamped exactly ``k * dt``. A
  stamp that is not a multiple of the period is ``off_grid``; ``missing`` is exact: the steps k
  in the bag's range ``[k_first, k_last]`` (over all topics, so a topic that stops early or starts
  late counts too) that the topic never carries; a ``gap`` is a run of consecutive missing k.
- **Real time** (``lockstep=False``): stamps are node clock times with jitter. A ``gap`` is a
  step between consecutive distinct stamps (in stamp order) longer than ``GAP_TOLERANCE`` (1.5)
  nominal periods; ``missing`` is the estimate ``round(step / period) - 1`` summed over gaps.

In both: a ``duplicate`` is a stamp the topic already carried (within the last
``RECENT_STAMPS`` distinct stamps: duplicates are republished messages, close in time), an
``out_of_order`` message is stamped earlier than one that arrived before it (not a duplicate).

State per topic is bounded (a few integers and a ring of recent stamps), so the accounting runs
alongside the streaming analysis of an hour-long bag. Gaps are counted on arrival: a late
message that fills a hole counts as out of order, and in lock-step ``missing`` (exact, from the
count of distinct stamps) is right even then while ``gaps`` may count the filled hole.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass

import numpy as np

__all__ = [
    'GAP_TOLERANCE',
    'RECENT_STAMPS',
    'LossCounter',
    'TopicLoss',
    'account_loss',
    'finish',
    'has_loss',
]

#: Real-time bags: a step between stamps longer than this many nominal periods is a gap.
GAP_TOLERANCE = 1.5

#: Distinct stamps remembered per topic to recognise duplicates.
RECENT_STAMPS = 1024


@dataclass(frozen=True)
class TopicLoss:
    """Loss figures of one topic (see the module docstring for the rules)."""

    topic: str
    count: int
    duplicates: int
    out_of_order: int
    gaps: int
    missing: int
    off_grid: int
    first_stamp_ns: int | None
    last_stamp_ns: int | None

    @property
    def lost_any(self) -> bool:
        """True when the topic has any gap, missing step, duplicate, disorder or off-grid stamp."""
        return bool(
            self.duplicates or self.out_of_order or self.gaps or self.missing or self.off_grid
        )

    def as_dict(self) -> dict[str, int | str | None]:
        return asdict(self)


class LossCounter:
    """Streaming loss accounting of one topic: :meth:`add` each stamp in arrival order.

    Parameters
    ----------
    topic : str
        Topic name (for the report).
    period_ns : int
        Nominal period (lock-step: the step dt), ns, > 0.
    lockstep : bool
        Lock-step rule (exact) or real-time rule (tolerance), see the module docstring.
    """

    def __init__(self, topic: str, period_ns: int, lockstep: bool) -> None:
        if period_ns <= 0:
            raise ValueError(f'LossCounter({topic}): period_ns must be > 0 ns, got {period_ns}')
        self.topic = topic
        self.period_ns = int(period_ns)
        self.lockstep = lockstep
        self.count = 0
        self.duplicates = 0
        self.out_of_order = 0
        self.off_grid = 0
        self.gaps = 0
        self.missing_estimate = 0
        self.distinct = 0
        self.first: int | None = None
        self.last: int | None = None
        self._max: int | None = None
        self._recent: deque[int] = deque(maxlen=RECENT_STAMPS)
        self._recent_set: set[int] = set()
        # Stamps added by add_many after those of _recent, not yet in it (it is built when add
        # needs it: an in-order block never looks at it).
        self._recent_tail = np.zeros(0, dtype=np.int64)

    def _settle_recent(self) -> None:
        """Move the stamps :meth:`add_many` kept aside into the ring of recent stamps."""
        if self._recent_tail.size:
            recent = list(self._recent) + self._recent_tail.tolist()
            self._recent = deque(recent[-RECENT_STAMPS:], maxlen=RECENT_STAMPS)
            self._recent_set = set(self._recent)
            self._recent_tail = self._recent_tail[:0]

    def add_many(self, stamps_ns: np.ndarray) -> None:
        """:meth:`add` of each stamp of ``stamps_ns`` (int64, arrival order), with the same result.

        A block whose stamps rise strictly from above every stamp seen so far (the usual case:
        no duplicate, nothing out of order) is counted with numpy; any other goes through
        :meth:`add` one stamp at a time.
        """
        stamps = np.asarray(stamps_ns, dtype=np.int64)
        if stamps.size == 0:
            return
        if (self._max is not None and stamps[0] <= self._max) or np.any(np.diff(stamps) <= 0):
            for stamp in stamps.tolist():
                self.add(stamp)
            return
        n = int(stamps.size)
        self.count += n
        self.distinct += n
        if self.lockstep:
            self.off_grid += int(np.count_nonzero(stamps % self.period_ns))
        first, last = int(stamps[0]), int(stamps[-1])
        self.first = first if self.first is None else min(self.first, first)
        self.last = last if self.last is None else max(self.last, last)
        steps = np.diff(stamps) if self._max is None else np.diff(stamps, prepend=self._max)
        if self.lockstep:
            self.gaps += int(np.count_nonzero(steps > self.period_ns))
        else:
            long = steps[steps > GAP_TOLERANCE * self.period_ns]
            self.gaps += int(long.size)
            # round() of Python and np.rint both round half to even.
            missing = np.maximum(1, np.rint(long / self.period_ns).astype(np.int64) - 1)
            self.missing_estimate += int(missing.sum())
        self._max = last
        self._recent_tail = np.concatenate((self._recent_tail, stamps))[-RECENT_STAMPS:]

    def add(self, stamp_ns: int) -> None:
        self._settle_recent()
        self.count += 1
        if stamp_ns in self._recent_set:
            self.duplicates += 1
            return
        if len(self._recent) == self._recent.maxlen:
            self._recent_set.discard(self._recent[0])
        self._recent.append(stamp_ns)
        self._recent_set.add(stamp_ns)
        self.distinct += 1
        if self.lockstep and stamp_ns % self.period_ns:
            self.off_grid += 1
        self.first = stamp_ns if self.first is None else min(self.first, stamp_ns)
        self.last = stamp_ns if self.last is None else max(self.last, stamp_ns)
        if self._max is not None and stamp_ns < self._max:
            self.out_of_order += 1
            return
        if self._max is not None:
            step = stamp_ns - self._max
            if self.lockstep:
                # Missing k between the previous stamp and this one: a gap of step/dt - 1 steps.
                if step > self.period_ns:
                    self.gaps += 1
            elif step > GAP_TOLERANCE * self.period_ns:
                self.gaps += 1
                self.missing_estimate += max(1, round(step / self.period_ns) - 1)
        self._max = stamp_ns

    def result(self, range_ns: tuple[int, int] | None = None) -> TopicLoss:
        """The topic's figures; ``range_ns`` = (first, last) stamp of the whole bag (lock-step).

        In lock-step, steps missing before this topic's first or after its last stamp (within the
        bag's range) are added to ``missing`` and each such end counts as one gap.
        """
        gaps, missing = self.gaps, self.missing_estimate
        if self.lockstep and self.first is not None and self.last is not None:
            lo, hi = range_ns if range_ns is not None else (self.first, self.last)
            lo, hi = min(lo, self.first), max(hi, self.last)
            steps = (hi - lo) // self.period_ns + 1
            on_grid = self.distinct - self.off_grid
            missing = max(0, steps - on_grid)
            gaps += (self.first > lo) + (self.last < hi)
        return TopicLoss(
            topic=self.topic,
            count=self.count,
            duplicates=self.duplicates,
            out_of_order=self.out_of_order,
            gaps=gaps,
            missing=missing,
            off_grid=self.off_grid,
            first_stamp_ns=self.first,
            last_stamp_ns=self.last,
        )


def account_loss(
    stamps_by_topic: Mapping[str, Iterable[int]], period_ns: int, lockstep: bool
) -> dict[str, TopicLoss]:
    """Loss figures per topic from its header stamps in arrival order (ns).

    Parameters
    ----------
    stamps_by_topic : mapping of str to iterable of int
        Topic (or role) -> stamps, ns, in the order the messages were recorded.
    period_ns : int
        Nominal period, ns (lock-step: dt).
    lockstep : bool
        Exact lock-step rule or real-time tolerance rule.
    """
    counters = {topic: LossCounter(topic, period_ns, lockstep) for topic in stamps_by_topic}
    for topic, stamps in stamps_by_topic.items():
        add = counters[topic].add
        for s in stamps:
            add(int(s))
    return finish(counters)


def finish(counters: Mapping[str, LossCounter]) -> dict[str, TopicLoss]:
    """Results of several counters of one bag, the lock-step range taken over all of them."""
    firsts = [c.first for c in counters.values() if c.first is not None]
    lasts = [c.last for c in counters.values() if c.last is not None]
    span = (min(firsts), max(lasts)) if firsts else None
    return {name: c.result(span) for name, c in counters.items()}


def has_loss(loss: Mapping[str, TopicLoss]) -> bool:
    """True when any topic lost, duplicated or reordered anything."""
    return any(t.lost_any for t in loss.values())
