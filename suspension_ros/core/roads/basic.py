"""The elementary road profiles: flat, step, cosine bump and sine."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from suspension_ros.core.roads.sample import RoadSample, sample_where

_HALF_NS = 0.5e-9


class FlatRoad:
    """Height 0 everywhere."""

    def sample(self, time_s: float) -> RoadSample:
        return RoadSample(0.0, 0.0)

    def sample_times(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Zeros (:class:`~suspension_ros.core.roads.sample.RunSampled`)."""
        return np.zeros(times_s.shape), np.zeros(times_s.shape)


@dataclass(frozen=True)
class StepRoad:
    """Step of ``height_m`` starting at ``start_time_s``, a linear ramp over ``rise_time_s``."""

    height_m: float
    start_time_s: float
    rise_time_s: float

    def sample(self, time_s: float) -> RoadSample:
        tau = time_s - self.start_time_s
        if tau < 0.0:
            return RoadSample(0.0, 0.0)
        # Loop times are whole nanoseconds but t - t0 in floats can fall a hair short of the rise
        # time at the step where the ramp ends; half a nanosecond of
        # slack reports the flat top there.
        if tau >= self.rise_time_s - _HALF_NS:
            return RoadSample(self.height_m, 0.0)
        rate = self.height_m / self.rise_time_s
        return RoadSample(rate * tau, rate)

    def sample_times(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`sample` at every time (:class:`~suspension_ros.core.roads.sample.RunSampled`).

        The same comparisons on the same differences (elementwise IEEE arithmetic, as the scalar
        one); the ramp's samples come from :meth:`sample` itself.
        """
        tau = times_s - self.start_time_s
        top = tau >= self.rise_time_s - _HALF_NS
        heights, rates = sample_where(self, times_s, (tau >= 0.0) & ~top)
        heights[top] = self.height_m
        return heights, rates


@dataclass(frozen=True)
class CosineBump:
    """``z = h/2 (1 - cos(2 pi x / L))`` for ``0 <= x <= L``, ``x = v (t - t0)``."""

    height_m: float
    length_m: float
    speed_m_s: float
    start_time_s: float

    def sample(self, time_s: float) -> RoadSample:
        x = self.speed_m_s * (time_s - self.start_time_s)
        if x < 0.0 or x > self.length_m:
            return RoadSample(0.0, 0.0)
        k = 2.0 * math.pi / self.length_m
        return RoadSample(
            0.5 * self.height_m * (1.0 - math.cos(k * x)),
            0.5 * self.height_m * k * self.speed_m_s * math.sin(k * x),
        )

    def sample_times(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`sample` at every time (:class:`~suspension_ros.core.roads.sample.RunSampled`).

        Zero off the bump (the same ``x``, elementwise IEEE arithmetic as the scalar one, and the
        same comparisons); on it, :meth:`sample` itself.
        """
        x = self.speed_m_s * (times_s - self.start_time_s)
        return sample_where(self, times_s, ~((x < 0.0) | (x > self.length_m)))

    @property
    def duration_s(self) -> float:
        """Time the wheel spends on the bump, s."""
        return self.length_m / self.speed_m_s


@dataclass(frozen=True)
class SineRoad:
    """``z = A sin(2 pi f (t - t0))`` from ``t0`` on (continuous height, rate jumps at t0)."""

    amplitude_m: float
    frequency_hz: float
    start_time_s: float

    def sample(self, time_s: float) -> RoadSample:
        tau = time_s - self.start_time_s
        if tau < 0.0:
            return RoadSample(0.0, 0.0)
        w = 2.0 * math.pi * self.frequency_hz
        return RoadSample(
            self.amplitude_m * math.sin(w * tau), self.amplitude_m * w * math.cos(w * tau)
        )
