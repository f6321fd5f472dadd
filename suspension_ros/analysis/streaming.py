"""Analysis of a bag in one streaming pass, in bounded memory (:func:`analyze_bag_streaming`).

The accumulators of :func:`~suspension_ros.metrics.ride.full_metrics` (ISO 2631 meter, road
holding, actuator, Welch sums) are fed chunk by chunk; the transient metrics are computed on a
bounded window around the road event (:class:`TransientWindow`). Every rule that is not an
accumulation (the minimum length, the flow channel, the spectral entries, the entry keys) is
full_metrics' own function. The bag is read in blocks and decoded in bulk where its layout is
fixed (``bulk``, the default; the rows and chunks of the per-message path, so its numbers).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from suspension_ros import contract
from suspension_ros.analysis.bag_analysis import BagAnalysis, no_finite_rows_error, reading_notes
from suspension_ros.analysis.omissions import spectral_omission
from suspension_ros.bags import ROLES
from suspension_ros.bags.block_join import BlockJoiner, RowBlock, UnjoinableBlock
from suspension_ros.bags.loss import LossCounter, finish
from suspension_ros.bags.reader import (
    PROGRESS_EVERY,
    ROLE_CHANNELS,
    STREAMED_FLOW_CHANNELS,
    Progress,
    RunBagStream,
    StreamJoiner,
    channel_sources,
    probe_join,
)
from suspension_ros.bags.role_blocks import ACTUATOR, RoleBlock
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.run_record import CHANNELS, RunRecord
from suspension_ros.core.units import NS_PER_S
from suspension_ros.metrics.actuator_metrics import ActuatorAccumulator
from suspension_ros.metrics.basic import peak
from suspension_ros.metrics.finite import LOOP_CHANNELS, NonFiniteTracker
from suspension_ros.metrics.iso2631 import RunningComfortMeter
from suspension_ros.metrics.registry import MetricValue
from suspension_ros.metrics.ride import (
    actuator_entries,
    check_length,
    comfort_entries,
    consumption_flow,
    road_holding_entries,
    spectral_entries,
    transient_entries,
    travel_entries,
)
from suspension_ros.metrics.road_holding import RoadHoldingAccumulator
from suspension_ros.metrics.spectra import (
    SpectrumAccumulator,
    h1_transmissibility,
    segment_shortfall,
    welch_psd,
)

__all__ = [
    'CHUNK_ROWS',
    'TRANSIENT_PRE_S',
    'TRANSIENT_WINDOW_S',
    'StreamMetrics',
    'TransientWindow',
    'analyze_bag_streaming',
]

#: Seconds of samples kept before the road event (the settled start) ...
TRANSIENT_PRE_S = 10.0
#: ... and after it, for the transient metrics (peaks, settling, decrement) and the plots.
TRANSIENT_WINDOW_S = 120.0

#: Rows joined before they are handed to the accumulators as one chunk.
CHUNK_ROWS = 4096

#: Prefix of the actuator's own channels in a chunk (``actuator_mass_flow_kg_s``).
_ACTUATOR_PREFIX = 'actuator_'

# Record channel of each (role, index, channel) value of a joined row, the IMU reading kept raw
# here (gravity is taken out per chunk).
_ROW_LAYOUT: tuple[tuple[str, int, str], ...] = tuple(
    (role, i, 'body_acceleration_m_s2' if ch == 'imu_specific_force_z' else ch)
    for role, chans in ROLE_CHANNELS.items()
    for i, ch in enumerate(chans)
) + tuple(
    ('actuator_state', len(ROLE_CHANNELS['actuator_state']) + i, _ACTUATOR_PREFIX + name)
    for i, name in enumerate(STREAMED_FLOW_CHANNELS)
)


class TransientWindow:
    """Bounded sample buffer for the transient metrics, ``pre_s`` and ``post_s`` around the event.

    Before the road has moved it keeps only the last ``pre_s`` of samples (the settled start);
    from the first sample where the road height leaves its initial value (the event, as in
    ``full_metrics``) it keeps ``post_s`` more and then stops. Memory: (pre_s + post_s) * fs rows
    (plus one chunk).
    """

    def __init__(self, dt_s: float, pre_s: float, post_s: float) -> None:
        self.pre_rows = max(1, int(round(pre_s / dt_s)))
        self.post_rows = max(1, int(round(post_s / dt_s)))
        self._pre: deque[dict[str, np.ndarray]] = deque()
        self._pre_len = 0
        self._post: list[dict[str, np.ndarray]] = []
        self._post_len = 0
        self.road0: float | None = None
        self.t_event_s: float | None = None

    def add(self, chunk: dict[str, np.ndarray]) -> None:
        """Next chunk: channel name -> samples (n,)."""
        if self.road0 is None:
            self.road0 = float(chunk['road_height_m'][0])
        if self.t_event_s is None:
            moved = np.flatnonzero(chunk['road_height_m'] != self.road0)
            if moved.size == 0:
                self._pre.append(chunk)
                self._pre_len += chunk['time_s'].size
                while self._pre and self._pre_len - self._pre[0]['time_s'].size >= self.pre_rows:
                    self._pre_len -= self._pre.popleft()['time_s'].size
                return
            self.t_event_s = float(chunk['time_s'][moved[0]])
        room = self.post_rows - self._post_len
        if room > 0:
            part = {k: v[:room] for k, v in chunk.items()}
            self._post.append(part)
            self._post_len += part['time_s'].size

    def record(self) -> RunRecord:
        """The kept samples as a record (loop channels only)."""
        # Up to one chunk more than pre_rows is kept before the event: it costs nothing and keeps
        # a short bag whole.
        parts = list(self._pre) + self._post
        record = RunRecord.empty(0)
        for name in {'time_s', *CHANNELS}:
            setattr(record, name, np.concatenate([p[name] for p in parts]))
        return record


class StreamMetrics:
    """The accumulators of :func:`full_metrics`, fed chunk by chunk (bounded state).

    Parameters
    ----------
    dt_s : float
        Sample period, s.
    weighting : {'wk', 'wd'}
        ISO 2631-1 weighting of the body acceleration.
    clearances : (float, float) or None
        Bump stop clearances (compression, rebound), m; None: no time on the stops.
    pre_s, post_s : float
        The transient window before and after the road event, s.
    segment_s : float
        Welch segment length, s.
    """

    def __init__(
        self,
        dt_s: float,
        weighting: str,
        clearances: tuple[float, float] | None,
        pre_s: float,
        post_s: float,
        segment_s: float,
    ) -> None:
        self.dt_s = dt_s
        fs = 1.0 / dt_s
        c, r = clearances if clearances is not None else (None, None)
        self.comfort = RunningComfortMeter(fs, weighting)
        self.holding = RoadHoldingAccumulator(dt_s, 0.0, c, r)
        self.actuator = ActuatorAccumulator(dt_s)
        self.spectra = SpectrumAccumulator(fs, 4, segment_s)
        self.window = TransientWindow(dt_s, pre_s, post_s)
        self.has_clearances = clearances is not None
        self.n = 0
        self._sum_a2 = 0.0
        self._peak_a = 0.0
        self._peak_zs = 0.0
        self._road_moved = False
        self._consumed_key: str | None = None

    def add(self, chunk: dict[str, np.ndarray]) -> None:
        """Next chunk: channel -> samples (n,); the actuator's flows as ``actuator_<name>``."""
        a = chunk['body_acceleration_m_s2']
        zs, zu = chunk['sprung_position_m'], chunk['unsprung_position_m']
        travel = zs - zu
        self.n += a.size
        self._sum_a2 += float(np.sum(a * a))
        self._peak_a = max(self._peak_a, peak(a))
        self._peak_zs = max(self._peak_zs, peak(zs))
        self.comfort.add(a)
        self.holding.add(chunk['tire_force_n'], travel)
        flow = consumption_flow(
            {name: chunk[_ACTUATOR_PREFIX + name] for name in STREAMED_FLOW_CHANNELS}
        )
        if flow is not None:
            self._consumed_key = flow[0]
        self.actuator.add(
            chunk['actuator_force_n'],
            chunk['sprung_velocity_m_s'] - chunk['unsprung_velocity_m_s'],
            None if flow is None else flow[1],
        )
        self.spectra.add(chunk['road_height_m'], zs, a, travel, chunk['tire_force_n'])
        self.window.add(chunk)  # sets road0 from the first sample
        if not self._road_moved and np.any(chunk['road_height_m'] != self.window.road0):
            self._road_moved = True

    def result(self, static_load_n: float | None) -> dict[str, MetricValue]:
        """The metrics, in full_metrics' keys and order.

        W is ``static_load_n`` (N) when the bag gives it, else the mean tire force.
        """
        check_length(self.n)
        out: dict[str, MetricValue] = {
            'rms_body_acceleration_m_s2': math.sqrt(self._sum_a2 / self.n),
            'peak_body_acceleration_m_s2': self._peak_a,
            'peak_body_displacement_m': self._peak_zs,
        }
        out.update(comfort_entries(self.comfort.result()))
        h = self.holding
        w = static_load_n if static_load_n is not None else h.mean_tire_force_n
        out.update(
            road_holding_entries(h.rms_dynamic_tire_load_n(w), w, h.min_tire_load_n, h.lift_off())
        )
        t_c, t_r = h.bump_stop_time_s() if self.has_clearances else (float('nan'), float('nan'))
        out.update(travel_entries(h.travel(), t_c, t_r))
        out.update(self._transients())
        out.update(actuator_entries(self.actuator.force_statistics(), self.actuator.energy()))
        consumed = self.actuator.consumption()
        if consumed is not None and self._consumed_key is not None:
            out[self._consumed_key] = consumed.consumed
        out.update(self._spectral())
        return out

    def _transients(self) -> dict[str, MetricValue]:
        # Same rules as full_metrics, on the bounded window (whole record when it fits).
        rec = self.window.record()
        t_event = (
            self.window.t_event_s if self.window.t_event_s is not None else float(rec.time_s[0])
        )
        return dict(
            transient_entries(
                rec.time_s, rec.sprung_position_m, rec.body_acceleration_m_s2, t_event
            )
        )

    def _spectral(self) -> dict[str, float]:
        fs = 1.0 / self.dt_s
        if self.spectra.segments == 0:
            # Shorter than one segment: the window holds the whole record; full_metrics' rule.
            rec = self.window.record()
            f_hz, psd = welch_psd(rec.body_acceleration_m_s2, fs)
            h1 = (
                h1_transmissibility(rec.road_height_m, rec.sprung_position_m, fs)
                if self._road_moved
                else None
            )
        else:
            f_hz, psd = self.spectra.f_hz, self.spectra.output_psd(1)
            h1 = self.spectra.transmissibility(0) if self._road_moved else None
        return spectral_entries(f_hz, psd, h1, segments=self.welch_segments)

    @property
    def welch_segments(self) -> int:
        """Welch segments behind the spectral entries (1: the whole short record)."""
        return max(1, self.spectra.segments)

    def spectral_shortfall(self) -> str | None:
        """Why the spectral entries are NaN (too few Welch segments), or None."""
        segment_s = self.spectra.nperseg * self.dt_s
        return segment_shortfall(self.welch_segments, self.n * self.dt_s, segment_s)


