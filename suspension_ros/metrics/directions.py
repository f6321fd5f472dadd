"""Which way is better for each metric of :func:`~suspension_ros.metrics.ride.full_metrics`.

For the improvement % over a baseline (seed 002 eq. 4.7, signed: positive = better). Metrics in
neither set (times of peaks, frequencies, coherences, signed peaks, energies, the comfort label)
get no improvement: "better" has no single direction for them.
"""

from __future__ import annotations

__all__ = ['FULL_HIGHER_IS_BETTER', 'FULL_LOWER_IS_BETTER']


def _weighted(prefix: str) -> set[str]:
    return {prefix + name for name in ('rms_m_s2', 'peak_m_s2', 'mtvv_m_s2', 'vdv_m_s175')}


#: Lower is better: comfort, dynamic load, lift-off, travel, time on stops, settling, effort.
FULL_LOWER_IS_BETTER = frozenset(
    _weighted('wk_')
    | _weighted('wd_')
    | {
        'rms_dynamic_tire_load_n',
        'dynamic_tire_load_ratio',
        'lift_off_count',
        'lift_off_time_s',
        'lift_off_fraction',
        'longest_lift_off_s',
        'rms_suspension_travel_m',
        'mptp_suspension_travel_m',
        'max_suspension_travel_m',
        'max_extension_m',
        'max_compression_m',
        'compression_bump_stop_time_s',
        'rebound_bump_stop_time_s',
        'body_settling_time_s',
        'body_acceleration_rms_primary_m_s2',
        'body_acceleration_rms_secondary_m_s2',
        'body_transmissibility_peak',
        'rms_actuator_force_n',
        'peak_actuator_force_n',
        'peak_actuator_power_w',
        'air_consumed_kg',
        'oil_consumed_m3',
    }
)

#: Higher is better: the smallest contact force, and damping of the body's transient.
FULL_HIGHER_IS_BETTER = frozenset({'min_tire_load_n', 'body_damping_ratio', 'body_log_decrement'})
