"""Road profiles vectorised over time: every sample of a run in a few array operations.

A road is a function of time alone (:mod:`suspension_ros.core.roads.factory`), so a batch samples
each distinct road once, for all the steps of the run, before it steps: :func:`sample_road`
returns the heights and rates at an array of times, the values the profile's own ``sample(t)``
gives at each of them. Each profile class has its vectorised form here, with the scalar
``sample``'s arithmetic in the scalar's order and its branches as masks, so the two agree to the
last bit except where numpy's ``sin``, ``cos``, ``exp``, ``sqrt`` round differently from
``math``'s (a unit in the last place): flat, step, cosine bump, sine and ramped sine, swept sine
(linear and exponential), the plateau features (speed hump and pothole, every edge shape), the
ISO 8608 road and the additive noise (periodic tables), the CSV road, and the wheel of a vehicle
(:class:`~suspension_ros.core.roads.wheel.WheelRoad`: rear axle delay, speed profile).

A speed law (``speed_source: profile``) is evaluated by its own scalar methods, once per time: it
is a table lookup, and done once per distinct road it costs milliseconds. A profile class
without a form here (one added to core/roads later) is sampled the same way, through its scalar
``sample(t)``: the same numbers, only slower; :func:`has_vectorised_form` says which.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from suspension_ros.core.roads.basic import _HALF_NS, CosineBump, FlatRoad, SineRoad, StepRoad
from suspension_ros.core.roads.csv_profile import CsvRoad
from suspension_ros.core.roads.iso8608 import Iso8608Road
from suspension_ros.core.roads.noise import BandLimitedNoise, NoisyRoad
from suspension_ros.core.roads.periodic_table import PeriodicLinearTable
from suspension_ros.core.roads.sample import RoadProfile
from suspension_ros.core.roads.shapes import PlateauFeature
from suspension_ros.core.roads.swept_sine import RampedSineRoad, SweptSineRoad
from suspension_ros.core.roads.wheel import WheelRoad

#: Heights (m) and rates (m/s), each of the shape of the times given.
Samples = tuple[np.ndarray, np.ndarray]

_TWO_PI = 2.0 * np.pi


def sample_road(road: RoadProfile, time_s: np.ndarray) -> Samples:
    """Height (m) and rate (m/s) of ``road`` at each time of ``time_s`` (s), shape of ``time_s``.

    The same values as ``road.sample(t)`` for each t (module docstring), as two new arrays.
    """
    t = np.asarray(time_s, dtype=np.float64)
    form = _FORMS.get(type(road))
    if form is None:
        return _scalar_samples(road, t)
    with np.errstate(invalid='ignore', divide='ignore'):
        return form(road, t)


def has_vectorised_form(road: RoadProfile) -> bool:
    """Whether :func:`sample_road` has an array form for ``road`` (else it calls ``sample``).

    A wheel's speed law is evaluated point by point either way (module docstring).
    """
    if isinstance(road, WheelRoad):
        return has_vectorised_form(road.profile)
    if isinstance(road, NoisyRoad):
        return has_vectorised_form(road.base)
    return type(road) in _FORMS


def _scalar_samples(road: RoadProfile, t: np.ndarray) -> Samples:
    height = np.empty(t.shape)
    rate = np.empty(t.shape)
    flat_h, flat_r = height.reshape(-1), rate.reshape(-1)
    for i, ti in enumerate(t.reshape(-1).tolist()):
        s = road.sample(ti)
        flat_h[i] = s.height_m
        flat_r[i] = s.rate_m_s
    return height, rate


def _flat(road: FlatRoad, t: np.ndarray) -> Samples:
    return np.zeros(t.shape), np.zeros(t.shape)


def _step(road: StepRoad, t: np.ndarray) -> Samples:
    tau = t - road.start_time_s
    on = ~(tau < 0.0)
    top = on & (tau >= road.rise_time_s - _HALF_NS)
    ramp = on & ~top
    height = np.where(top, road.height_m, 0.0)
    rate = np.zeros(t.shape)
    if ramp.any():  # only then is rise_time_s > 0: the ramp's rate divides by it
        slope = road.height_m / road.rise_time_s
        height[ramp] = slope * tau[ramp]
        rate[ramp] = slope
    return height, rate


def _cosine_bump(road: CosineBump, t: np.ndarray) -> Samples:
    x = road.speed_m_s * (t - road.start_time_s)
    inside = ~((x < 0.0) | (x > road.length_m))
    k = 2.0 * np.pi / road.length_m
    kx = k * x
    height = np.where(inside, 0.5 * road.height_m * (1.0 - np.cos(kx)), 0.0)
    rate = np.where(inside, 0.5 * road.height_m * k * road.speed_m_s * np.sin(kx), 0.0)
    return height, rate


def _sine(road: SineRoad, t: np.ndarray) -> Samples:
    tau = t - road.start_time_s
    on = ~(tau < 0.0)
    w = 2.0 * np.pi * road.frequency_hz
    wt = w * tau
    height = np.where(on, road.amplitude_m * np.sin(wt), 0.0)
    rate = np.where(on, road.amplitude_m * w * np.cos(wt), 0.0)
    return height, rate


def _ramped_sine(road: RampedSineRoad, t: np.ndarray) -> Samples:
    tau = t - road.start_time_s
    on = ~(tau < 0.0)
    a = road.amplitude_m
    w = 2.0 * np.pi * road.frequency_hz
    s, c = np.sin(w * tau), np.cos(w * tau)
    ramp_time = road.ramp_time_s
    ramping = tau < ramp_time
    k = np.pi / ramp_time
    gain = 0.5 * (1.0 - np.cos(k * tau))
    gain_rate = 0.5 * k * np.sin(k * tau)
    height = np.where(ramping, a * gain * s, a * s)
    rate = np.where(ramping, a * (gain_rate * s + gain * w * c), a * w * c)
    return np.where(on, height, 0.0), np.where(on, rate, 0.0)


def _swept_sine(road: SweptSineRoad, t: np.ndarray) -> Samples:
    tau = t - road.start_time_s
    f0, f1, big_t = road.start_hz, road.end_hz, road.duration_s
    if road.sweep_type == 'linear':
        phase = 2.0 * np.pi * (f0 * tau + (f1 - f0) * tau * tau / (2.0 * big_t))
        frequency = f0 + (f1 - f0) * tau / big_t
    else:
        r = math.log(f1 / f0)
        if r == 0.0:
            phase = 2.0 * np.pi * f0 * tau
        else:
            phase = 2.0 * np.pi * f0 * big_t / r * np.expm1(r * tau / big_t)
        frequency = f0 * np.exp(r * tau / big_t)
    a = road.amplitude_m
    omega = 2.0 * np.pi * frequency
    after = a * math.sin(road.phase_rad(big_t))
    during = ~(tau >= big_t)
    height = np.where(during, a * np.sin(phase), after)
    rate = np.where(during, a * omega * np.cos(phase), 0.0)
    on = ~(tau < 0.0)
    return np.where(on, height, 0.0), np.where(on, rate, 0.0)


def _edge(road: PlateauFeature, s: np.ndarray) -> Samples:
    """``PlateauFeature._edge`` at distances ``s`` (m) from the edge's foot: height, slope."""
    h, r = road.height_m, road.edge_m
    if road.edge_shape == 'linear':
        return h * s / r, np.full(s.shape, h / r)
    if road.edge_shape == 'sinusoidal':
        k = np.pi / r
        return 0.5 * h * (1.0 - np.cos(k * s)), 0.5 * h * k * np.sin(k * s)
    a = abs(h)
    if a == 0.0:
        return np.zeros(s.shape), np.zeros(s.shape)
    radius = 0.5 * (r * r + a * a) / a
    d = s - r
    root = np.sqrt(np.maximum(radius * radius - d * d, 0.0))
    sign = 1.0 if h > 0.0 else -1.0
    slope = np.where(root > 0.0, -d / root, 0.0)
    return sign * (a - radius + root), sign * slope


