"""Analysis of a bag read whole: :func:`read_run_bag`, then :func:`full_metrics` on its arrays."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from suspension_ros.analysis.bag_analysis import BagAnalysis, no_finite_rows_error, reading_notes
from suspension_ros.analysis.omissions import spectral_omission
from suspension_ros.bags import ROLES
from suspension_ros.bags.loss import LossCounter, TopicLoss, finish
from suspension_ros.bags.reader import Progress, channel_sources, read_run_bag_stamps
from suspension_ros.core.units import NS_PER_S
from suspension_ros.metrics.finite import drop_nonfinite_rows
from suspension_ros.metrics.registry import MetricValue
from suspension_ros.metrics.ride import full_metrics, spectral_shortfall

__all__ = ['analyze_bag_in_memory']


def _loss_from_stamps(
    topics: dict[str, str], stamps: dict[str, np.ndarray], period_ns: int, lockstep: bool
) -> dict[str, TopicLoss]:
    """Loss per role from each role's header stamps in log order (every message read)."""
    counters = {role: LossCounter(topics[role], period_ns, lockstep) for role in ROLES}
    for role, counter in counters.items():
        counter.add_many(stamps[role])
    return finish(counters)


def analyze_bag_in_memory(
    path: str | Path,
    *,
    topics: Mapping[str, str] | None = None,
    namespace: str | None = None,
    weighting: str = 'wk',
    clearances: tuple[float, float] | None = None,
    bulk: bool = True,
    progress: Progress | None = None,
) -> BagAnalysis:
    """Analyse a bag with :func:`read_run_bag` (whole arrays) and :func:`full_metrics`.

    ``clearances``: the bump stop clearances (compression, rebound), m, for the time on the
    stops. Rows with a non-finite loop value are left out of the metrics and reported. Loss
    accounting counts the header stamps of every message read, per topic in log order.
    ``bulk`` and ``progress`` as for :func:`~suspension_ros.bags.reader.read_run_bag`.
    """
    record, stamps_by_role = read_run_bag_stamps(
        path, topics=topics, namespace=namespace, bulk=bulk, progress=progress
    )
    sources = channel_sources(
        {role: record.extra[f'topic.{role}'] for role in ROLES if f'topic.{role}' in record.extra}
    )
    # The sample period comes from every plant state, before rows
    # with non-finite values are left out.
    lockstep = record.extra.get('join') == 'exact'
    stamps = np.round(record.time_s * NS_PER_S).astype(np.int64)
    if stamps.size < 2:
        period_ns = 1
    elif lockstep:
        period_ns = int(np.median(np.diff(stamps)))  # dt exactly, whatever was lost
    else:
        # The mean rate, as full_metrics takes it.
        period_ns = int(round((stamps[-1] - stamps[0]) / (stamps.size - 1)))
    total_rows = len(record)
    record, nonfinite = drop_nonfinite_rows(record)
    if nonfinite and len(record) == 0:
        raise no_finite_rows_error(path, nonfinite, sources)
    c, r = clearances if clearances is not None else (None, None)
    metrics = full_metrics(
        record, weighting=weighting, compression_clearance_m=c, rebound_clearance_m=r
    )

    topic_of = {role: str(record.extra[f'topic.{role}']) for role in ROLES}
    loss = _loss_from_stamps(topic_of, stamps_by_role, max(period_ns, 1), lockstep)
    notes = reading_notes(
        int(record.extra.get('dropped_rows', '0')),
        int(record.extra.get('padded_messages', '0')),
        nonfinite,
        sources,
        total_rows - len(record),
        total_rows,
    )
    info: dict[str, MetricValue] = {
        'join': record.extra.get('join', ''),
        'lockstep': lockstep,
        'period_s': period_ns / NS_PER_S,
        'rows': len(record),
        'nonfinite_rows': total_rows - len(record),
        'streamed': False,
        'namespace': record.extra.get('namespace', '/'),
    }
    info.update(
        {
            f'topic.{role}': record.extra[f'topic.{role}']
            for role in ROLES
            if f'topic.{role}' in record.extra
        }
    )
    # full_metrics' own rule: the sample period is the record's mean step.
    n = len(record)
    fs_hz = (n - 1) / float(record.time_s[-1] - record.time_s[0])
    left_out = spectral_omission(spectral_shortfall(n, fs_hz))
    return BagAnalysis(metrics, loss, record, None, info, notes, nonfinite, sources, left_out)
