"""The vectorised road profiles against each profile's scalar ``sample(t)``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from suspension_ros.core.batch.roads import has_vectorised_form, read_table, sample_road
from suspension_ros.core.roads.factory import make_road
from suspension_ros.core.roads.params import RoadParams, RoadWheelParams
from suspension_ros.core.roads.periodic_table import PeriodicLinearTable
from suspension_ros.core.roads.sample import RoadProfile, RoadSample
from suspension_ros.core.roads.wheel import make_wheel_road

EXAMPLE_CSV = Path(__file__).resolve().parents[3] / 'config' / 'roads' / 'example_profile.csv'

#: Profiles as the road generator's parameters select them, each with its corner cases.
PROFILES: dict[str, RoadParams] = {
    'flat': RoadParams(profile='flat'),
    'step ramp': RoadParams(profile='step', start_time_s=0.5, step_rise_time_s=0.2),
    'step ideal down': RoadParams(
        profile='step', start_time_s=0.5, step_height_m=-0.03, step_rise_time_s=0.0
    ),
    'cosine bump': RoadParams(profile='cosine_bump', start_time_s=0.3, bump_length_m=2.0),
    'sine': RoadParams(profile='sine', start_time_s=0.2, sine_frequency_hz=3.0),
    'sine ramped': RoadParams(
        profile='sine', start_time_s=0.2, sine_frequency_hz=3.0, sine_ramp_cycles=2.5
    ),
    'sweep linear': RoadParams(
        profile='swept_sine', start_time_s=0.1, sweep_duration_s=1.5, sweep_end_hz=12.0
    ),
    'sweep exponential': RoadParams(
        profile='swept_sine',
        start_time_s=0.1,
        sweep_duration_s=1.5,
        sweep_type='exponential',
    ),
    'sweep exponential f0 = f1': RoadParams(
        profile='swept_sine',
        sweep_start_hz=2.0,
        sweep_end_hz=2.0,
        sweep_duration_s=1.0,
        sweep_type='exponential',
    ),
    'iso8608': RoadParams(profile='iso8608', start_time_s=0.25, iso_length_m=200.0),
    'hump circular': RoadParams(profile='speed_hump', start_time_s=0.2, vehicle_speed_m_s=5.0),
    'hump sinusoidal plateau': RoadParams(
        profile='speed_hump',
        start_time_s=0.2,
        vehicle_speed_m_s=5.0,
        hump_shape='sinusoidal',
        hump_plateau_m=2.0,
    ),
    'hump linear plateau': RoadParams(
        profile='speed_hump',
        start_time_s=0.2,
        vehicle_speed_m_s=5.0,
        hump_shape='linear',
        hump_plateau_m=2.0,
    ),
    'pothole vertical edges': RoadParams(
        profile='pothole', start_time_s=0.2, vehicle_speed_m_s=5.0, pothole_edge_m=0.0
    ),
    'pothole circular': RoadParams(
        profile='pothole',
        start_time_s=0.2,
        vehicle_speed_m_s=5.0,
        pothole_edge_shape='circular',
        pothole_edge_m=0.1,
    ),
    'csv': RoadParams(profile='csv', csv_path=str(EXAMPLE_CSV), vehicle_speed_m_s=20.0),
    'noise on a bump': RoadParams(
        profile='cosine_bump', start_time_s=0.3, noise_rms_m=0.002, noise_seed=3
    ),
}

#: The loop's grid (t_k = k * dt_ns / 1e9, as closed_loop stamps it) and times between.
DT_NS = 1_000_000
GRID_S = np.arange(2500) * DT_NS / 1e9
OFF_GRID_S = np.random.default_rng(7).uniform(-0.5, 3.0, 500)


def scalar(road: RoadProfile, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    samples: list[RoadSample] = [road.sample(t) for t in times.tolist()]
    return np.array([s.height_m for s in samples]), np.array([s.rate_m_s for s in samples])


def assert_same_road(road: RoadProfile, times: np.ndarray) -> None:
    height, rate = sample_road(road, times)
    want_h, want_r = scalar(road, times)
    assert height.shape == rate.shape == times.shape
    # Equal but for the last bit of numpy's transcendental functions against math's.
    scale_h = max(float(np.max(np.abs(want_h))), 1e-3)
    scale_r = max(float(np.max(np.abs(want_r))), 1e-3)
    np.testing.assert_allclose(height, want_h, rtol=1e-12, atol=1e-13 * scale_h)
    np.testing.assert_allclose(rate, want_r, rtol=1e-12, atol=1e-13 * scale_r)


@pytest.mark.parametrize('name', sorted(PROFILES))
def test_every_profile_matches_its_scalar_samples(name: str) -> None:
    road = make_road(PROFILES[name])
    assert has_vectorised_form(road)
    assert_same_road(road, GRID_S)
    assert_same_road(road, OFF_GRID_S)
    # The test sees the feature, not just the flat road before it.
    assert np.ptp(sample_road(road, GRID_S)[0]) > 0.0 or name == 'flat'


def test_step_edges_fall_on_the_same_side_as_the_scalar() -> None:
    """The half-nanosecond slack at the end of the ramp: exact equality at the edge steps."""
    road = make_road(PROFILES['step ramp'])
    height, rate = sample_road(road, GRID_S)
    want_h, want_r = scalar(road, GRID_S)
    assert np.array_equal(height, want_h) and np.array_equal(rate, want_r)


@pytest.mark.parametrize(
    'wheel',
    [
        RoadWheelParams(axle='rear'),
        RoadWheelParams(
            speed_source='profile',
            speed_profile_times_s=(0.0, 1.0, 2.0),
            speed_profile_m_s=(5.0, 12.0, 8.0),
        ),
        RoadWheelParams(
            axle='rear',
            speed_source='profile',
            speed_profile_times_s=(0.5, 1.5),
            speed_profile_m_s=(4.0, 10.0),
        ),
    ],
    ids=['rear axle', 'speed profile', 'rear axle, speed profile'],
)
def test_the_road_under_a_wheel_matches(wheel: RoadWheelParams) -> None:
    road = make_wheel_road(PROFILES['hump circular'], wheel)
    assert_same_road(road, GRID_S)


def test_a_profile_without_a_form_is_sampled_point_by_point() -> None:
    class Ramp:
        def sample(self, time_s: float) -> RoadSample:
            return RoadSample(0.01 * time_s, 0.01)

    road = Ramp()
    assert not has_vectorised_form(road)
    height, rate = sample_road(road, GRID_S)
    assert np.array_equal(height, 0.01 * GRID_S) and np.all(rate == 0.01)


def test_periodic_table_reads_wrap_like_the_scalar_read() -> None:
    table = PeriodicLinearTable(np.array([0.0, 1.0, -2.0, 0.5]), 0.25)
    u = np.array([0.0, 0.1, 0.25, 0.99999999999, 1.0, 1.3, 7.77, 123.456])
    value, slope = read_table(table, u)
    want = [table.read(x) for x in u.tolist()]
    assert np.array_equal(value, [v for v, _ in want])
    assert np.array_equal(slope, [s for _, s in want])
