"""A batch's records: simulate's fields, own channels contiguous, shared ones read-only."""

from __future__ import annotations

from typing import Callable

import numpy as np
import pytest

from suspension_ros.core.batch import frame as fr
from suspension_ros.core.batch import simulate_batch
from suspension_ros.core.batch.recording import loop_times_s
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.run_record import CHANNELS
from suspension_ros.core.scenario import Scenario

#: Every test with the numpy forms only and with the compiled block kernel (conftest).
pytestmark = pytest.mark.usefixtures('batch_kernels')
Load = Callable[..., Scenario]
BUMP = 'quarter_car_bump.yaml'


def test_the_frame_records_every_channel_but_time_and_road_once() -> None:
    rows = [r for block in fr.RECORDED_BLOCKS for r in range(block.start, block.stop)]
    assert sorted(rows) == sorted(fr.RECORDED.values())
    assert set(fr.RECORDED) | {'time_s', 'road_height_m', 'road_rate_m_s'} == set(CHANNELS)
    # The plant reads one block of rows and writes one.
    assert (fr.ZR, fr.VR, fr.ONE, fr.FA) == (0, 1, 2, 3) and fr.PLANT_INPUTS == fr.ZS + 4
    assert fr.ACCEL >= fr.STAGE_END and fr.ROWS == fr.DEMAND + 1


def test_loop_times_are_simulates_stamps() -> None:
    times = loop_times_s(5000, 1_000_000)
    assert np.array_equal(times, [k * 1_000_000 / 1e9 for k in range(5000)])


def test_records_share_time_and_road_read_only(scenario: Load) -> None:
    variants = [
        scenario(BUMP, f'quarter_car_plant:damping_n_s_per_m:={c}') for c in (800.0, 1600.0)
    ] + [scenario(BUMP, 'road_generator:bump_height_m:=0.05')]
    records = simulate_batch(variants, 0.5)
    a, b, c = records
    assert a.time_s is b.time_s is c.time_s
    assert a.road_height_m is b.road_height_m and a.road_height_m is not c.road_height_m
    for shared in (a.time_s, a.road_height_m, a.road_rate_m_s):
        with pytest.raises(ValueError, match='read-only'):
            shared[0] = 1.0
    own = a.sprung_position_m
    assert own.flags.c_contiguous and own.flags.writeable and own.dtype == np.float64
    own[0] = 7.0  # a variant's own channel: nobody else's changes
    assert b.sprung_position_m[0] == 0.0


def test_record_fields_as_simulate_sets_them(scenario: Load) -> None:
    s = scenario(BUMP, 'quarter_car_plant:sprung_mass_kg:=320.0')
    (got,) = simulate_batch([s], 0.2)
    want = simulate(s, 0.2)
    assert got.label == want.label == s.source
    assert got.static_tire_load_n == want.static_tire_load_n
    assert got.actuator_channels == want.actuator_channels == {}
    assert got.extra == want.extra
    assert all(getattr(got, name).shape == (200,) for name in CHANNELS)
