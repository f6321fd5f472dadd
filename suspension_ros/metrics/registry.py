"""The metric registry: one entry per metric key, with its unit, direction, label and group.

Everything that names, labels or compares a metric reads this table: the entry builders of
:func:`~suspension_ros.metrics.ride.full_metrics` (one group each), the improvement rule
(:func:`~suspension_ros.metrics.comparison.improvements`: the direction), and every output, the
text tables, CSV, Markdown and JSON of ``suspension-analyze``, the tables of ``suspension-sim``
and the demo, and the plots (label and unit). A key that is not here is an error, not a guess.

Directions (for the improvement % over a baseline, positive = better): ``'lower'`` or
``'higher'`` is better, or None where "better" has no single direction (signed peaks, times of
peaks, frequencies, coherences, energies, the ratios that choose an ISO method, the comfort label).
The entry's ``why`` says what decided a direction where it is not plain.

Three tables, one key space: :data:`METRICS`, what
:func:`~suspension_ros.metrics.ride.full_metrics` reports for a quarter car (and for each corner
of a vehicle); :data:`BODY_METRICS`, what
:func:`~suspension_ros.metrics.vehicle_body.body_metrics` reports for a vehicle's body (heave,
pitch, roll at the CG); and :data:`LOG_METRICS`, what
:func:`~suspension_ros.metrics.imu.imu_metrics` reports for the IMU of a log from a real vehicle.
:func:`metric` looks a key up in all three; no key is in two.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

__all__ = [
    'BODY_GROUPS',
    'BODY_METRICS',
    'GROUPS',
    'HIGHER',
    'LOG_GROUPS',
    'LOG_METRICS',
    'LOWER',
    'METRICS',
    'SUMMARY_KEYS',
    'Direction',
    'Metric',
    'MetricValue',
    'metric',
]

#: A metric value: a number, or text (the comfort category).
MetricValue = float | int | str

#: Which way is better; None: no single direction.
Direction = Literal['lower', 'higher'] | None
LOWER: Direction = 'lower'
HIGHER: Direction = 'higher'

#: Groups, in the order ``full_metrics`` reports them (one entry builder each in ``ride.py``).
BODY = 'body motion'
COMFORT = 'ride comfort'
ROAD_HOLDING = 'road holding'
TRAVEL = 'suspension travel'
TRANSIENT = 'transient'
ACTUATOR = 'actuator'
SPECTRA = 'spectra'
GROUPS = (BODY, COMFORT, ROAD_HOLDING, TRAVEL, TRANSIENT, ACTUATOR, SPECTRA)

#: Groups of the vehicle body's metrics, in the order ``body_metrics`` reports them.
BODY_HEAVE = 'body heave'
BODY_ATTITUDE = 'body pitch and roll'
BODY_COMFORT = 'body ride comfort'
BODY_GROUPS = (BODY_HEAVE, BODY_ATTITUDE, BODY_COMFORT)

#: Groups of the metrics of a vehicle log's IMU, in the order ``imu_metrics`` reports them.
LOG_RECORD = 'imu record'
LOG_MOTION = 'imu acceleration'
LOG_COMFORT = 'imu ride comfort'
LOG_SPECTRA = 'imu spectra'
LOG_GROUPS = (LOG_RECORD, LOG_MOTION, LOG_COMFORT, LOG_SPECTRA)


@dataclass(frozen=True)
class Metric:
    """One metric.

    Attributes
    ----------
    key : str
        The key in the metric dicts (``rms_body_acceleration_m_s2``).
    unit : str
        Unit as printed (``m/s^2``); ``-`` when dimensionless, ``text`` for a label.
    direction : {'lower', 'higher'} or None
        Which way is better, for the improvement %; None: no improvement is given.
    label : str
        Words for a row heading, without the unit (``rms body acceleration``).
    group : str
        One of :data:`GROUPS`.
    why : str
        Why the direction is what it is, where a reader could expect another.
    """

    key: str
    unit: str
    direction: Direction
    label: str
    group: str
    why: str = ''

    @property
    def heading(self) -> str:
        """Label with the unit in brackets: ``rms body acceleration [m/s^2]``."""
        return f'{self.label} [{self.unit}]'


def _comfort(weighting: str) -> list[Metric]:
    """ISO 2631-1 entries of one weighting (``wk`` vertical, ``wd`` horizontal)."""
    w = weighting
    ratio_why = 'a check of which ISO 2631-1 method applies (clause 6.3.3), not a quality'
    return [
        Metric(f'{w}_rms_m_s2', 'm/s^2', LOWER, f'{w} rms', COMFORT),
        Metric(f'{w}_peak_m_s2', 'm/s^2', LOWER, f'{w} peak', COMFORT),
        Metric(f'{w}_crest_factor', '-', None, f'{w} crest factor', COMFORT, ratio_why),
        Metric(f'{w}_mtvv_m_s2', 'm/s^2', LOWER, f'{w} mtvv', COMFORT),
        Metric(f'{w}_vdv_m_s175', 'm/s^1.75', LOWER, f'{w} vdv', COMFORT),
        Metric(f'{w}_mtvv_ratio', '-', None, f'{w} mtvv ratio', COMFORT, ratio_why),
        Metric(f'{w}_vdv_ratio', '-', None, f'{w} vdv ratio', COMFORT, ratio_why),
    ]


_SIGNED_PEAK = 'signed, about the final value: its size is a response, not a goal'
_TIME = 'a time stamp of the response, not a quality'

_ENTRIES: list[Metric] = [
    Metric('rms_body_acceleration_m_s2', 'm/s^2', LOWER, 'rms body acceleration', BODY),
    Metric('peak_body_acceleration_m_s2', 'm/s^2', LOWER, 'peak body acceleration', BODY),
    Metric('peak_body_displacement_m', 'm', LOWER, 'peak body displacement', BODY),
    *_comfort('wk'),
    *_comfort('wd'),
    Metric(
        'comfort_category',
        'text',
        None,
        'comfort category',
        COMFORT,
        'a label (ISO 2631-1 Annex C); a_w carries the number',
    ),
    Metric('rms_dynamic_tire_load_n', 'N', LOWER, 'rms dynamic tire load', ROAD_HOLDING),
    Metric('dynamic_tire_load_ratio', '-', LOWER, 'dynamic tire load ratio', ROAD_HOLDING),
    Metric(
        'min_tire_load_n',
        'N',
        HIGHER,
        'min tire load',
        ROAD_HOLDING,
        'the smallest contact force: the more the tire keeps, the better it grips',
    ),
    Metric('lift_off_count', '-', LOWER, 'lift off count', ROAD_HOLDING),
    Metric('lift_off_time_s', 's', LOWER, 'lift off time', ROAD_HOLDING),
    Metric('lift_off_fraction', '-', LOWER, 'lift off fraction', ROAD_HOLDING),
    Metric('longest_lift_off_s', 's', LOWER, 'longest lift off', ROAD_HOLDING),
    Metric('rms_suspension_travel_m', 'm', LOWER, 'rms suspension travel', TRAVEL),
    Metric('mptp_suspension_travel_m', 'm', LOWER, 'mptp suspension travel', TRAVEL),
    Metric('max_suspension_travel_m', 'm', LOWER, 'max suspension travel', TRAVEL),
    Metric('max_extension_m', 'm', LOWER, 'max extension', TRAVEL),
    Metric('max_compression_m', 'm', LOWER, 'max compression', TRAVEL),
    Metric('compression_bump_stop_time_s', 's', LOWER, 'compression bump stop time', TRAVEL),
    Metric('rebound_bump_stop_time_s', 's', LOWER, 'rebound bump stop time', TRAVEL),
    *(
        m
        for i in (1, 2, 3)
        for m in (
            Metric(f'body_peak_{i}_m', 'm', None, f'body peak {i}', TRANSIENT, _SIGNED_PEAK),
            Metric(f'body_peak_{i}_time_s', 's', None, f'body peak {i} time', TRANSIENT, _TIME),
        )
    ),
    Metric('body_settling_time_s', 's', LOWER, 'body settling time', TRANSIENT),
    Metric(
        'body_log_decrement',
        '-',
        HIGHER,
        'body log decrement',
        TRANSIENT,
        'the faster the body ring-down decays, the better damped the body is',
    ),
    Metric(
        'body_damping_ratio',
        '-',
        HIGHER,
        'body damping ratio',
        TRANSIENT,
        'the faster the body ring-down decays, the better damped the body is',
    ),
    *(
        Metric(
            f'body_acceleration_peak_{i}_m_s2',
            'm/s^2',
            None,
            f'body acceleration peak {i}',
            TRANSIENT,
            'signed, about 0: the size of the first peaks is in peak body acceleration',
        )
        for i in (1, 2)
    ),
    Metric(
        'rms_actuator_force_n',
        'N',
        LOWER,
        'rms actuator force',
        ACTUATOR,
        'actuator effort is a cost: at equal comfort and road holding the controller that needs '
        'less force is better (a smaller actuator, less energy from the supply); over a passive '
        'baseline, which has no force, the improvement is undefined (n/a)',
    ),
    Metric(
        'peak_actuator_force_n',
        'N',
        LOWER,
        'peak actuator force',
        ACTUATOR,
        'sizes the actuator: a cost, as the rms force',
    ),
    Metric(
        'mean_actuator_power_w',
        'W',
        None,
        'mean actuator power',
        ACTUATOR,
        'signed: delivered (> 0) and absorbed (< 0) power cancel in the mean',
    ),
    Metric(
        'peak_actuator_power_w',
        'W',
        LOWER,
        'peak actuator power',
        ACTUATOR,
        'sizes the power supply: a cost, as the rms force',
    ),
    *(
        Metric(
            f'actuator_energy_{part}_j',
            'J',
            None,
            f'actuator energy {part}',
            ACTUATOR,
            'bookkeeping of the work done on and by the masses; the supply\'s share is in '
            'air or oil consumed',
        )
        for part in ('positive', 'negative', 'net')
    ),
    Metric('air_consumed_kg', 'kg', LOWER, 'air consumed', ACTUATOR, 'taken from the supply'),
    Metric('oil_consumed_m3', 'm^3', LOWER, 'oil consumed', ACTUATOR, 'taken from the supply'),
    Metric(
        'valve_opening_count',
        '-',
        LOWER,
        'valve openings',
        ACTUATOR,
        'each opening (shut to open, after the solenoid delay) is a switching cycle of the '
        'solenoids and a puff of air: wear and noise, a cost like the air consumed',
    ),
    Metric(
        'valve_open_fraction',
        '-',
        LOWER,
        'valve open fraction',
        ACTUATOR,
        'the share of the run the valve lets air in or out: a cost, as the openings',
    ),
    Metric(
        'body_acceleration_rms_primary_m_s2',
        'm/s^2',
        LOWER,
        'body acceleration rms primary',
        SPECTRA,
    ),
    Metric(
        'body_acceleration_rms_secondary_m_s2',
        'm/s^2',
        LOWER,
        'body acceleration rms secondary',
        SPECTRA,
    ),
    Metric('body_transmissibility_peak', '-', LOWER, 'body transmissibility peak', SPECTRA),
    Metric(
        'body_transmissibility_peak_hz',
        'Hz',
        None,
        'body transmissibility peak frequency',
        SPECTRA,
        'where the peak is, not how large',
    ),
    Metric(
        'body_transmissibility_peak_coherence',
        '-',
        None,
        'body transmissibility peak coherence',
        SPECTRA,
        'how far the peak can be trusted, not a quality of the suspension',
    ),
]

#: Every metric, key -> entry, in the order ``full_metrics`` reports them.
METRICS: dict[str, Metric] = {m.key: m for m in _ENTRIES}

#: The headline metrics of a run (seed 002 Tables 4.6-4.8, body peaks, actuator effort), in
#: this order: what ``ride_metrics`` returns, and the rows of
#: the ``suspension-sim`` and demo tables.
SUMMARY_KEYS = (
    'rms_body_acceleration_m_s2',
    'peak_body_acceleration_m_s2',
    'peak_body_displacement_m',
    'rms_dynamic_tire_load_n',
    'dynamic_tire_load_ratio',
    'min_tire_load_n',
    'rms_suspension_travel_m',
    'mptp_suspension_travel_m',
    'max_suspension_travel_m',
    'rms_actuator_force_n',
)


_DEG = (
    'the same angle in degrees, for reading; the rad entry (the SI value) carries the '
    'improvement, so it is not given twice'
)
_ISO_RATIO = 'a check of which ISO 2631-1 method applies (clause 6.3.3), not a quality'


def _angle(axis: str) -> list[Metric]:
    """RMS and peak of one body angle (rad and deg) and the RMS of its rate."""
    return [
        Metric(f'rms_{axis}_rad', 'rad', LOWER, f'rms {axis} angle', BODY_ATTITUDE),
        Metric(f'rms_{axis}_deg', 'deg', None, f'rms {axis} angle', BODY_ATTITUDE, _DEG),
        Metric(f'peak_{axis}_rad', 'rad', LOWER, f'peak {axis} angle', BODY_ATTITUDE),
        Metric(f'peak_{axis}_deg', 'deg', None, f'peak {axis} angle', BODY_ATTITUDE, _DEG),
        Metric(f'rms_{axis}_rate_rad_s', 'rad/s', LOWER, f'rms {axis} rate', BODY_ATTITUDE),
    ]


_BODY_ENTRIES: list[Metric] = [
    Metric('rms_heave_m', 'm', LOWER, 'rms heave', BODY_HEAVE),
    Metric('peak_heave_m', 'm', LOWER, 'peak heave', BODY_HEAVE),
    Metric('rms_heave_acceleration_m_s2', 'm/s^2', LOWER, 'rms heave acceleration', BODY_HEAVE),
    Metric('peak_heave_acceleration_m_s2', 'm/s^2', LOWER, 'peak heave acceleration', BODY_HEAVE),
    *_angle('pitch'),
    *_angle('roll'),
    Metric('heave_wk_rms_m_s2', 'm/s^2', LOWER, 'heave wk rms', BODY_COMFORT),
    Metric('heave_wk_peak_m_s2', 'm/s^2', LOWER, 'heave wk peak', BODY_COMFORT),
    Metric('heave_wk_crest_factor', '-', None, 'heave wk crest factor', BODY_COMFORT, _ISO_RATIO),
    Metric('heave_wk_mtvv_m_s2', 'm/s^2', LOWER, 'heave wk mtvv', BODY_COMFORT),
    Metric('heave_wk_vdv_m_s175', 'm/s^1.75', LOWER, 'heave wk vdv', BODY_COMFORT),
    Metric('heave_wk_mtvv_ratio', '-', None, 'heave wk mtvv ratio', BODY_COMFORT, _ISO_RATIO),
    Metric('heave_wk_vdv_ratio', '-', None, 'heave wk vdv ratio', BODY_COMFORT, _ISO_RATIO),
    Metric(
        'pitch_we_rms_rad_s2',
        'rad/s^2',
        LOWER,
        'pitch we rms',
        BODY_COMFORT,
        'We-weighted r.m.s. of the pitch acceleration (ISO 2631-1 rotational weighting)',
    ),
    Metric(
        'roll_we_rms_rad_s2',
        'rad/s^2',
        LOWER,
        'roll we rms',
        BODY_COMFORT,
        'We-weighted r.m.s. of the roll acceleration (ISO 2631-1 rotational weighting)',
    ),
    Metric(
        'vibration_total_value_z_roll_pitch_m_s2',
        'm/s^2',
        LOWER,
        'vibration total value a_v (z, roll, pitch)',
        BODY_COMFORT,
        'ISO 2631-1 clause 8.2.3 over the axes the model has: heave (Wk, k = 1), roll and pitch '
        '(We, k = 0.63 and 0.40 m/rad); x, y and yaw are not modelled, so not the six-axis a_v',
    ),
    Metric(
        'body_comfort_category',
        'text',
        None,
        'comfort category of a_v',
        BODY_COMFORT,
        'a label (ISO 2631-1 Annex C) of the vibration total value; a_v carries the number',
    ),
]

#: Every metric of a vehicle body, key -> entry, in the order ``body_metrics`` reports them.
BODY_METRICS: dict[str, Metric] = {m.key: m for m in _BODY_ENTRIES}

_OFFSET = 'the mean taken off before weighting (gravity, sensor bias, mount tilt), not a quality'
_RECORD = 'a fact of the record, not a quality'
_LOG_AXES = (('x', 'wd'), ('y', 'wd'), ('z', 'wk'))


def _log_comfort(axis: str, w: str) -> list[Metric]:
    """ISO 2631-1 entries of one translational IMU axis with its weighting."""
    p, words = f'imu_{axis}_{w}_', f'imu {axis} {w}'
    return [
        Metric(p + 'rms_m_s2', 'm/s^2', LOWER, f'{words} rms', LOG_COMFORT),
        Metric(p + 'peak_m_s2', 'm/s^2', LOWER, f'{words} peak', LOG_COMFORT),
        Metric(p + 'crest_factor', '-', None, f'{words} crest factor', LOG_COMFORT, _ISO_RATIO),
        Metric(p + 'mtvv_m_s2', 'm/s^2', LOWER, f'{words} mtvv', LOG_COMFORT),
        Metric(p + 'vdv_m_s175', 'm/s^1.75', LOWER, f'{words} vdv', LOG_COMFORT),
        Metric(p + 'mtvv_ratio', '-', None, f'{words} mtvv ratio', LOG_COMFORT, _ISO_RATIO),
        Metric(p + 'vdv_ratio', '-', None, f'{words} vdv ratio', LOG_COMFORT, _ISO_RATIO),
    ]


_LOG_ENTRIES: list[Metric] = [
    Metric('imu_sample_rate_hz', 'Hz', None, 'imu sample rate', LOG_RECORD, _RECORD),
    Metric('imu_duration_s', 's', None, 'imu duration', LOG_RECORD, _RECORD),
    *(
        Metric(f'imu_{a}_mean_m_s2', 'm/s^2', None, f'imu {a} mean taken off', LOG_RECORD, _OFFSET)
        for a, _ in _LOG_AXES
    ),
    *(
        m
        for a, _ in _LOG_AXES
        for m in (
            Metric(f'imu_{a}_rms_m_s2', 'm/s^2', LOWER, f'imu {a} rms acceleration', LOG_MOTION),
            Metric(f'imu_{a}_peak_m_s2', 'm/s^2', LOWER, f'imu {a} peak acceleration', LOG_MOTION),
        )
    ),
    *(m for a, w in _LOG_AXES for m in _log_comfort(a, w)),
    *(
        Metric(
            f'imu_{rotation}_we_rms_rad_s2',
            'rad/s^2',
            LOWER,
            f'imu {rotation} we rms',
            LOG_COMFORT,
            f'We-weighted r.m.s. of the {rotation} acceleration, the angular velocity '
            'differentiated (ISO 2631-1 rotational weighting)',
        )
        for rotation in ('roll', 'pitch', 'yaw')
    ),
    Metric(
        'imu_vibration_total_value_m_s2',
        'm/s^2',
        LOWER,
        'imu vibration total value a_v',
        LOG_COMFORT,
        'ISO 2631-1 clause 8.2.3 over the axes the IMU measured (k = 1 for x, y, z; 0.63, 0.40, '
        '0.20 m/rad for roll, pitch, yaw): the axes are listed beside it',
    ),
    Metric(
        'imu_vibration_total_value_axes',
        'text',
        None,
        'imu a_v over the axes',
        LOG_COMFORT,
        'which axes a_v sums: the ones measured',
    ),
    Metric(
        'imu_comfort_category',
        'text',
        None,
        'imu comfort category of a_v',
        LOG_COMFORT,
        'a label (ISO 2631-1 Annex C) of the vibration total value; a_v carries the number',
    ),
    Metric('imu_z_rms_primary_m_s2', 'm/s^2', LOWER, 'imu z rms primary 0.5-5 Hz', LOG_SPECTRA),
    Metric('imu_z_rms_secondary_m_s2', 'm/s^2', LOWER, 'imu z rms secondary 5-25 Hz', LOG_SPECTRA),
]

#: Every metric of a vehicle log's IMU, key -> entry, in the order ``imu_metrics`` reports them.
LOG_METRICS: dict[str, Metric] = {m.key: m for m in _LOG_ENTRIES}


def metric(key: str) -> Metric:
    """The registry entry of ``key`` (:data:`METRICS`, :data:`BODY_METRICS`, :data:`LOG_METRICS`).

    Raises
    ------
    KeyError
        ``key`` is not a registered metric.
    """
    for table in (METRICS, BODY_METRICS, LOG_METRICS):
        if key in table:
            return table[key]
    raise KeyError(
        f'metric {key!r} is not in the metric registry (suspension_ros/metrics/registry.py)'
    )