def _plateau(road: PlateauFeature, t: np.ndarray) -> Samples:
    x = road.speed_m_s * (t - road.start_time_s)
    height = np.zeros(t.shape)
    slope = np.zeros(t.shape)
    r, length = road.edge_m, road.length_m
    on = ~((x < 0.0) | (x > length))
    entry = on & (x < r)
    plateau = on & ~entry & (x <= length - r)
    leaving = on & ~entry & ~plateau
    height[plateau] = road.height_m
    if entry.any():
        height[entry], slope[entry] = _edge(road, x[entry])
    if leaving.any():
        z, s = _edge(road, length - x[leaving])
        height[leaving], slope[leaving] = z, -s
    return height, road.speed_m_s * slope


def read_table(table: PeriodicLinearTable, u: np.ndarray) -> Samples:
    """``table.read(u)`` at each abscissa of ``u``: value and slope, shape of ``u``."""
    values = table.values
    spacing = table.spacing
    # The slopes exactly as the table computes them.
    slopes = (np.roll(values, -1) - values) / spacing
    w = np.remainder(u, table.period)
    i = np.minimum((w / spacing).astype(np.int64), values.size - 1)
    s = slopes[i]
    return values[i] + s * (w - i * spacing), s


def _iso8608(road: Iso8608Road, t: np.ndarray) -> Samples:
    tau = t - road.start_time_s
    on = ~(tau < 0.0)
    z, slope = read_table(
        road.table, road.start_offset_m + road.speed_m_s * np.where(on, tau, 0.0)
    )
    return np.where(on, z, 0.0), np.where(on, road.speed_m_s * slope, 0.0)


