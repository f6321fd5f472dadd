"""Ride comfort from an IMU alone (a log from a real vehicle), ISO 2631-1, SI units, numpy only.

Of a uniformly sampled IMU record (sensor_msgs/Imu axes, REP 103: x forward, y left, z up),
keys and order of the registry's :data:`~suspension_ros.metrics.registry.LOG_METRICS`:

- **Gravity**: the IMU reads the specific force, gravity included, on every axis it has (on z
  about +9.81 m/s^2, on x and y whatever the mount's tilt puts there). **The mean of each axis
  over the record is taken off** (``imu_<axis>_mean_m_s2`` reports it), not a fixed g: it
  removes gravity, the sensor's bias and the tilt component in one, and what is left is the
  vibration about the mean, as a meter's high pass sees it. (The weighting's 0.4 Hz high pass
  would remove a constant too, but the causal filter starts at rest, and a 9.81 m/s^2 step at
  t = 0 rings through it for seconds.) A car's mean vertical acceleration over a drive is zero,
  so nothing of the vibration goes with the mean.
- **Translations**: unweighted RMS and peak about the mean; z weighted with Wk, x and y with Wd
  (ISO 2631-1 Table A.1, seated); of each weighted axis a_w, peak, crest factor, MTVV, VDV and
  the method ratios (:mod:`~suspension_ros.metrics.iso2631`, clause 6).
- **Rotations**: the angular velocity differentiated, ``(w[n] - w[n-1]) fs`` (the first sample:
  0), weighted with We (rad/s^2): a_w of roll (about x), pitch (y) and yaw (z). The first
  difference has the gain ``sin(pi f / fs) / (pi f / fs)`` of ``j 2 pi f``: within 1.1 % up to
  0.08 fs, where the weighting filters themselves are within 2 %; its half-sample delay does not
  change an r.m.s. Gyro noise passes We s flat above 1 Hz (gain 2 pi rad/s): 8.7e-5 rad/s/sqrt Hz
  over 100 Hz adds 5e-3 rad/s^2, times k = 0.63 m/rad, a few mm/s^2 to a_v. Sound for comfort.
- **Vibration total value** ``a_v = sqrt(sum k^2 a_w^2)`` (clause 8.2.3, seat surface, comfort)
  over the axes measured: k = 1 for x, y, z; 0.63, 0.40, 0.20 m/rad for roll, pitch, yaw;
  ``imu_vibration_total_value_axes`` lists them. Its Annex C labels, with the 6.2.1 / 6.3.3
  criteria of the translational axes beside them when one trips (``z MTVV ratio > 1.5``). The
  IMU stands for the seat surface: the seat's own transmissibility is not in it, and a_v at
  another point of the body differs by the rotations times the lever arm.
- **Spectra**: the RMS of z about its mean in the primary (0.5-5 Hz) and secondary (5-25 Hz)
  ride bands, from its Welch PSD (10 s Hann segments), NaN with fewer than
  :data:`~suspension_ros.metrics.spectra.MIN_WELCH_SEGMENTS` segments (the quarter car's rule).

An axis not in ``acceleration`` or ``angular_velocity`` (not measured) has no keys; a_v sums
the others.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from suspension_ros.metrics.basic import peak, rms
from suspension_ros.metrics.iso2631 import (
    ROTATIONAL_SEAT_FACTORS_M_PER_RAD,
    comfort_category_text,
    comfort_labels,
    comfort_metrics,
    comfort_values,
    vibration_total_value,
)
from suspension_ros.metrics.registry import MetricValue
from suspension_ros.metrics.ride import MIN_SAMPLES
from suspension_ros.metrics.spectra import MIN_WELCH_SEGMENTS, band_rms, welch_psd, welch_segments

__all__ = [
    'ROTATIONS',
    'TRANSLATIONS',
    'angular_acceleration_rad_s2',
    'imu_metrics',
    'remove_means',
]

#: Translational axis -> its ISO 2631-1 weighting (seated: Wk vertical, Wd horizontal).
TRANSLATIONS: dict[str, str] = {'x': 'wd', 'y': 'wd', 'z': 'wk'}
#: Rotation -> the IMU axis it turns about (REP 103).
ROTATIONS: dict[str, str] = {'roll': 'x', 'pitch': 'y', 'yaw': 'z'}


def remove_means(
    channels: Mapping[str, np.ndarray],
) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """Each channel (N,) minus its mean, and the means taken off (the module's gravity rule)."""
    means = {name: float(np.mean(x)) for name, x in channels.items()}
    return {name: np.asarray(x, dtype=float) - means[name] for name, x in channels.items()}, means


def angular_acceleration_rad_s2(angular_velocity_rad_s: np.ndarray, fs_hz: float) -> np.ndarray:
    """First difference of an angular velocity (N,) rad/s at ``fs_hz``: rad/s^2, shape (N,).

    ``(w[n] - w[n-1]) * fs``, 0 for the first sample (the filters start at rest).
    """
    w = np.asarray(angular_velocity_rad_s, dtype=float)
    return np.diff(w, prepend=w[:1]) * fs_hz


def imu_metrics(
    acceleration_m_s2: Mapping[str, np.ndarray],
    angular_velocity_rad_s: Mapping[str, np.ndarray],
    fs_hz: float,
    *,
    integration_time_s: float = 1.0,
    segment_s: float = 10.0,
) -> dict[str, MetricValue]:
    """Every IMU metric of one uniformly sampled record (registry ``LOG_METRICS`` keys, order).

    Parameters
    ----------
    acceleration_m_s2 : mapping of str to ndarray (N,)
        The measured translational axes (``'x'``, ``'y'``, ``'z'``): the specific force as the
        IMU reads it, gravity included, m/s^2. At least one.
    angular_velocity_rad_s : mapping of str to ndarray (N,)
        The measured angular velocity axes (``'x'``, ``'y'``, ``'z'``), rad/s; may be empty.
    fs_hz : float
        Sample rate, Hz.
    integration_time_s : float
        MTVV window, s (ISO 2631-1: 1 s).
    segment_s : float
        Welch segment length of the spectra, s.

    Raises
    ------
    ValueError
        No translational axis, an unknown axis, fewer than ``ride.MIN_SAMPLES`` samples, or a
        rate too low for a weighting.
    """
    if not acceleration_m_s2:
        raise ValueError('imu_metrics: no translational axis (x, y or z) measured')
    unknown = (set(acceleration_m_s2) | set(angular_velocity_rad_s)) - set(TRANSLATIONS)
    if unknown:
        raise ValueError(f'imu_metrics: unknown axes {sorted(unknown)}; use x, y, z')
    axes = [a for a in TRANSLATIONS if a in acceleration_m_s2]
    n = len(acceleration_m_s2[axes[0]])
    if n < MIN_SAMPLES:
        raise ValueError(f'imu_metrics: need at least {MIN_SAMPLES} samples, the record has {n}')
    acc, means = remove_means({a: acceleration_m_s2[a] for a in axes})
    out: dict[str, MetricValue] = {
        'imu_sample_rate_hz': float(fs_hz),
        'imu_duration_s': n / fs_hz,
    }
    out.update({f'imu_{a}_mean_m_s2': means[a] for a in axes})
    for a in axes:
        out[f'imu_{a}_rms_m_s2'] = rms(acc[a])
        out[f'imu_{a}_peak_m_s2'] = peak(acc[a])
    components: list[tuple[float, float]] = []
    exceeded: list[str] = []
    for a in axes:
        w = TRANSLATIONS[a]
        iso = comfort_metrics(acc[a], fs_hz, w, integration_time_s)
        out.update(comfort_values(iso, f'imu_{a}_{w}_'))
        components.append((1.0, iso.a_w_m_s2))
        exceeded += [f'{a} {c}' for c in iso.basic_method_exceeded]
    names = list(axes)
    for rotation, axis in ROTATIONS.items():
        if axis not in angular_velocity_rad_s:
            continue
        alpha = angular_acceleration_rad_s2(angular_velocity_rad_s[axis], fs_hz)
        a_w = comfort_metrics(alpha, fs_hz, 'we', integration_time_s).a_w_m_s2
        out[f'imu_{rotation}_we_rms_rad_s2'] = a_w
        components.append((ROTATIONAL_SEAT_FACTORS_M_PER_RAD[axis], a_w))
        names.append(rotation)
    a_v = vibration_total_value(components)
    out['imu_vibration_total_value_m_s2'] = a_v
    out['imu_vibration_total_value_axes'] = ', '.join(names)
    out['imu_comfort_category'] = comfort_category_text(comfort_labels(a_v), exceeded)
    primary = secondary = float('nan')
    if 'z' in acc and welch_segments(n, fs_hz, segment_s) >= MIN_WELCH_SEGMENTS:
        f_hz, psd = welch_psd(acc['z'], fs_hz, segment_s)
        primary, secondary = band_rms(f_hz, psd, 0.5, 5.0), band_rms(f_hz, psd, 5.0, 25.0)
    if 'z' in acc:
        out['imu_z_rms_primary_m_s2'] = primary
        out['imu_z_rms_secondary_m_s2'] = secondary
    return out
