"""Sampling a whole run at once (``sample_times``) gives the floats of ``sample`` per step.

The offline loop's fast path reads the road this way and the road generator node per step, so
every element must be the very float (``assert_array_equal``, not a tolerance), at the run's
own times ``k * dt_ns / 1e9`` (the loop's stamps), including the steps at the feature's edges.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from suspension_ros.core.roads.params import RoadParams, RoadWheelParams
from suspension_ros.core.roads.wheel import make_wheel_road
from suspension_ros.core.units import NS_PER_S

DT_NS = 1_000_000
N = 6000

#: Profiles that sample the run at once, with features inside the run and on its time grid.
WHOLE_RUN = {
    'flat': {},
    'step_ramp': {'profile': 'step', 'start_time_s': 0.5, 'step_rise_time_s': 0.013},
    'step_ideal': {'profile': 'step', 'start_time_s': 0.5, 'step_rise_time_s': 0.0},
    'step_down': {'profile': 'step', 'step_height_m': -0.04, 'step_rise_time_s': 0.1},
    'cosine_bump': {'profile': 'cosine_bump', 'start_time_s': 1.0, 'vehicle_speed_m_s': 8.0},
    'cosine_bump_off_grid': {
        'profile': 'cosine_bump',
        'start_time_s': 0.3337,
        'bump_length_m': 2.9,
        'vehicle_speed_m_s': 7.3,
    },
    'speed_hump': {'profile': 'speed_hump', 'start_time_s': 0.7, 'hump_shape': 'circular'},
    'pothole': {'profile': 'pothole', 'start_time_s': 2.0, 'pothole_edge_m': 0.0},
    'pothole_sinusoidal': {
        'profile': 'pothole',
        'start_time_s': 2.0,
        'pothole_edge_shape': 'sinusoidal',
    },
}


def run_times() -> np.ndarray:
    """The loop's times, computed as the loop computes each: (k * dt_ns) / NS_PER_S."""
    return np.array([(k * DT_NS) / NS_PER_S for k in range(N)])


def per_step(road: object, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    samples = [road.sample(t) for t in times.tolist()]  # type: ignore[attr-defined]
    return np.array([s.height_m for s in samples]), np.array([s.rate_m_s for s in samples])


def test_the_vectorised_times_are_the_loops() -> None:
    np.testing.assert_array_equal(np.arange(N, dtype=np.int64) * DT_NS / NS_PER_S, run_times())


@pytest.mark.parametrize('axle', ['front', 'rear'])
@pytest.mark.parametrize('name', sorted(WHOLE_RUN))
def test_whole_run_sampling_is_per_step_sampling_bit_for_bit(name: str, axle: str) -> None:
    road = make_wheel_road(
        RoadParams(**WHOLE_RUN[name]), dataclasses.replace(RoadWheelParams(), axle=axle)
    )
    times = run_times()
    whole = road.sample_times(times)
    assert whole is not None
    heights, rates = per_step(road, times)
    np.testing.assert_array_equal(whole[0], heights)
    np.testing.assert_array_equal(whole[1], rates)
    if name != 'flat':
        assert np.ptp(heights) > 0.01  # the feature is inside the run


@pytest.mark.parametrize(
    'params, wheel',
    [
        ({'profile': 'sine'}, {}),
        ({'profile': 'cosine_bump', 'noise_rms_m': 0.002}, {}),
        ({'profile': 'cosine_bump'}, {'speed_source': 'profile'}),
    ],
    ids=['sine', 'with_noise', 'speed_profile'],
)
def test_roads_without_a_whole_run_form_say_so(params: dict, wheel: dict) -> None:
    """None: the fast path samples these per step (the same floats, the general speed)."""
    road = make_wheel_road(RoadParams(**params), dataclasses.replace(RoadWheelParams(), **wheel))
    assert road.sample_times(run_times()) is None
