"""Which metrics a study reports: the default set and the keys a user picks (``--metric``).

Every key is an entry of the quarter car's metric registry
(:data:`~suspension_ros.metrics.registry.METRICS`), computed by
:func:`~suspension_ros.metrics.ride.full_metrics` as ``suspension-analyze`` computes it for a bag.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

from suspension_ros.metrics.registry import BODY_METRICS, LOG_METRICS, METRICS
from suspension_ros.studies.spec import SpecError

#: The default metrics: ride comfort (ISO 2631-1 Wk-weighted r.m.s. body acceleration a_w), road
#: holding (r.m.s. dynamic tire load over the static load), the packaging limit (largest travel
#: from static equilibrium), actuator effort (r.m.s. force) and the power it needs (peak power:
#: what sizes the supply; the registry's mean power is signed, delivered and absorbed cancel).
DEFAULT_METRICS = (
    'wk_rms_m_s2',
    'dynamic_tire_load_ratio',
    'max_suspension_travel_m',
    'rms_actuator_force_n',
    'peak_actuator_power_w',
    # Where present: full_metrics gives these only for an actuator that reports its flow
    # (pneumatic: air, hydraulic: oil); a column no variant has is left out of the table.
    'air_consumed_kg',
    'oil_consumed_m3',
)

#: What the plots show by default: comfort (x) against road holding (y).
DEFAULT_X_METRIC = 'wk_rms_m_s2'
DEFAULT_Y_METRIC = 'dynamic_tire_load_ratio'

ALL = 'all'


def check_metric(key: str, what: str = '--metric') -> str:
    """``key`` if it is a quarter-car metric of the registry.

    Raises
    ------
    SpecError
        A vehicle body's or a log's metric, or an unknown key (with the closest keys).
    """
    if key in METRICS:
        return key
    if key in BODY_METRICS or key in LOG_METRICS:
        kind = 'a vehicle body' if key in BODY_METRICS else "a vehicle log's IMU"
        raise SpecError(f'{what} {key}: a metric of {kind}; a study reports quarter-car metrics')
    close = difflib.get_close_matches(key, list(METRICS), n=3, cutoff=0.5)
    hint = f'; did you mean {" or ".join(close)}?' if close else ''
    raise SpecError(
        f'{what} {key}: not a metric{hint} (the keys: suspension_ros/metrics/registry.py, '
        f'docs/analysis.md; or {ALL})'
    )


def resolve_metrics(requested: Iterable[str], extra: Iterable[str] = ()) -> tuple[str, ...]:
    """The metric keys of a study, in order, without repeats.

    Parameters
    ----------
    requested : iterable of str
        ``--metric`` values, each a key, a comma-separated list of keys, or ``all`` (every
        quarter-car metric); none: :data:`DEFAULT_METRICS`.
    extra : iterable of str
        Keys the study needs anyway (the plots' axes), appended when not requested.

    Raises
    ------
    SpecError
        A key that is not a quarter-car metric (:func:`check_metric`).
    """
    keys: list[str] = []
    for item in requested:
        for key in (k.strip() for k in item.split(',')):
            if not key:
                continue
            keys.extend(METRICS if key == ALL else [check_metric(key)])
    if not keys:
        keys = list(DEFAULT_METRICS)
    keys.extend(check_metric(k, 'plot axis') for k in extra)
    return tuple(dict.fromkeys(keys))
