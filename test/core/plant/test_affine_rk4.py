"""The linear quarter car's RK4 step as one affine map, against the stage-by-stage RK4.

The reference here is a copy of the plant's stage-by-stage RK4 as it was before the affine map
(the derivative with the lift-off clamp, four stages, road as a first-order hold), written from
the equations of motion in core/plant/quarter_car.py, and ``linear_state_space``'s A and B for the
matrix polynomial. The map must equal RK4 to round-off: per step, along the 10 s bump run, and on
the steps where the tire lifts off (which it hands to the stage-by-stage RK4).
"""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest

from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import NonFiniteInput, NonFiniteResult
from suspension_ros.core.plant.affine_rk4 import AffineRk4Step, affine_rk4_matrices
from suspension_ros.core.plant.linear import linear_state_space
from suspension_ros.core.plant.params import QuarterCarParams
from suspension_ros.core.plant.quarter_car import QuarterCar
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import load_scenario

DT = 0.001
BUMP = 'config/quarter_car_bump.yaml'
State = tuple[float, float, float, float]


def reference_rk4(
    p: QuarterCarParams, x: State, h: float, zr: float, vr: float, fa: float
) -> tuple[State, list[float]]:
    """One stage-by-stage RK4 step (the plant's before the affine map); also the 4 tire forces."""
    w = (p.sprung_mass_kg + p.unsprung_mass_kg) * p.gravity_m_s2
    tires: list[float] = []

    def deriv(s: State, road: float) -> State:
        zs, vs, zu, vu = s
        f_susp = -p.spring_stiffness_n_per_m * (zs - zu) - p.damping_n_s_per_m * (vs - vu) + fa
        f_tire = w + p.tire_stiffness_n_per_m * (road - zu) + p.tire_damping_n_s_per_m * (vr - vu)
        tires.append(f_tire)
        if p.tire_lift_off and f_tire < 0.0:
            f_tire = 0.0
        return (vs, f_susp / p.sprung_mass_kg, vu, (f_tire - f_susp - w) / p.unsprung_mass_kg)

    k1 = deriv(x, zr)
    k2 = deriv(tuple(a + 0.5 * h * b for a, b in zip(x, k1)), zr + 0.5 * h * vr)
    k3 = deriv(tuple(a + 0.5 * h * b for a, b in zip(x, k2)), zr + 0.5 * h * vr)
    k4 = deriv(tuple(a + h * b for a, b in zip(x, k3)), zr + h * vr)
    new = tuple(
        a + (h / 6.0) * (b + 2.0 * c + 2.0 * d + e) for a, b, c, d, e in zip(x, k1, k2, k3, k4)
    )
    return new, tires  # type: ignore[return-value]


def replay(p: QuarterCarParams, rec: RunRecord) -> np.ndarray:
    """The record's inputs (road sample, actuator force per step) through the reference RK4."""
    x: State = (
        p.initial_sprung_displacement_m,
        0.0,
        p.initial_unsprung_displacement_m,
        0.0,
    )
    out = np.empty((len(rec), 4))
    for k in range(len(rec)):
        out[k] = x
        x, _ = reference_rk4(
            p,
            x,
            DT,
            float(rec.road_height_m[k]),
            float(rec.road_rate_m_s[k]),
            float(rec.actuator_force_n[k]),
        )
    return out


def states(rec: RunRecord) -> np.ndarray:
    return np.column_stack(
        [
            rec.sprung_position_m,
            rec.sprung_velocity_m_s,
            rec.unsprung_position_m,
            rec.unsprung_velocity_m_s,
        ]
    )


def max_relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    """Largest |a - b| per state column, relative to that column's largest |b|."""
    return float(np.max(np.abs(a - b).max(axis=0) / np.abs(b).max(axis=0)))