def _noise(road: BandLimitedNoise, t: np.ndarray) -> Samples:
    tau = t - road.start_time_s
    on = ~(tau < 0.0)
    z, slope = read_table(road.table, road.start_offset_s + np.where(on, tau, 0.0))
    return np.where(on, z, 0.0), np.where(on, slope, 0.0)


def _noisy(road: NoisyRoad, t: np.ndarray) -> Samples:
    base_h, base_r = sample_road(road.base, t)
    noise_h, noise_r = sample_road(road.noise, t)
    return base_h + noise_h, base_r + noise_r


def _csv(road: CsvRoad, t: np.ndarray) -> Samples:
    d, h = road.points
    slopes = np.diff(h) / np.diff(d)
    x = road.speed_m_s * (t - road.start_time_s)
    before = x < d[0]
    after = ~before & (x >= d[-1])
    i = np.clip(np.searchsorted(d, x, side='right') - 1, 0, d.size - 2)
    s = slopes[i]
    height = np.where(before, 0.0, np.where(after, h[-1], h[i] + s * (x - d[i])))
    slope = np.where(before | after, 0.0, s)
    return height, road.speed_m_s * slope


def _wheel(road: WheelRoad, t: np.ndarray) -> Samples:
    if road.speed is None:
        if road.behind_m == 0.0:
            return sample_road(road.profile, t)
        return sample_road(road.profile, t - road.delay_s)
    speed = road.speed
    times = t.reshape(-1).tolist()
    x = np.array([speed.distance_m(ti) for ti in times]).reshape(t.shape) - road.behind_m
    v = np.array([speed.speed_m_s(ti) for ti in times]).reshape(t.shape)
    height, rate = sample_road(road.profile, x / road.reference_speed_m_s)
    return height, rate * v / road.reference_speed_m_s


_FORMS: dict[type, Callable[..., Samples]] = {
    FlatRoad: _flat,
    StepRoad: _step,
    CosineBump: _cosine_bump,
    SineRoad: _sine,
    RampedSineRoad: _ramped_sine,
    SweptSineRoad: _swept_sine,
    PlateauFeature: _plateau,
    Iso8608Road: _iso8608,
    BandLimitedNoise: _noise,
    NoisyRoad: _noisy,
    CsvRoad: _csv,
    WheelRoad: _wheel,
}