def _chunk(
    rows: list[tuple[int, dict[str, tuple[float, ...]]]], gravity_m_s2: float
) -> dict[str, np.ndarray]:
    """Joined rows (stamp ns, role -> values) as channel arrays (n,); a_s from the IMU reading."""
    out = {'time_s': np.array([s for s, _ in rows], dtype=np.int64) / NS_PER_S}
    for role, i, name in _ROW_LAYOUT:
        out[name] = np.array([r[role][i] for _, r in rows], dtype=float)
    out['body_acceleration_m_s2'] = contract.body_acceleration_from_imu_z(
        out['body_acceleration_m_s2'], gravity_m_s2
    )
    return out


def _row_chunk(rows: RowBlock, gravity_m_s2: float) -> dict[str, np.ndarray]:
    """:func:`_chunk` of joined rows in arrays (the same arrays, from the same values)."""
    out = {'time_s': rows.stamps / NS_PER_S}
    for role, i, name in _ROW_LAYOUT:
        out[name] = np.array(rows.values[role][:, i], dtype=float)
    out['body_acceleration_m_s2'] = contract.body_acceleration_from_imu_z(
        out['body_acceleration_m_s2'], gravity_m_s2
    )
    return out


#: Channels per role of a joined row (the actuator's with the streamed flows).
_WIDTHS = {
    role: len(chans) + (len(STREAMED_FLOW_CHANNELS) if role == ACTUATOR else 0)
    for role, chans in ROLE_CHANNELS.items()
}


