"""Analysis of a vehicle body's ``body/state`` in one streaming pass (:func:`analyze_body`).

The body's heave, pitch and roll at the CG are read message by message
(:class:`~suspension_ros.bags.vehicle_reader.BodyStateStream`) and fed in chunks to
:class:`~suspension_ros.metrics.vehicle_body.BodyMetricsAccumulator`, so memory is bounded
whatever the bag's length; the record kept for the plots is the whole run or, when asked, its
first ``keep_s`` seconds. Rows with a non-finite value are left out and reported, as the quarter
car's are; message loss is counted from the header stamps with the quarter car's rules.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from suspension_ros.analysis.bag_analysis import no_finite_rows_error, reading_notes
from suspension_ros.analysis.streaming import CHUNK_ROWS
from suspension_ros.bags.loss import LossCounter, TopicLoss, finish
from suspension_ros.bags.reader import JOIN_PROBE_MESSAGES
from suspension_ros.bags.vehicle_reader import BodyStateStream, body_channel_sources
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.plant.body_record import BODY_CHANNELS, BodyRecord
from suspension_ros.core.units import NS_PER_S
from suspension_ros.metrics.finite import NonFinite, NonFiniteTracker
from suspension_ros.metrics.registry import MetricValue
from suspension_ros.metrics.vehicle_body import BodyMetricsAccumulator

__all__ = ['BODY_ROLE', 'BodyAnalysis', 'analyze_body', 'probe_body_period']

#: Role of the body state in the loss figures (the corners' roles are the quarter car's).
BODY_ROLE = 'body_state'


@dataclass
class BodyAnalysis:
    """The analysis of a vehicle bag's body.

    Attributes
    ----------
    metrics : dict of str to value
        Registry ``BODY_METRICS`` key -> number or text.
    loss : dict of str to TopicLoss
        ``{'body_state': ...}``.
    record : BodyRecord
        The finite rows read, whole or the first ``keep_s``: what the plots show.
    info : dict of str to value
        How it was read: topic, lockstep, period_s, rows, nonfinite_rows, streamed, namespace.
    notes : list of str
        Things the user should know (padded messages, non-finite samples).
    nonfinite : list of NonFinite
        Per channel, the NaN or infinite samples found (their rows are not in the metrics).
    sources : dict of str to str
        Channel -> ``'<topic> <field>'`` it was read from.
    """

    metrics: dict[str, MetricValue]
    loss: dict[str, TopicLoss]
    record: BodyRecord
    info: dict[str, MetricValue] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    nonfinite: list[NonFinite] = field(default_factory=list)
    sources: dict[str, str] = field(default_factory=dict)


def probe_body_period(
    stream: BodyStateStream, probe_messages: int = JOIN_PROBE_MESSAGES
) -> tuple[bool, int]:
    """(lock-step?, sample period in ns) from the first ``probe_messages`` body states.

    Lock-step when every probed stamp is a whole multiple of the median step (the plant stamps
    step k with k * dt exactly); the period is then that median (dt, whatever was lost), else the
    mean step (node clocks jitter: the rate), as the quarter car's probe does.

    Raises
    ------
    SuspensionError
        Fewer than two distinct stamps, or stamps that do not advance.
    """
    stamps = []
    for i, (stamp_ns, _) in enumerate(stream.messages()):
        if i >= probe_messages:
            break
        stamps.append(stamp_ns)
    distinct = np.unique(np.asarray(stamps, dtype=np.int64))
    if distinct.size < 2:
        raise SuspensionError(
            f'{stream.path}: topic {stream.topic} has fewer than 2 distinct stamps; '
            'nothing to analyse'
        )
    median = int(np.median(np.diff(distinct)))
    if median > 0 and not np.any(distinct % median):
        return True, median
    return False, int(round((distinct[-1] - distinct[0]) / (distinct.size - 1)))


#: Below every stamp a message can carry: no message kept yet.
_NONE = np.iinfo(np.int64).min


class _Rows:
    """Rows of the body state gathered into chunks (time_s and every body channel).

    Lists of the messages read one by one, or arrays of those read in blocks.
    """

    def __init__(self) -> None:
        self.stamps: list[int] | np.ndarray = []
        self.values: list[tuple[float, ...]] | np.ndarray = []

    def chunk(self) -> dict[str, np.ndarray]:
        columns = np.array(self.values, dtype=float).reshape(len(self.values), len(BODY_CHANNELS))
        out = {'time_s': np.array(self.stamps, dtype=np.int64) / NS_PER_S}
        out.update({name: columns[:, i].copy() for i, name in enumerate(BODY_CHANNELS)})
        self.stamps, self.values = [], []
        return out


def analyze_body(
    path: str | Path,
    topic: str,
    *,
    namespace: str = '/',
    keep_s: float | None = None,
    streamed: bool = False,
    integration_time_s: float = 1.0,
    chunk_rows: int = CHUNK_ROWS,
    bulk: bool = True,
) -> BodyAnalysis:
    """Analyse a vehicle bag's body state: every ``BODY_METRICS`` entry, its loss, notes.

    Parameters
    ----------
    path : str or Path
        The bag.
    topic : str
        The body state topic (``'/body/state'``).
    namespace : str
        The vehicle's namespace, for ``info`` (``'/'`` for the root).
    keep_s : float, optional
        Keep only the finite rows of the first ``keep_s`` seconds (of samples) for the plots
        (None: all).
    streamed : bool
        Recorded in ``info['streamed']`` (the caller's choice of bounded memory).
    integration_time_s : float
        MTVV window of the heave, s.
    chunk_rows : int
        Rows handed to the accumulators at a time.
    bulk : bool
        Decode fixed-layout messages in bulk (:meth:`BodyStateStream.blocks`; the same rows in
        the same chunks); False: every message by itself.

    Raises
    ------
    BagError
        The bag or the topic cannot be read.
    SuspensionError
        No finite row, or stamps that do not advance.
    ValueError
        Fewer rows than the metrics need.
    """
    with BodyStateStream(path, topic) as stream:
        lockstep, period_ns = probe_body_period(stream)
        if period_ns <= 0:
            raise SuspensionError(f'{path}: the {topic} stamps do not advance')
        acc = BodyMetricsAccumulator(NS_PER_S / period_ns, integration_time_s)
        keep_rows = None if keep_s is None else max(1, int(round(keep_s * NS_PER_S / period_ns)))
        counter = LossCounter(topic, period_ns, lockstep)
        finite = NonFiniteTracker(['time_s', *BODY_CHANNELS])
        kept: list[dict[str, np.ndarray]] = []
        kept_rows = 0
        rows = _Rows()
        last: int | None = None
        total = 0

        def feed() -> None:
            nonlocal kept_rows
            chunk = finite.filter(rows.chunk())
            size = chunk['time_s'].size
            if size == 0:
                return
            acc.add(chunk)
            room = size if keep_rows is None else max(0, keep_rows - kept_rows)
            if room:
                kept.append({k: v[:room] for k, v in chunk.items()})
                kept_rows += min(room, size)

        if bulk:
            waiting_stamps = np.zeros(0, dtype=np.int64)
            waiting = np.zeros((0, len(BODY_CHANNELS)))
            for stamps, values in stream.blocks():
                counter.add_many(stamps)
                # A duplicate or late message: the first of a stamp is kept (loss says).
                newest = np.maximum.accumulate(
                    np.concatenate(([_NONE if last is None else last], stamps))
                )
                keep = stamps > newest[:-1]
                if np.any(keep):
                    last = int(stamps[keep][-1])
                waiting_stamps = np.concatenate((waiting_stamps, stamps[keep]))
                waiting = np.concatenate((waiting, values[keep]))
                total += int(np.count_nonzero(keep))
                while waiting_stamps.size >= chunk_rows:
                    rows.stamps, rows.values = waiting_stamps[:chunk_rows], waiting[:chunk_rows]
                    feed()
                    waiting_stamps, waiting = waiting_stamps[chunk_rows:], waiting[chunk_rows:]
            rows.stamps, rows.values = waiting_stamps, waiting
        else:
            for stamp_ns, values in stream.messages():
                counter.add(stamp_ns)
                if last is not None and stamp_ns <= last:
                    continue  # a duplicate or late message: the first of a stamp is kept
                last = stamp_ns
                rows.stamps.append(stamp_ns)
                rows.values.append(values)
                total += 1
                if len(rows.stamps) >= chunk_rows:
                    feed()
        if len(rows.stamps):
            feed()
        sources = body_channel_sources(topic)
        if acc.n == 0 and finite.findings():
            raise no_finite_rows_error(path, finite.findings(), sources)
        if acc.n == 0:
            raise SuspensionError(f'{path}: topic {topic} has no messages; nothing to analyse')
        metrics = acc.result()
        padded = stream.padded_messages
    parts = kept or [{name: np.zeros(0) for name in ('time_s', *BODY_CHANNELS)}]
    record = BodyRecord.from_channels(
        {name: np.concatenate([p[name] for p in parts]) for name in ('time_s', *BODY_CHANNELS)},
        label=str(path),
    )
    info: dict[str, MetricValue] = {
        'topic': topic,
        'lockstep': lockstep,
        'period_s': period_ns / NS_PER_S,
        'rows': acc.n,
        'nonfinite_rows': finite.dropped_rows,
        'streamed': streamed,
        'namespace': namespace,
    }
    notes = reading_notes(0, padded, finite.findings(), sources, finite.dropped_rows, total)
    return BodyAnalysis(
        metrics,
        finish({BODY_ROLE: counter}),
        record,
        info,
        notes,
        finite.findings(),
        sources,
    )
