"""Analysis of a whole vehicle's bag: each corner as a quarter car, and the body.

A vehicle bag (``docs/full_car.md``; :func:`~suspension_ros.bags.vehicle_reader.find_vehicle`)
holds, per corner, exactly a quarter car's five loop topics in ``<ns>/<corner>/``: each present
corner is analysed by :func:`~suspension_ros.analysis.bag.analyze_bag` in that namespace, the
quarter car's own analysis (ride comfort at the body point above the corner, road holding,
lift-off, travel, transients, actuator, spectra, loss). The body's ``<ns>/body/state`` gets the
heave, pitch, roll and ISO 2631-1 metrics of
:func:`~suspension_ros.analysis.vehicle_body.analyze_body`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

from suspension_ros.analysis.bag import STREAM_THRESHOLD_MESSAGES, STREAMING_CHOICES, analyze_bag
from suspension_ros.analysis.bag_analysis import BagAnalysis
from suspension_ros.analysis.omissions import Omission
from suspension_ros.analysis.streaming import TRANSIENT_PRE_S, TRANSIENT_WINDOW_S
from suspension_ros.analysis.vehicle_body import BodyAnalysis, analyze_body
from suspension_ros.bags import ROLES
from suspension_ros.bags.errors import BagError
from suspension_ros.bags.loss import TopicLoss
from suspension_ros.bags.vehicle_reader import VehicleTopics, bag_topics, find_vehicle
from suspension_ros.bags.writer import absolute_topic_name
from suspension_ros.metrics.finite import NonFinite
from suspension_ros.metrics.registry import MetricValue

__all__ = ['BODY_PART', 'VehicleAnalysis', 'analyze_vehicle_bag', 'vehicle_topics']

#: Name of the body among the parts of a vehicle analysis (the corners go by their names).
BODY_PART = 'body'


@dataclass
class VehicleAnalysis:
    """The analysis of one vehicle bag.

    Attributes
    ----------
    topics : VehicleTopics
        Where the vehicle's topics are.
    corners : dict of str to BagAnalysis
        Corner (``front_left`` ...) -> its quarter-car analysis, in the order FL FR RL RR.
    body : BodyAnalysis
        The body's analysis.
    """

    topics: VehicleTopics
    corners: dict[str, BagAnalysis] = field(default_factory=dict)
    body: BodyAnalysis | None = None

    def _parts(self) -> dict[str, BagAnalysis | BodyAnalysis]:
        parts: dict[str, BagAnalysis | BodyAnalysis] = dict(self.corners)
        if self.body is not None:
            parts[BODY_PART] = self.body
        return parts

    @property
    def metrics(self) -> dict[str, dict[str, MetricValue]]:
        """Part (each corner, then ``body``) -> metric key -> value."""
        return {name: part.metrics for name, part in self._parts().items()}

    @property
    def loss(self) -> dict[str, dict[str, TopicLoss]]:
        """Part -> role -> loss figures."""
        return {name: part.loss for name, part in self._parts().items()}

    @property
    def info(self) -> dict[str, dict[str, MetricValue]]:
        """Part -> how it was read."""
        return {name: part.info for name, part in self._parts().items()}

    @property
    def left_out(self) -> dict[str, list[Omission]]:
        """Part -> what its analysis did not report and why (the body's spectra: none)."""
        return {name: list(getattr(part, 'left_out', [])) for name, part in self._parts().items()}

    @property
    def notes(self) -> list[str]:
        """Every part's notes, each led by the part's name."""
        return [f'{name}: {note}' for name, part in self._parts().items() for note in part.notes]

    @property
    def nonfinite(self) -> list[tuple[str, NonFinite, dict[str, str]]]:
        """(part, finding, the part's channel sources) of every non-finite channel."""
        return [
            (name, finding, part.sources)
            for name, part in self._parts().items()
            for finding in part.nonfinite
        ]


def vehicle_topics(path: str | Path, namespace: str | None = None) -> VehicleTopics | None:
    """The vehicle in the bag at ``path`` (:func:`find_vehicle`), or None: a quarter-car bag.

    A bag that cannot be opened is not a vehicle bag here (None): the quarter-car analysis then
    reports what is wrong with it, in its own words.

    Raises
    ------
    BagError
        Several vehicles in the bag and no namespace given.
    """
    try:
        topics = bag_topics(path)
    except BagError:
        return None
    return _find(path, topics, namespace)


def _find(
    path: str | Path, topics: Mapping[str, tuple[str | None, int]], namespace: str | None
) -> VehicleTopics | None:
    found = find_vehicle({name: t for name, (t, _) in topics.items()}, namespace, path=path)
    if found is None:
        return None
    return replace(found, message_counts={name: n for name, (_, n) in topics.items()})


def _streams(vehicle: VehicleTopics, streaming: str) -> tuple[dict[str, str], bool]:
    """Per corner ``'always'`` or ``'never'``, and whether the body is streamed.

    ``'auto'`` is ``analyze_bag``'s rule on the counts the bag's metadata gives (a corner is
    streamed above ``STREAM_THRESHOLD_MESSAGES`` loop messages; the body, one message per step,
    above that over the five loop topics), decided here once for the vehicle instead of by
    opening the bag again per corner.
    """
    if streaming != 'auto' or not vehicle.message_counts:
        return dict.fromkeys(vehicle.corners, streaming), streaming == 'always'
    counts = vehicle.message_counts
    corners = {
        corner: 'always'
        if sum(counts.get(absolute_topic_name(t.name, ns), 0) for t in ROLES.values())
        > STREAM_THRESHOLD_MESSAGES
        else 'never'
        for corner, ns in vehicle.corners.items()
    }
    body = counts.get(vehicle.body_state, 0) > STREAM_THRESHOLD_MESSAGES // len(ROLES)
    return corners, body


def analyze_vehicle_bag(
    path: str | Path,
    *,
    vehicle: VehicleTopics | None = None,
    namespace: str | None = None,
    topics: Mapping[str, str] | None = None,
    weighting: str = 'wk',
    clearances: tuple[float, float] | None = None,
    streaming: str = 'auto',
    bulk: bool = True,
) -> VehicleAnalysis:
    """Analyse a vehicle bag: every present corner as a quarter car, and the body.

    Parameters
    ----------
    path : str or Path
        The bag.
    vehicle : VehicleTopics, optional
        Where its topics are; found with :func:`vehicle_topics` (``namespace``) when not given.
    namespace : str, optional
        The vehicle's namespace (default: found from ``body/state``).
    topics : mapping of str to str, optional
        Role -> topic overrides for the corners (relative names resolve in each corner's
        namespace), as for :func:`~suspension_ros.analysis.bag.analyze_bag`.
    weighting : {'wk', 'wd'}
        ISO 2631-1 weighting of each corner's body acceleration (the body's heave is always Wk,
        its pitch and roll We).
    clearances : (float, float), optional
        Bump stop clearances (compression, rebound), m, of every corner.
    streaming : {'auto', 'always', 'never'}
        As for ``analyze_bag``, per corner; the body is always read in one bounded pass, and
        keeps its whole record for the plots unless streamed (then the first
        ``TRANSIENT_PRE_S + TRANSIENT_WINDOW_S`` seconds).
    bulk : bool
        Decode fixed-layout messages in bulk (the same numbers); False: one by one.

    Raises
    ------
    BagError
        Not a vehicle bag, or a corner's or the body's topics cannot be read.
    """
    if streaming not in STREAMING_CHOICES:
        raise ValueError(f'streaming {streaming!r}: one of {", ".join(STREAMING_CHOICES)}')
    if vehicle is None:
        vehicle = _find(path, bag_topics(path), namespace)  # a bag that cannot open: its error
        if vehicle is None:
            raise BagError(f'{path}: not a vehicle bag (no body/state topic)')
    result = VehicleAnalysis(vehicle)
    modes, body_streamed = _streams(vehicle, streaming)
    if topics is not None and streaming == 'auto':
        # Renamed topics are not the ones counted: analyze_bag counts them itself.
        modes = dict.fromkeys(vehicle.corners, 'auto')
    for corner, corner_ns in vehicle.corners.items():
        result.corners[corner] = analyze_bag(
            path,
            topics=topics,
            namespace=corner_ns,
            weighting=weighting,
            clearances=clearances,
            streaming=modes[corner],
            bulk=bulk,
        )
    result.body = analyze_body(
        path,
        vehicle.body_state,
        namespace=vehicle.namespace or '/',
        keep_s=TRANSIENT_PRE_S + TRANSIENT_WINDOW_S if body_streamed else None,
        streamed=body_streamed,
        bulk=bulk,
    )
    return result