@pytest.mark.parametrize('ct', [0.0, 300.0])
def test_phi_and_gamma_are_rk4_of_the_linear_model(ct: float) -> None:
    """Phi = I + hA + (hA)^2/2 + (hA)^3/6 + (hA)^4/24; Gamma's columns: RK4 of a unit input."""
    p = QuarterCarParams(tire_damping_n_s_per_m=ct, tire_lift_off=False)
    phi, gamma = affine_rk4_matrices(p, DT)
    a, _ = linear_state_space(p)
    ha = DT * a
    poly = np.eye(4) + ha + ha @ ha / 2 + ha @ ha @ ha / 6 + ha @ ha @ ha @ ha / 24
    np.testing.assert_allclose(np.array(phi), poly, rtol=0.0, atol=1e-15)
    zero: State = (0.0, 0.0, 0.0, 0.0)
    for j, (fa, zr, vr) in enumerate([(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]):
        # W cancels in contact, so a unit input from rest gives Gamma's column (gravity aside:
        # the reference's W terms cancel to round-off of W).
        column, _ = reference_rk4(p, zero, DT, zr, vr, fa)
        np.testing.assert_allclose([g[j] for g in gamma], column, rtol=1e-9, atol=1e-13)


@pytest.mark.parametrize('controller', ['passive', 'skyhook', 'lqr'])
def test_bump_run_equals_the_stage_by_stage_rk4_to_round_off(controller: str) -> None:
    scenario = load_scenario(BUMP, [f'controller:type:={controller}'])
    rec = simulate(scenario, 10.0)
    reference = replay(scenario.plant, rec)
    assert max_relative_difference(states(rec), reference) < 1e-12
    assert np.ptp(rec.sprung_position_m) > 0.01  # the bump moved the body


def test_lift_off_steps_take_the_stages_and_still_equal_rk4() -> None:
    """A bump that throws the wheel: the affine map hands the airborne steps to the stages."""
    overrides = [
        'bump_height_m:=0.15',
        'bump_length_m:=1.0',
        'vehicle_speed_m_s:=20.0',
        'road_generator:start_time_s:=0.5',
        'duration_s:=1.5',
    ]
    scenario = load_scenario(BUMP, overrides)
    rec = simulate(scenario)
    assert np.min(rec.tire_force_n) == 0.0  # the wheel left the road
    reference = replay(scenario.plant, rec)
    assert max_relative_difference(states(rec), reference) < 1e-12
    plant = QuarterCar(scenario.plant, time_step_s=DT)
    for k in range(len(rec)):
        plant.step(DT, float(rec.road_height_m[k]), float(rec.road_rate_m_s[k]), 0.0)
    assert plant.affine is not None
    # The steps near and past lift-off go to the stages (the wheel is airborne for ~0.1 s here),
    # the others not.
    airborne = int(np.count_nonzero(rec.tire_force_n == 0.0))
    assert airborne > 50
    assert airborne <= plant.affine.stage_steps < 3 * airborne


def test_the_lift_off_test_is_sufficient() -> None:
    """Wherever the affine map is taken, no stage's tire force is negative (random states)."""
    p = QuarterCarParams(tire_damping_n_s_per_m=200.0)
    plant = QuarterCar(p, time_step_s=DT)
    affine = plant.affine
    assert affine is not None
    rng = np.random.default_rng(7)
    affine_taken = 0
    for _ in range(20000):
        zs, zu, zr = rng.normal(0.0, 0.03, 3)
        vs, vu, vr = rng.normal(0.0, 1.5, 3)
        fa = float(rng.normal(0.0, 3000.0))
        before = affine.stage_steps
        affine.advance(zs, vs, zu, vu, fa, zr, vr)
        if affine.stage_steps == before:
            affine_taken += 1
            _, tires = reference_rk4(p, (zs, vs, zu, vu), DT, zr, vr, fa)
            assert min(tires) >= 0.0, (zs, vs, zu, vu, fa, zr, vr, tires)
    # Both branches were exercised (the spread reaches lift-off, and mostly stays in contact).
    assert 0.5 * 20000 < affine_taken < 20000


def test_affine_step_equals_rk4_at_random_states() -> None:
    """Per step, in contact: the map's new state is RK4's to round-off."""
    p = QuarterCarParams(tire_damping_n_s_per_m=200.0)
    affine = AffineRk4Step(p, DT, QuarterCar(p)._rk4)
    rng = np.random.default_rng(3)
    for _ in range(2000):
        zs, zu, zr = rng.normal(0.0, 0.003, 3)
        vs, vu, vr = rng.normal(0.0, 0.3, 3)
        fa = float(rng.normal(0.0, 500.0))
        new = affine.advance(zs, vs, zu, vu, fa, zr, vr)
        expected, tires = reference_rk4(p, (zs, vs, zu, vu), DT, zr, vr, fa)
        assert min(tires) > 0.1 * p.static_tire_load_n  # in contact, far from lift-off
        scale = (0.05, 1.0, 0.05, 1.0)  # m, m/s: the size of the state's variables here
        assert all(abs(a - b) <= 1e-15 * s for a, b, s in zip(new, expected, scale))
    assert affine.stage_steps == 0


def test_only_the_prepared_step_of_a_linear_plant_is_affine() -> None:
    p = QuarterCarParams()
    assert QuarterCar(p).affine is None
    assert QuarterCar(QuarterCarParams(spring_type='gas'), time_step_s=DT).affine is None
    prepared, plain = QuarterCar(p, time_step_s=DT), QuarterCar(p)
    # Another step length (a real-time tick) takes the stage-by-stage RK4: the same floats as a
    # plant without the map.
    for k in range(50):
        h = DT * (1.05 + 0.01 * math.sin(k))
        inputs = (0.01 * math.sin(0.1 * k), 0.1 * math.cos(0.1 * k), 50.0 * k)
        assert prepared.step(h, *inputs) == plain.step(h, *inputs)
    affine = prepared.affine
    assert affine is not None
    calls = []
    advance = affine.advance
    affine.advance = lambda *args: calls.append(args) or advance(*args)  # type: ignore[method-assign]
    new = prepared.step(DT, 0.001, 0.01, 10.0)
    assert len(calls) == 1  # the prepared length went through the map
    expected = plain.step(DT, 0.001, 0.01, 10.0)
    for field in ('sprung_position_m', 'sprung_velocity_m_s'):
        assert getattr(new, field) == pytest.approx(getattr(expected, field), rel=1e-13)


def test_prepared_plant_refuses_non_finite_inputs_and_overflow_as_before() -> None:
    plant = QuarterCar(QuarterCarParams(), time_step_s=DT)
    plant.step(DT, 0.01, 0.1, 100.0)
    before = plant.state
    for name, args in (
        ('road_height_m', (math.nan, 0.0, 0.0)),
        ('road_rate_m_s', (0.0, math.inf, 0.0)),
        ('actuator_force_n', (0.0, 0.0, -math.inf)),
    ):
        with pytest.raises(NonFiniteInput) as info:
            plant.step(DT, *args)
        assert info.value.input_name == name and info.value.where == 'QuarterCar.step'
        assert plant.state == before
    # Finite inputs whose sum overflows are not refused as inputs; the new state overflows.
    with pytest.raises(NonFiniteResult) as result:
        plant.step(DT, 1e308, 1e308, 0.0)
    assert result.value.input_name == 'unsprung_velocity_m_s'  # k_t / m_u z_r: the first to go
    assert plant.state == before


def test_a_copied_or_pickled_plant_steps_on_its_own() -> None:
    """The step is a closure; copies rebuild it over their own stage fallback and counter."""

    def warmed() -> QuarterCar:
        plant = QuarterCar(QuarterCarParams(), time_step_s=DT)
        plant.step(DT, 0.01, 0.2, 100.0)
        return plant

    plant = warmed()
    for twin in (copy.deepcopy(plant), pickle.loads(pickle.dumps(plant))):
        assert twin.affine is not None and twin.affine is not plant.affine
        same = warmed()
        # One step in contact (the map), one with the road 0.5 m below the wheel (the stages).
        for args in ((DT, 0.012, 0.1, 50.0), (DT, -0.5, 0.0, 0.0)):
            assert twin.step(*args) == same.step(*args)
        assert twin.affine.stage_steps == 1
    assert plant.affine is not None and plant.affine.stage_steps == 0
