"""Ride comfort, road holding and suspension travel metrics of a run (SI units).

- RMS body acceleration, m/s^2: ``rms(a_s)``, gravity excluded (ride comfort, seed 002 Table 4.6).
- Dynamic tire load, N: ``F_t - W`` with W the static load; its RMS (seed 002 Table 4.7) and
  its ratio to W (dimensionless; 1 means the contact force swings by the whole static load).
- Suspension travel, m: deflection ``z_s - z_u`` from static equilibrium; RMS, MPTP
  (seed 002 Table 4.8) and the largest magnitude.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from suspension_ros.core.run_record import RunRecord
from suspension_ros.metrics.actuator_metrics import (
    ActuatorEnergy,
    ValveActivity,
    actuator_energy,
    consumption,
    force_statistics,
    valve_activity,
)
from suspension_ros.metrics.basic import peak, rms
from suspension_ros.metrics.finite import check_finite
from suspension_ros.metrics.iso2631 import (
    ComfortMetrics,
    comfort_category_text,
    comfort_metrics,
    comfort_values,
)
from suspension_ros.metrics.registry import SUMMARY_KEYS, MetricValue
from suspension_ros.metrics.road_holding import (
    LiftOff,
    TravelMetrics,
    bump_stop_time_s,
    lift_off,
    min_tire_load_n,
    rms_dynamic_tire_load_n,
    travel_metrics,
)
from suspension_ros.metrics.spectra import (
    MIN_WELCH_SEGMENTS,
    H1Estimate,
    band_rms,
    h1_transmissibility,
    segment_shortfall,
    welch_psd,
    welch_segments,
)
from suspension_ros.metrics.transients import (
    Peaks,
    damping_ratio_from_decrement,
    find_peaks_about,
    log_decrement,
    settling_time_s,
)


def static_tire_load_n(record: RunRecord) -> float:
    """Static tire load W, N: the record's own value, else the mean tire force.

    The fallback is exact for a run that starts and ends at rest: the time average of the total
    tire force equals the weight, since the momentum change over the run is zero.
    """
    if record.static_tire_load_n is not None:
        return float(record.static_tire_load_n)
    return float(np.mean(record.tire_force_n))


#: The channels ride_metrics reads (each must be finite).
RIDE_CHANNELS = (
    'body_acceleration_m_s2',
    'sprung_position_m',
    'unsprung_position_m',
    'tire_force_n',
)
#: The channels full_metrics reads (each must be finite).
FULL_CHANNELS = (
    'time_s',
    'road_height_m',
    'sprung_position_m',
    'sprung_velocity_m_s',
    'unsprung_position_m',
    'unsprung_velocity_m_s',
    'tire_force_n',
    'body_acceleration_m_s2',
    'actuator_force_n',
)


def ride_metrics(record: RunRecord) -> dict[str, float]:
    """The headline metrics of one run (registry ``SUMMARY_KEYS``), key -> value.

    The same values as the entries of :func:`full_metrics`, from the same functions; it needs
    only the channels it reads and no minimum length.

    Raises
    ------
    NonFiniteError
        A channel it reads holds NaN or infinite samples (which, how many, the first time).
    """
    check_finite(record, 'ride_metrics', RIDE_CHANNELS)
    w = static_tire_load_n(record)
    entries: dict[str, float] = {
        **body_motion_entries(record.body_acceleration_m_s2, record.sprung_position_m),
        **tire_load_entries(
            rms_dynamic_tire_load_n(record.tire_force_n, w),
            w,
            min_tire_load_n(record.tire_force_n),
        ),
        **travel_entries(travel_metrics(record.deflection_m), float('nan'), float('nan')),
        'rms_actuator_force_n': force_statistics(record.actuator_force_n)[0],
    }
    return {key: entries[key] for key in SUMMARY_KEYS}


#: full_metrics needs this many samples at least (the Welch PSD and the peak finder need some).
MIN_SAMPLES = 16


def check_length(n: int) -> None:
    """Raise ValueError when a run of ``n`` samples is shorter than :data:`MIN_SAMPLES`."""
    if n < MIN_SAMPLES:
        raise ValueError(f'full_metrics: need at least {MIN_SAMPLES} samples, the record has {n}')


#: Actuator channel of a flow -> the consumption metric it gives: the mass flow a pneumatic
#: actuator reports (kg/s, into the chamber positive) and the supply flow of a hydraulic valve
#: (m^3/s), in the order they are looked for.
FLOW_METRICS: tuple[tuple[str, str], ...] = (
    ('mass_flow_kg_s', 'air_consumed_kg'),
    ('supply_flow_m3_s', 'oil_consumed_m3'),
)


def consumption_flow(channels: Mapping[str, np.ndarray]) -> tuple[str, np.ndarray] | None:
    """The flow a run's consumption is computed from: ``(metric key, flow (N,))``, or None.

    The first :data:`FLOW_METRICS` channel present in ``channels`` (an actuator's named channels)
    with every sample finite.
    """
    for channel, key in FLOW_METRICS:
        flow = channels.get(channel)
        if flow is not None and np.all(np.isfinite(flow)):
            return key, flow
    return None


#: The actuator channel of a valve opening (-, 0 shut): a pneumatic actuator's, after the
#: solenoid delay. Where a record has it, full_metrics gives the valve activity entries.
VALVE_CHANNEL = 'valve_opening'


def valve_entries(activity: ValveActivity) -> dict[str, float | int]:
    """Valve openings (a count) and the share of the run the valve is open (-)."""
    return {
        'valve_opening_count': activity.openings,
        'valve_open_fraction': activity.open_fraction,
    }


def body_motion_entries(
    body_acceleration_m_s2: np.ndarray, body_m: np.ndarray
) -> dict[str, float]:
    """Unweighted RMS and peak body acceleration (m/s^2) and the peak body displacement (m)."""
    return {
        'rms_body_acceleration_m_s2': rms(body_acceleration_m_s2),
        'peak_body_acceleration_m_s2': peak(body_acceleration_m_s2),
        'peak_body_displacement_m': peak(body_m),
    }


def comfort_entries(iso: ComfortMetrics) -> dict[str, float | str]:
    """ISO 2631-1 results as metric entries (keys prefixed by the weighting, ``wk_``/``wd_``).

    ``comfort_category``: the Annex C labels, with the ISO 2631-1 6.2.1 / 6.3.3 criteria tripped
    beside them (:func:`~suspension_ros.metrics.iso2631.comfort_category_text`).
    """
    return {
        **comfort_values(iso, iso.weighting + '_'),
        'comfort_category': comfort_category_text(iso.comfort, iso.basic_method_exceeded),
    }


def tire_load_entries(
    rms_dynamic_n: float, static_load_n: float, min_load_n: float
) -> dict[str, float]:
    """RMS dynamic tire load (N), its ratio to the static load W (-; NaN if W <= 0), min load."""
    return {
        'rms_dynamic_tire_load_n': rms_dynamic_n,
        'dynamic_tire_load_ratio': rms_dynamic_n / static_load_n
        if static_load_n > 0.0
        else float('nan'),
        'min_tire_load_n': min_load_n,
    }


def road_holding_entries(
    rms_dynamic_n: float, static_load_n: float, min_load_n: float, lo: LiftOff
) -> dict[str, float | int]:
    """Tire load entries (:func:`tire_load_entries`) and the lift-off entries."""
    return {
        **tire_load_entries(rms_dynamic_n, static_load_n, min_load_n),
        'lift_off_count': lo.count,
        'lift_off_time_s': lo.time_s,
        'lift_off_fraction': lo.fraction,
        'longest_lift_off_s': lo.longest_s,
    }


def travel_entries(
    tr: TravelMetrics, compression_stop_s: float, rebound_stop_s: float
) -> dict[str, float]:
    """Suspension travel entries (m) and the time on each bump stop (s, NaN without clearances)."""
    return {
        'rms_suspension_travel_m': tr.rms_m,
        'mptp_suspension_travel_m': tr.mptp_m,
        'max_suspension_travel_m': tr.max_abs_m,
        'max_extension_m': tr.max_extension_m,
        'max_compression_m': tr.max_compression_m,
        'compression_bump_stop_time_s': compression_stop_s,
        'rebound_bump_stop_time_s': rebound_stop_s,
    }


def transient_entries(
    t_s: np.ndarray,
    body_m: np.ndarray,
    body_acceleration_m_s2: np.ndarray,
    t_event_s: float,
    settling_band_fraction: float = 0.05,
) -> dict[str, float]:
    """Body peaks A_i and times, settling time, log decrement, damping ratio, acceleration peaks.

    Peaks before ``t_event_s`` are the settled start, not the response, and are left out.
    """
    out: dict[str, float] = {}
    pk = find_peaks_about(body_m, t_s)
    after = pk.time_s >= t_event_s
    amps, times = pk.amplitude[after], pk.time_s[after]
    for i in range(3):
        out[f'body_peak_{i + 1}_m'] = float(amps[i]) if i < amps.size else float('nan')
        out[f'body_peak_{i + 1}_time_s'] = float(times[i]) if i < times.size else float('nan')
    if np.any(body_m != body_m[0]):
        settle = settling_time_s(
            body_m, t_s, band_fraction=settling_band_fraction, t_event_s=t_event_s
        )
        delta = log_decrement(Peaks(amps, times, pk.reference))
    else:
        settle, delta = 0.0, float('nan')
    out['body_settling_time_s'] = settle
    out['body_log_decrement'] = delta
    out['body_damping_ratio'] = (
        damping_ratio_from_decrement(delta) if np.isfinite(delta) else float('nan')
    )
    acc = body_acceleration_m_s2
    acc_peaks = (
        find_peaks_about(acc, t_s, reference=0.0).amplitude if np.any(acc != 0.0) else np.zeros(0)
    )
    for i in range(2):
        out[f'body_acceleration_peak_{i + 1}_m_s2'] = (
            float(acc_peaks[i]) if i < acc_peaks.size else float('nan')
        )
    return out


def actuator_entries(force_stats: tuple[float, float], e: ActuatorEnergy) -> dict[str, float]:
    """Actuator force (RMS, peak, N), power (W) and energy (J) entries."""
    f_rms, f_peak = force_stats
    return {
        'rms_actuator_force_n': f_rms,
        'peak_actuator_force_n': f_peak,
        'mean_actuator_power_w': e.mean_power_w,
        'peak_actuator_power_w': e.peak_power_w,
        'actuator_energy_positive_j': e.positive_j,
        'actuator_energy_negative_j': e.negative_j,
        'actuator_energy_net_j': e.net_j,
    }


def spectral_entries(
    f_hz: np.ndarray,
    body_acceleration_psd: np.ndarray,
    h1_body: H1Estimate | None,
    *,
    segments: int,
) -> dict[str, float]:
    """Ride-band RMS of the body acceleration and the peak of road -> body displacement H1.

    ``body_acceleration_psd`` (M,) on ``f_hz`` (M,): its RMS in the primary (0.5-5 Hz) and
    secondary (5-25 Hz) ride bands, m/s^2. ``h1_body``: the H1 estimate road height -> body
    displacement, or None when the road never moved; its largest finite magnitude in
    (0, 25] Hz (m/m), that bin's frequency (Hz) and coherence (-), NaN when there is none.
    ``segments``: the Welch segments both estimates averaged; below
    :data:`~suspension_ros.metrics.spectra.MIN_WELCH_SEGMENTS` every entry is NaN (one
    periodogram: coherence 1 by construction, no average; :func:`spectral_shortfall` says why).
    """
    out = {
        'body_acceleration_rms_primary_m_s2': float('nan'),
        'body_acceleration_rms_secondary_m_s2': float('nan'),
        'body_transmissibility_peak': float('nan'),
        'body_transmissibility_peak_hz': float('nan'),
        'body_transmissibility_peak_coherence': float('nan'),
    }
    if segments < MIN_WELCH_SEGMENTS:
        return out
    out['body_acceleration_rms_primary_m_s2'] = band_rms(f_hz, body_acceleration_psd, 0.5, 5.0)
    out['body_acceleration_rms_secondary_m_s2'] = band_rms(f_hz, body_acceleration_psd, 5.0, 25.0)
    if h1_body is not None:
        band = (h1_body.f_hz > 0.0) & (h1_body.f_hz <= 25.0) & np.isfinite(h1_body.magnitude)
        if np.any(band):
            k = np.flatnonzero(band)[int(np.argmax(h1_body.magnitude[band]))]
            out['body_transmissibility_peak'] = float(h1_body.magnitude[k])
            out['body_transmissibility_peak_hz'] = float(h1_body.f_hz[k])
            out['body_transmissibility_peak_coherence'] = float(h1_body.coherence[k])
    return out


#: The keys :func:`spectral_entries` gives (all NaN with too few Welch segments).
SPECTRAL_KEYS = (
    'body_acceleration_rms_primary_m_s2',
    'body_acceleration_rms_secondary_m_s2',
    'body_transmissibility_peak',
    'body_transmissibility_peak_hz',
    'body_transmissibility_peak_coherence',
)


def spectral_shortfall(n: int, fs_hz: float, segment_s: float = 10.0) -> str | None:
    """Why :func:`full_metrics` leaves the spectral entries out (NaN) for ``n`` samples, or None.

    ``full_metrics`` uses Welch segments of ``segment_s`` clipped to the record
    (:func:`~suspension_ros.metrics.spectra.welch_segments`); fewer than
    :data:`~suspension_ros.metrics.spectra.MIN_WELCH_SEGMENTS` give the reason
    (:func:`~suspension_ros.metrics.spectra.segment_shortfall`).
    """
    return segment_shortfall(welch_segments(n, fs_hz, segment_s), n / fs_hz, segment_s)


def full_metrics(
    record: RunRecord,
    *,
    weighting: str = 'wk',
    integration_time_s: float = 1.0,
    compression_clearance_m: float | None = None,
    rebound_clearance_m: float | None = None,
    lift_off_threshold_n: float = 0.0,
    settling_band_fraction: float = 0.05,
    t_event_s: float | None = None,
) -> dict[str, MetricValue]:
    """Every analysis metric of one run as a flat dict, key -> value (units in the keys).

    The record must be uniformly sampled; its sample period is the mean step of ``time_s``.
    Every key is an entry of the metric registry (:mod:`~suspension_ros.metrics.registry`), and
    the groups come in its order (formulas and conventions in ``docs/analysis.md`` and the
    modules named):

    - Body motion: unweighted RMS and peak body acceleration, peak body displacement.
    - ISO 2631-1 (:mod:`~suspension_ros.metrics.iso2631`) of the body acceleration, weighting
      ``weighting`` (prefix ``wk_`` or ``wd_``): a_w, peak, crest factor, MTVV (linear, tau =
      ``integration_time_s``), VDV, the MTVV and VDV ratios, and ``comfort_category`` (Annex C
      labels joined by ' / ' where the bands overlap).
    - Road holding and travel (:mod:`~suspension_ros.metrics.road_holding`): dynamic tire load,
      lift-off (``F_t <= lift_off_threshold_n``), travel; time on the bump stops when both
      clearances (m) are given, else NaN.
    - Transients of the body displacement (:mod:`~suspension_ros.metrics.transients`): the first
      three peaks A_i (m, about the final value) and t_i (s), settling time in a
      ``settling_band_fraction`` band, damping ratio by logarithmic decrement; the first two peaks
      of the body acceleration (about 0). ``t_event_s`` defaults to the first sample at which the
      road height leaves its initial value (the record's start if it never does). NaN where a
      signal has too few peaks.
    - Actuator (:mod:`~suspension_ros.metrics.actuator_metrics`): RMS and peak force, power on
      the deflection rate, energies; ``air_consumed_kg`` / ``oil_consumed_m3`` only when the
      record's actuator channels hold a finite flow (:func:`consumption_flow`); the valve
      openings and open fraction only when they hold a finite :data:`VALVE_CHANNEL`.
    - Spectra (:mod:`~suspension_ros.metrics.spectra`): body acceleration RMS in the primary
      (0.5-5 Hz) and secondary (5-25 Hz) ride bands from its Welch PSD; the peak of the H1
      transmissibility road height -> body displacement with its frequency and coherence. NaN
      for a record with fewer than ``MIN_WELCH_SEGMENTS`` 10 s Welch segments (shorter than
      25 s): :func:`spectral_shortfall` says why.

    Raises
    ------
    ValueError
        Fewer than :data:`MIN_SAMPLES` samples.
    NonFiniteError
        A channel it reads holds NaN or infinite samples (which, how many, the first time); a
        ValueError too.
    """
    n = len(record)
    check_length(n)
    check_finite(record, 'full_metrics', FULL_CHANNELS)
    t = record.time_s
    dt = float(t[-1] - t[0]) / (n - 1)
    fs = 1.0 / dt
    w = static_tire_load_n(record)
    out: dict[str, MetricValue] = {}

    out.update(body_motion_entries(record.body_acceleration_m_s2, record.sprung_position_m))
    out.update(
        comfort_entries(
            comfort_metrics(record.body_acceleration_m_s2, fs, weighting, integration_time_s)
        )
    )
    out.update(
        road_holding_entries(
            rms_dynamic_tire_load_n(record.tire_force_n, w),
            w,
            min_tire_load_n(record.tire_force_n),
            lift_off(record.tire_force_n, dt, lift_off_threshold_n),
        )
    )
    if compression_clearance_m is not None and rebound_clearance_m is not None:
        t_c, t_r = bump_stop_time_s(
            record.deflection_m, dt, compression_clearance_m, rebound_clearance_m
        )
    else:
        t_c = t_r = float('nan')
    out.update(travel_entries(travel_metrics(record.deflection_m), t_c, t_r))

    if t_event_s is None:
        moved = np.flatnonzero(record.road_height_m != record.road_height_m[0])
        t_event_s = float(t[moved[0]]) if moved.size else float(t[0])
    out.update(
        transient_entries(
            t,
            record.sprung_position_m,
            record.body_acceleration_m_s2,
            t_event_s,
            settling_band_fraction,
        )
    )
    out.update(
        actuator_entries(
            force_statistics(record.actuator_force_n),
            actuator_energy(
                record.actuator_force_n,
                record.sprung_velocity_m_s - record.unsprung_velocity_m_s,
                dt,
            ),
        )
    )
    if (flow := consumption_flow(record.actuator_channels)) is not None:
        key, q = flow
        out[key] = consumption(q, dt).consumed
    valve = record.actuator_channels.get(VALVE_CHANNEL)
    if valve is not None and np.all(np.isfinite(valve)):
        out.update(valve_entries(valve_activity(valve)))

    f_hz, psd = welch_psd(record.body_acceleration_m_s2, fs)
    road_moved = bool(np.any(record.road_height_m != record.road_height_m[0]))
    h1 = (
        h1_transmissibility(record.road_height_m, record.sprung_position_m, fs)
        if road_moved
        else None
    )
    out.update(spectral_entries(f_hz, psd, h1, segments=welch_segments(n, fs)))
    return out
