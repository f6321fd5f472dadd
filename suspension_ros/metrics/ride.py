"""Ride comfort, road holding and suspension travel metrics of a run (SI units).

- RMS body acceleration, m/s^2: ``rms(a_s)``, gravity excluded (ride comfort, seed 002 Table 4.6).
- Dynamic tire load, N: ``F_t - W`` with W the static load; its RMS (seed 002 Table 4.7) and
  its ratio to W (dimensionless; 1 means the contact force swings by the whole static load).
- Suspension travel, m: deflection ``z_s - z_u`` from static equilibrium; RMS, MPTP
  (seed 002 Table 4.8) and the largest magnitude.
"""

from __future__ import annotations

import numpy as np

from suspension_ros.core.run_record import RunRecord
from suspension_ros.metrics.basic import mptp, peak, rms


def static_tire_load_n(record: RunRecord) -> float:
    """Static tire load W, N: the record's own value, else the mean tire force.

    The fallback is exact for a run that starts and ends at rest: the time average of the total
    tire force equals the weight, since the momentum change over the run is zero.
    """
    if record.static_tire_load_n is not None:
        return float(record.static_tire_load_n)
    return float(np.mean(record.tire_force_n))


def dynamic_tire_load_n(record: RunRecord) -> np.ndarray:
    """Dynamic tire load ``F_t - W``, N, shape (N,)."""
    return record.tire_force_n - static_tire_load_n(record)


def ride_metrics(record: RunRecord) -> dict[str, float]:
    """The standard metrics of one run, name -> value (units in the names)."""
    w = static_tire_load_n(record)
    dyn = record.tire_force_n - w
    travel = record.deflection_m
    rms_dyn = rms(dyn)
    return {
        'rms_body_acceleration_m_s2': rms(record.body_acceleration_m_s2),
        'peak_body_acceleration_m_s2': peak(record.body_acceleration_m_s2),
        'peak_body_displacement_m': peak(record.sprung_position_m),
        'rms_dynamic_tire_load_n': rms_dyn,
        'dynamic_tire_load_ratio': rms_dyn / w if w > 0.0 else float('nan'),
        'min_tire_load_n': float(np.min(record.tire_force_n)),
        'rms_suspension_travel_m': rms(travel),
        'mptp_suspension_travel_m': mptp(travel),
        'max_suspension_travel_m': peak(travel),
        'rms_actuator_force_n': rms(record.actuator_force_n),
    }


#: Metrics where a lower value is better (all of the above except the minimum tire load).
LOWER_IS_BETTER = frozenset(
    {
        'rms_body_acceleration_m_s2',
        'peak_body_acceleration_m_s2',
        'peak_body_displacement_m',
        'rms_dynamic_tire_load_n',
        'dynamic_tire_load_ratio',
        'rms_suspension_travel_m',
        'mptp_suspension_travel_m',
        'max_suspension_travel_m',
    }
)

#: Metrics where a higher value is better.
HIGHER_IS_BETTER = frozenset({'min_tire_load_n'})
