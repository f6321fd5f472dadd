"""One entry point for the analysis of a bag: whole arrays or streaming, by its size."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from suspension_ros.analysis.bag_analysis import BagAnalysis
from suspension_ros.analysis.in_memory import analyze_bag_in_memory
from suspension_ros.analysis.streaming import analyze_bag_streaming
from suspension_ros.bags.reader import Progress, RunBagStream

__all__ = ['STREAMING_CHOICES', 'STREAM_THRESHOLD_MESSAGES', 'analyze_bag']

#: Bags with more loop messages than this are analysed streaming (6.7 min at 1 kHz, 5 topics).
STREAM_THRESHOLD_MESSAGES = 2_000_000

#: ``streaming`` of :func:`analyze_bag`.
STREAMING_CHOICES = ('auto', 'always', 'never')


def analyze_bag(
    path: str | Path,
    *,
    topics: Mapping[str, str] | None = None,
    namespace: str | None = None,
    weighting: str = 'wk',
    clearances: tuple[float, float] | None = None,
    streaming: str = 'auto',
    bulk: bool = True,
    progress: Progress | None = None,
) -> BagAnalysis:
    """Analyse one bag: every metric of ``full_metrics``, the loss per topic, what was noticed.

    Parameters
    ----------
    path : str or Path
        Bag directory, or a bare ``.mcap`` / ``.db3`` file.
    topics : mapping of str to str, optional
        Role -> topic, for bags whose topics are not the default names.
    namespace : str, optional
        Namespace of the corner to read when a bag holds several.
    weighting : {'wk', 'wd'}
        ISO 2631-1 weighting of the body acceleration.
    clearances : (float, float), optional
        Bump stop clearances (compression, rebound), m: adds the time on the stops.
    streaming : {'auto', 'always', 'never'}
        ``'auto'``: streaming above :data:`STREAM_THRESHOLD_MESSAGES` messages.
    bulk : bool
        Decode (and join) fixed-layout messages in bulk, the same numbers
        (``docs/analysis.md``); False: every message by itself, as the reference.
    progress : callable, optional
        ``progress(messages_read, messages_in_bag)``, called now and then while reading.
    """
    if streaming not in STREAMING_CHOICES:
        raise ValueError(f'streaming {streaming!r}: one of {", ".join(STREAMING_CHOICES)}')
    if streaming == 'auto':
        with RunBagStream(path, topics=topics, namespace=namespace) as stream:
            use_stream = stream.message_count > STREAM_THRESHOLD_MESSAGES
    else:
        use_stream = streaming == 'always'
    run = analyze_bag_streaming if use_stream else analyze_bag_in_memory
    return run(
        path,
        topics=topics,
        namespace=namespace,
        weighting=weighting,
        clearances=clearances,
        bulk=bulk,
        progress=progress,
    )