def _streamed_values(block: RoleBlock) -> dict[str, np.ndarray]:
    """The block's values per role, the actuator's followed by the flows (NaN where absent)."""
    values = dict(block.values)
    actuator = values[ACTUATOR]
    nan = np.full(actuator.shape[0], np.nan)
    values[ACTUATOR] = np.column_stack(
        [actuator] + [block.named.get(name, nan) for name in STREAMED_FLOW_CHANNELS]
    )
    return values


def analyze_bag_streaming(
    path: str | Path,
    *,
    topics: Mapping[str, str] | None = None,
    namespace: str | None = None,
    weighting: str = 'wk',
    clearances: tuple[float, float] | None = None,
    pre_s: float = TRANSIENT_PRE_S,
    post_s: float = TRANSIENT_WINDOW_S,
    segment_s: float = 10.0,
    chunk_rows: int = CHUNK_ROWS,
    bulk: bool = True,
    progress: Progress | None = None,
) -> BagAnalysis:
    """Analyse a bag in one streaming pass, in bounded memory.

    The bag is read message by message (:class:`~suspension_ros.bags.reader.RunBagStream`),
    joined per step on the fly (:class:`~suspension_ros.bags.reader.StreamJoiner`, exact or held
    as decided from the first messages by :func:`~suspension_ros.bags.reader.probe_join`), and
    fed in chunks of ``chunk_rows`` to the streaming accumulators: ISO 2631 meter, road holding,
    actuator, Welch sums with ``segment_s`` segments (bounded: one segment of samples). The
    transient metrics (peaks, settling, decrement, acceleration peaks) are computed on a bounded
    window, ``pre_s`` before the road event and ``post_s`` after it, not on the whole bag: the
    same as :func:`full_metrics` when the bag fits in the window, and the metrics of the
    event's response otherwise (their reference, the final value, is the end of the window).
    The sample period comes from the first plant states (:func:`probe_join`: lock-step, dt;
    real time, their mean step); the in-memory path uses the mean step of the whole record. For
    a lock-step bag both are dt to round-off; for a real-time bag they differ by the jitter over
    the probe (both paths treat the held samples as uniformly sampled).

    With ``bulk`` (the default) the messages are decoded and joined a block at a time
    (:meth:`~suspension_ros.bags.reader.RunBagStream.blocks`,
    :class:`~suspension_ros.bags.block_join.BlockJoiner`): the same rows in the same chunks, so
    the same numbers; a bag the block join cannot follow exactly (a topic more than
    ``max_pending`` plant states behind) is read again message by message. ``bulk=False`` reads
    every message by itself. ``progress(messages_read, messages_in_bag)`` is called now and then.
    """
    args = (path, topics, namespace, weighting, clearances, pre_s, post_s, segment_s, chunk_rows)
    if bulk:
        try:
            return _analyze(*args, True, progress)
        except UnjoinableBlock:
            pass
    return _analyze(*args, False, progress)


