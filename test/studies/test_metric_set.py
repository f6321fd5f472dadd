"""Which metrics a study reports: defaults, --metric keys, all, and refusals."""

from __future__ import annotations

import pytest

from suspension_ros.metrics.registry import METRICS
from suspension_ros.studies.metric_set import DEFAULT_METRICS, check_metric, resolve_metrics
from suspension_ros.studies.spec import SpecError


def test_defaults_are_registry_keys_for_comfort_road_holding_travel_and_effort() -> None:
    assert resolve_metrics([]) == DEFAULT_METRICS
    assert all(key in METRICS for key in DEFAULT_METRICS)
    assert DEFAULT_METRICS[:4] == (
        'wk_rms_m_s2',
        'dynamic_tire_load_ratio',
        'max_suspension_travel_m',
        'rms_actuator_force_n',
    )


def test_picked_keys_in_order_without_repeats_and_the_plot_axes_appended() -> None:
    keys = resolve_metrics(
        ['rms_body_acceleration_m_s2,wk_vdv_m_s175', 'rms_body_acceleration_m_s2'],
        ('wk_rms_m_s2', 'wk_vdv_m_s175'),
    )
    assert keys == ('rms_body_acceleration_m_s2', 'wk_vdv_m_s175', 'wk_rms_m_s2')
    assert resolve_metrics(['all']) == tuple(METRICS)


@pytest.mark.parametrize(
    ('key', 'fragment'),
    [
        ('wk_rms', 'did you mean wk_rms_m_s2'),
        ('rms_pitch_rad', 'a metric of a vehicle body'),
        ('imu_z_rms_m_s2', "a vehicle log's IMU"),
        ('nonsense_metric_xyz', 'not a metric'),
    ],
)
def test_refused_keys(key: str, fragment: str) -> None:
    with pytest.raises(SpecError, match=fragment) as info:
        check_metric(key)
    assert str(info.value).startswith(f'--metric {key}: ')
