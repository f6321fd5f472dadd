"""The offline loop's fast path gives the general path's floats, and its errors.

The general path (``simulate(..., fast=False)``) steps :class:`ClosedLoop`, every model object as
the nodes use it (the lock-step graph is compared with it bit for bit in test/integration). The
fast path must give the very same record, channel by channel (``assert_array_equal``), for every
configuration it takes, and the same DivergenceError (message, step, variables) for a run that
fails; with its Python kernels and with the numba-compiled ones (where numba is installed).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from suspension_ros.core import closed_loop
from suspension_ros.core.closed_loop import ClosedLoop, DivergenceError, simulate
from suspension_ros.core.controllers.skyhook import SkyhookController
from suspension_ros.core.offline import compiled
from suspension_ros.core.roads.basic import CosineBump
from suspension_ros.core.roads.sample import RoadSample
from suspension_ros.core.run_record import CHANNELS, RunRecord
from suspension_ros.core.scenario import Scenario, load_scenario

CONFIG = Path(__file__).resolve().parents[3] / 'config'
BUMP = CONFIG / 'quarter_car_bump.yaml'

#: (scenario file, overrides) the fast path takes; 2 s of each (the feature inside).
FAST = {
    'passive': ('quarter_car_bump.yaml', ()),
    'skyhook': ('quarter_car_bump.yaml', ('controller:type:=skyhook',)),
    'groundhook': ('groundhook.yaml', ()),
    'hybrid': ('hybrid.yaml', ()),
    'lqr': ('lqr.yaml', ()),
    'clipped_skyhook_ideal': ('quarter_car_bump.yaml', ('controller:type:=skyhook_clipped',)),
    'on_off_skyhook_ideal': ('quarter_car_bump.yaml', ('controller:type:=skyhook_on_off',)),
    'tire_damping_no_lift_off': (
        'quarter_car_bump.yaml',
        ('tire_damping_n_s_per_m:=400.0', 'tire_lift_off:=false', 'controller:type:=skyhook'),
    ),
    'lift_off': (
        'quarter_car_bump.yaml',
        ('bump_height_m:=0.15', 'bump_length_m:=1.0', 'vehicle_speed_m_s:=20.0'),
    ),
    'lift_off_skyhook': (
        'quarter_car_bump.yaml',
        (
            'bump_height_m:=0.15',
            'bump_length_m:=1.0',
            'vehicle_speed_m_s:=20.0',
            'controller:type:=skyhook',
        ),
    ),
    'lift_off_lqr': (
        'lqr.yaml',
        ('bump_height_m:=0.15', 'bump_length_m:=1.0', 'vehicle_speed_m_s:=20.0'),
    ),
    'pothole': ('pothole.yaml', ('road_generator:start_time_s:=0.5',)),
    'speed_hump': ('speed_hump.yaml', ('road_generator:start_time_s:=0.5',)),
    'rear_wheel': ('quarter_car_bump.yaml', ('road_generator:axle:=rear',)),
    'iso8608_per_step_road': ('iso8608_class_c.yaml', ()),
    'swept_sine_per_step_road': ('swept_sine.yaml', ()),
    'noisy_bump_per_step_road': ('quarter_car_bump.yaml', ('noise_rms_m:=0.002',)),
    'pid_file_passive': ('pid_seed003_like.yaml', ('controller:type:=passive',)),
}

#: Scenario files the fast path leaves to the general path, and a word of the reason.
GENERAL = {
    'nonlinear_elements.yaml': 'nonlinear elements',
    'semi_active_skyhook.yaml': 'SemiActiveDamper',
    'pid_seed003_like.yaml': 'PidController',
    'seed000_mass_flow.yaml': 'PneumaticActuator',
    'seed003_hydraulic_truck.yaml': 'HydraulicCylinder',
}


def load(name: str, overrides: tuple[str, ...] = ()) -> Scenario:
    return load_scenario(CONFIG / name, list(overrides))


def assert_same_record(fast: RunRecord, general: RunRecord) -> None:
    assert len(fast) == len(general)
    for name in CHANNELS:
        np.testing.assert_array_equal(
            getattr(fast, name), getattr(general, name), err_msg=f'channel {name}'
        )
        # The bits as well: assert_array_equal takes -0.0 for 0.0.
        a, b = (np.ascontiguousarray(getattr(r, name), dtype=float) for r in (fast, general))
        assert a.tobytes() == b.tobytes(), f'channel {name}: a signed zero differs'
    assert (fast.static_tire_load_n, fast.label) == (general.static_tire_load_n, general.label)


@pytest.fixture(params=['python', 'compiled'])
def kernels(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """The fast loop with its Python kernels, then with the compiled ones (where numba is)."""
    if request.param == 'python':
        monkeypatch.setenv(compiled.ENVIRONMENT_VARIABLE, '0')
        assert not compiled.kernels(1).compiled
    else:
        monkeypatch.setenv(compiled.ENVIRONMENT_VARIABLE, '1')
        if not compiled.kernels(1).compiled:
            pytest.fail('numba (requirements.txt) missing or cannot compile the kernels')
    return request.param


@pytest.mark.parametrize('case', sorted(FAST))
def test_fast_path_gives_the_general_paths_floats(case: str, kernels: str) -> None:
    name, overrides = FAST[case]
    scenario = load(name, overrides)
    assert ClosedLoop(scenario).general_path_reason is None
    fast = simulate(scenario, 2.0)
    assert_same_record(fast, simulate(scenario, 2.0, fast=False))
    assert np.ptp(fast.sprung_position_m) > 1e-4  # the road moved the body: not a run at rest
    if case.startswith('lift_off'):
        assert np.min(fast.tire_force_n) == 0.0  # the stage-by-stage fallback was exercised


def test_fast_path_does_not_step_the_closed_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(self: ClosedLoop) -> closed_loop.StepResult:
        raise AssertionError('ClosedLoop.step called on the fast path')

    monkeypatch.setattr(ClosedLoop, 'step', refuse)
    assert len(simulate(load('quarter_car_bump.yaml'), 0.1)) == 100


@pytest.mark.parametrize('name', sorted(GENERAL))
def test_other_configurations_take_the_general_path(name: str) -> None:
    reason = ClosedLoop(load(name)).general_path_reason
    assert reason is not None and GENERAL[name] in reason


def diverged(scenario: Scenario, duration_s: float, fast: bool) -> DivergenceError:
    with pytest.raises(DivergenceError) as info:
        simulate(scenario, duration_s, fast=fast)
    return info.value


def assert_same_divergence(scenario: Scenario, duration_s: float) -> DivergenceError:
    fast, general = diverged(scenario, duration_s, True), diverged(scenario, duration_s, False)
    assert (str(fast), fast.step, fast.time_s, fast.variables) == (
        str(general),
        general.step,
        general.time_s,
        general.variables,
    )
    return fast


def test_an_unstable_step_diverges_at_the_same_step_on_both_paths(kernels: str) -> None:
    # dt = 0.1 s is beyond RK4's limit for the 8 Hz wheel hop: the state overflows.
    scenario = load('quarter_car_bump.yaml', ('time_step_s:=0.1', 'tire_lift_off:=false'))
    error = assert_same_divergence(scenario, 200.0)
    assert 'QuarterCar.step' in str(error) and error.variables[0].endswith(('_m', '_m_s'))


def test_a_nan_road_sample_is_refused_at_its_step_on_both_paths(
    monkeypatch: pytest.MonkeyPatch, kernels: str
) -> None:
    original = CosineBump.sample

    def nan_at_1_2(self: CosineBump, time_s: float) -> RoadSample:
        return RoadSample(math.nan, 0.0) if time_s == 1.2 else original(self, time_s)

    monkeypatch.setattr(CosineBump, 'sample', nan_at_1_2)
    error = assert_same_divergence(load('quarter_car_bump.yaml'), 2.0)
    assert (error.step, error.variables) == (1200, ('road_height_m',))


def test_a_road_that_raises_stops_the_run_at_its_step_on_both_paths(
    monkeypatch: pytest.MonkeyPatch, kernels: str
) -> None:
    original = CosineBump.sample

    def raise_at_1_1(self: CosineBump, time_s: float) -> RoadSample:
        if time_s == 1.1:
            raise ValueError('math domain error')
        return original(self, time_s)

    monkeypatch.setattr(CosineBump, 'sample', raise_at_1_1)
    error = assert_same_divergence(load('quarter_car_bump.yaml'), 2.0)
    assert error.step == 1100 and 'ValueError in the models' in str(error)


def test_an_infinite_command_is_refused_by_the_actuator_on_both_paths(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    calls = {'n': 0}
    original = SkyhookController.state_feedback

    def inf_at_call_19(
        self: SkyhookController, zs: float, vs: float, zu: float, vu: float, zr: float
    ) -> float:
        calls['n'] += 1
        return math.inf if calls['n'] == 20 else original(self, zs, vs, zu, vu, zr)

    monkeypatch.setattr(SkyhookController, 'state_feedback', inf_at_call_19)
    scenario = load('quarter_car_bump.yaml', ('controller:type:=skyhook',))
    fast = diverged(scenario, 0.05, True)
    calls['n'] = 0
    general = diverged(scenario, 0.05, False)
    assert str(fast) == str(general)
    assert (fast.step, fast.variables) == (19, ('demand_n',))
    assert 'IdealActuator.step' in str(fast)
