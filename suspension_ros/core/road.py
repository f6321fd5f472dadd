"""Deterministic road profiles as functions of time: height (m) and its rate (m/s).

Every profile starts flat (height 0, the static-equilibrium road) and its feature begins at
``start_time_s``. Heights are exact closed forms and rates are their analytic time derivatives,
so height and rate are always consistent. Spatial shapes (the cosine bump) are converted to time
through the constant vehicle speed: ``x = v (t - t0)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from suspension_ros.core.errors import ParameterError
from suspension_ros.core.parameters import param

PROFILES = ('flat', 'step', 'cosine_bump', 'sine')
_HALF_NS = 0.5e-9


@dataclass(frozen=True)
class RoadSample:
    """Road at one instant: height (m, z up) and rate (m/s)."""

    height_m: float
    rate_m_s: float


@dataclass(frozen=True)
class RoadParams:
    """Road generator parameters (the ``road_generator`` node section)."""

    profile: str = param('cosine_bump', '-', 'road profile shape', choices=PROFILES)
    start_time_s: float = param(0.5, 's', 'time at which the profile feature begins', min=0.0, max=1e6)
    step_height_m: float = param(0.05, 'm', 'step height (negative: step down)', min=-1.0, max=1.0)
    step_rise_time_s: float = param(
        0.01, 's', 'step rise time, linear ramp (0: ideal step, rate not representable, reported 0)',
        min=0.0, max=100.0,
    )
    bump_height_m: float = param(0.1, 'm', 'cosine bump height (negative: a dip)', min=-1.0, max=1.0)
    bump_length_m: float = param(2.0, 'm', 'cosine bump length along the road', min=1e-3, max=1000.0)
    vehicle_speed_m_s: float = param(10.0, 'm/s', 'vehicle forward speed', min=1e-3, max=100.0)
    sine_amplitude_m: float = param(0.01, 'm', 'sine amplitude', min=0.0, max=1.0)
    sine_frequency_hz: float = param(1.0, 'Hz', 'sine frequency', min=0.0, max=1000.0)


class RoadProfile(Protocol):
    """A road: ``sample(t)`` at time t (s) since the start of the run."""

    def sample(self, time_s: float) -> RoadSample: ...


class FlatRoad:
    """Height 0 everywhere."""

    def sample(self, time_s: float) -> RoadSample:
        return RoadSample(0.0, 0.0)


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
        # time at the step where the ramp ends; half a nanosecond of slack reports the flat top there.
        if tau >= self.rise_time_s - _HALF_NS:
            return RoadSample(self.height_m, 0.0)
        rate = self.height_m / self.rise_time_s
        return RoadSample(rate * tau, rate)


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
        return RoadSample(self.amplitude_m * math.sin(w * tau), self.amplitude_m * w * math.cos(w * tau))


def make_road(p: RoadParams) -> RoadProfile:
    """Build the profile that ``p.profile`` selects."""
    if p.profile == 'flat':
        return FlatRoad()
    if p.profile == 'step':
        return StepRoad(p.step_height_m, p.start_time_s, p.step_rise_time_s)
    if p.profile == 'cosine_bump':
        return CosineBump(p.bump_height_m, p.bump_length_m, p.vehicle_speed_m_s, p.start_time_s)
    if p.profile == 'sine':
        return SineRoad(p.sine_amplitude_m, p.sine_frequency_hz, p.start_time_s)
    raise ParameterError(f'road_generator: profile = {p.profile!r}: allowed: {", ".join(PROFILES)}')