def _analyze(
    path: str | Path,
    topics: Mapping[str, str] | None,
    namespace: str | None,
    weighting: str,
    clearances: tuple[float, float] | None,
    pre_s: float,
    post_s: float,
    segment_s: float,
    chunk_rows: int,
    bulk: bool,
    progress: Progress | None,
) -> BagAnalysis:
    """:func:`analyze_bag_streaming`, the blocks or the messages one by one (``bulk``)."""
    with RunBagStream(path, topics=topics, namespace=namespace) as stream:
        mode, period_ns = probe_join(stream, bulk=bulk)
        if period_ns <= 0:
            raise SuspensionError(
                f'{path}: the plant-state stamps do not advance (period {period_ns} ns)'
            )
        lockstep = mode == 'exact'
        dt_s = period_ns / NS_PER_S
        acc = StreamMetrics(dt_s, weighting, clearances, pre_s, post_s, segment_s)
        joiner: StreamJoiner | BlockJoiner = (
            BlockJoiner(mode, _WIDTHS) if bulk else StreamJoiner(mode)
        )
        counters = {role: LossCounter(stream.topics[role], period_ns, lockstep) for role in ROLES}
        finite = NonFiniteTracker(
            [name for name in ('time_s', *(n for _, _, n in _ROW_LAYOUT)) if name in LOOP_CHANNELS]
        )
        sources = channel_sources(stream.topics)

        def feed(chunk: dict[str, np.ndarray]) -> None:
            chunk = finite.filter(chunk)
            if chunk['time_s'].size:
                acc.add(chunk)

        total = stream.message_count
        if isinstance(joiner, BlockJoiner):
            waiting = RowBlock.empty(_WIDTHS)
            for block in stream.blocks():
                for role in ROLES:
                    counters[role].add_many(block.stamps_of(role))
                released = joiner.add(block, _streamed_values(block))
                chunks, waiting = RowBlock.join([waiting, released]).cut(chunk_rows)
                for part in chunks:
                    feed(_row_chunk(part, stream.gravity_m_s2))
                if progress is not None:
                    progress(block.first_index + len(block), total)
            waiting = RowBlock.join([waiting, joiner.finish()])
            if len(waiting):
                feed(_row_chunk(waiting, stream.gravity_m_s2))
        else:
            rows: list[tuple[int, dict[str, tuple[float, ...]]]] = []
            for i, (role, stamp_ns, values) in enumerate(stream.messages()):
                counters[role].add(stamp_ns)
                rows.extend(joiner.add(role, stamp_ns, values))
                if len(rows) >= chunk_rows:
                    feed(_chunk(rows, stream.gravity_m_s2))
                    rows = []
                if progress is not None and i % PROGRESS_EVERY == PROGRESS_EVERY - 1:
                    progress(i + 1, total)
            rows.extend(joiner.finish())
            if rows:
                feed(_chunk(rows, stream.gravity_m_s2))
        if progress is not None:
            progress(total, total)
        if acc.n == 0 and finite.dropped_rows:
            raise no_finite_rows_error(path, finite.findings(), sources)
        if acc.n == 0:
            raise SuspensionError(
                f'{path}: no stamp shared by all loop topics ({", ".join(stream.topics.values())})'
            )
        metrics = acc.result(stream.static_tire_load_n)
        info: dict[str, MetricValue] = {
            'join': mode,
            'lockstep': lockstep,
            'period_s': dt_s,
            'rows': joiner.rows - finite.dropped_rows,
            'nonfinite_rows': finite.dropped_rows,
            'streamed': True,
            'namespace': stream.namespace,
        }
        info.update({f'topic.{role}': topic for role, topic in stream.topics.items()})
        notes = reading_notes(
            joiner.dropped_rows,
            stream.padded_messages,
            finite.findings(),
            sources,
            finite.dropped_rows,
            joiner.rows,
        )
        record = acc.window.record()
        record.static_tire_load_n = stream.static_tire_load_n
    return BagAnalysis(
        metrics,
        finish(counters),
        record,
        acc.spectra,
        info,
        notes,
        finite.findings(),
        sources,
        spectral_omission(acc.spectral_shortfall()),
    )
