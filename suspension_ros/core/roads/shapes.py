"""Discrete road features in space: the speed hump and the pothole, read at vehicle speed.

Both are a *plateau feature* of total length L along the road: an entry edge of run r, a flat
plateau of length P = L - 2 r at height h, and an exit edge that mirrors the entry. With
x = v (t - t0) the distance travelled past the start of the feature:

    z(x) = h e(x)          for 0 <= x < r          (entry edge)
    z(x) = h               for r <= x <= r + P     (plateau)
    z(x) = h e(L - x)      for r + P < x <= L      (exit edge)
    z(x) = 0               elsewhere

where the edge e rises from e(0) = 0 to e(r) = 1 with shape

- ``linear``:     e = x / r                                  (a trapezoid; corners at both ends)
- ``sinusoidal``: e = (1 - cos(pi x / r)) / 2                (zero slope at both ends of the edge)
- ``circular``:   the arc of the circle of radius R = (r^2 + |h|^2) / (2 |h|) through (0, 0)
  whose top is at (r, h): |h| e = |h| - R + sqrt(R^2 - (x - r)^2); it needs r >= |h| (a larger
  arc would not be a function of x). With P = 0 the two edges are one circular arc of chord L:
  the round-top (Watts) road hump of the TRRL, 3.7 m long and 100 mm high in its classic form.

A sinusoidal hump with P = 0 is the existing ``cosine_bump``. The speed hump has h > 0; the
pothole is the same feature with h = -depth; a pothole edge of run 0 is a vertical edge (an ideal
step: the height jumps and the reported rate is 0 there, as for the ideal ``step``). The rate is
the analytic ``v dz/dx``. The wheel is a point contact: a real tyre bridges a pothole shorter than
its contact patch, which this model does not (filter the road yourself for an enveloping tyre).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from suspension_ros.core.roads.params import EDGE_SHAPES
from suspension_ros.core.roads.sample import RoadSample, sample_where


@dataclass(frozen=True)
class PlateauFeature:
    """A hump (``height_m`` > 0) or a pit (< 0) with mirrored edges of run ``edge_m``.

    Attributes
    ----------
    height_m : float
        h, m: plateau height (negative: below the road).
    length_m : float
        L, m: total length along the road, edges included (> 0).
    edge_m : float
        r, m: horizontal run of each edge, 0 <= r <= L / 2 (0: vertical edges).
    edge_shape : str
        'linear', 'sinusoidal' or 'circular' (module docstring).
    speed_m_s : float
        v, m/s (> 0).
    start_time_s : float
        t0, s: the wheel reaches the start of the feature.
    """

    height_m: float
    length_m: float
    edge_m: float
    edge_shape: str
    speed_m_s: float
    start_time_s: float

    def __post_init__(self) -> None:
        if self.edge_shape not in EDGE_SHAPES:
            raise ValueError(
                f'PlateauFeature: edge_shape = {self.edge_shape!r}: '
                f'allowed: {", ".join(EDGE_SHAPES)}'
            )
        if not (self.length_m > 0.0 and 0.0 <= self.edge_m <= 0.5 * self.length_m):
            raise ValueError(
                f'PlateauFeature: edge_m = {self.edge_m!r} m must lie in [0, length_m / 2] '
                f'with length_m = {self.length_m!r} m > 0'
            )
        if self.edge_shape == 'circular' and 0.0 < self.edge_m < abs(self.height_m):
            raise ValueError(
                f'PlateauFeature: a circular edge needs edge_m >= |height_m|, got edge_m = '
                f'{self.edge_m!r} m and height_m = {self.height_m!r} m'
            )
        if not self.speed_m_s > 0.0:
            raise ValueError(f'PlateauFeature: speed_m_s = {self.speed_m_s!r} m/s: must be > 0')

    @property
    def plateau_m(self) -> float:
        """P = L - 2 r, m."""
        return self.length_m - 2.0 * self.edge_m

    @property
    def duration_s(self) -> float:
        """Time the wheel spends on the feature, L / v, s."""
        return self.length_m / self.speed_m_s

    def _edge(self, s: float) -> tuple[float, float]:
        """Edge height and slope dz/ds (m, m/m) at distance s in [0, r] from the edge's foot."""
        h, r = self.height_m, self.edge_m
        if self.edge_shape == 'linear':
            return h * s / r, h / r
        if self.edge_shape == 'sinusoidal':
            k = math.pi / r
            return 0.5 * h * (1.0 - math.cos(k * s)), 0.5 * h * k * math.sin(k * s)
        a = abs(h)
        if a == 0.0:
            return 0.0, 0.0
        radius = 0.5 * (r * r + a * a) / a
        d = s - r
        root = math.sqrt(max(radius * radius - d * d, 0.0))
        sign = 1.0 if h > 0.0 else -1.0
        # At the foot (s = 0, d = -r) root = R - a exactly in real
        # arithmetic; max() guards round-off.
        slope = (
            -d / root if root > 0.0 else 0.0
        )  # root 0 only at the foot of a quarter circle (r = |h|)
        return sign * (a - radius + root), sign * slope

    def height_at(self, x_m: float) -> tuple[float, float]:
        """Height z (m) and slope dz/dx (m/m) at distance ``x_m`` from the start of the feature."""
        if x_m < 0.0 or x_m > self.length_m:
            return 0.0, 0.0
        r = self.edge_m
        if x_m < r:
            return self._edge(x_m)
        if x_m <= self.length_m - r:
            return self.height_m, 0.0
        z, slope = self._edge(self.length_m - x_m)
        return z, -slope

    def sample(self, time_s: float) -> RoadSample:
        z, slope = self.height_at(self.speed_m_s * (time_s - self.start_time_s))
        return RoadSample(z, self.speed_m_s * slope)

    def sample_times(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`sample` at every time (:class:`~suspension_ros.core.roads.sample.RunSampled`).

        Zero off the feature (the same ``x``, elementwise IEEE arithmetic as the scalar one, and
        the same comparisons as :meth:`height_at`); on it, :meth:`sample` itself.
        """
        x = self.speed_m_s * (times_s - self.start_time_s)
        return sample_where(self, times_s, ~((x < 0.0) | (x > self.length_m)))
