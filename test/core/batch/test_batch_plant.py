"""The batch plant's step against the scalar plant's, its affine map against RK4's polynomial."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from suspension_ros.core.batch import frame as fr
from suspension_ros.core.batch.affine import affine_step_rows
from suspension_ros.core.batch.frame import Frame
from suspension_ros.core.batch.plant import BatchQuarterCar, plant_kind
from suspension_ros.core.plant.linear import linear_state_space
from suspension_ros.core.plant.params import QuarterCarParams
from suspension_ros.core.plant.quarter_car import QuarterCar
from suspension_ros.core.plant.state import PlantState

H = 0.001
RNG = np.random.default_rng(11)


def variants(n: int, **fields: object) -> list[QuarterCarParams]:
    """N seed-001 corners with random masses, rates and dampings (and ``fields`` for all)."""
    return [
        replace(
            QuarterCarParams(),
            sprung_mass_kg=float(RNG.uniform(200.0, 500.0)),
            unsprung_mass_kg=float(RNG.uniform(30.0, 90.0)),
            spring_stiffness_n_per_m=float(RNG.uniform(1e4, 4e4)),
            damping_n_s_per_m=float(RNG.uniform(300.0, 4000.0)),
            tire_stiffness_n_per_m=float(RNG.uniform(1.5e5, 3e5)),
            tire_damping_n_s_per_m=float(RNG.uniform(0.0, 300.0)),
            **fields,
        )
        for _ in range(n)
    ]


def one_step(
    params: list[QuarterCarParams], state: np.ndarray, road: np.ndarray, force: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The batch's next frame and the scalar plants' (state, F_susp, F_t, a_s) per variant."""
    n = len(params)
    frames = np.zeros((2, fr.ROWS, n))
    frames[:, fr.ONE] = 1.0
    frames[0, fr.ZS : fr.VU + 1] = state
    frames[0, fr.ZR], frames[0, fr.VR] = road
    frames[0, fr.FA] = force
    BatchQuarterCar(params, H).step(Frame(frames[0]), Frame(frames[1]))
    want = np.empty((8, n))
    for i, p in enumerate(params):
        plant = QuarterCar(p)
        plant.set_state(PlantState(*state[:, i]))
        new = plant.step(H, road[0, i], road[1, i], force[i])
        out = plant.outputs()
        want[:, i] = (
            new.sprung_position_m,
            new.sprung_velocity_m_s,
            new.unsprung_position_m,
            new.unsprung_velocity_m_s,
            out.suspension_force_n,
            out.tire_force_n,
            out.body_acceleration_m_s2,
            0.0,
        )
    got = np.vstack([frames[1, fr.ZS : fr.F_TIRE + 1], frames[1, fr.ACCEL]])
    return got, want[:7]


def random_inputs(n: int, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    state = RNG.normal(0.0, scale, (4, n)) * np.array([[0.02], [0.3], [0.01], [0.5]])
    road = RNG.normal(0.0, scale, (2, n)) * np.array([[0.02], [0.5]])
    return state, road, RNG.normal(0.0, 500.0, n)


def test_the_affine_step_is_the_scalar_step_to_round_off() -> None:
    params = variants(40)
    got, want = one_step(params, *random_inputs(40))
    scale = np.max(np.abs(want), axis=1, keepdims=True)
    assert np.all(np.abs(got - want) <= 1e-13 * scale)


def test_a_tire_leaving_the_road_takes_the_scalar_stage_path_exactly() -> None:
    """Wheels thrown up (large v_u, road falling): each stage path is the scalar one, bitwise."""
    params = variants(30)
    state, road, force = random_inputs(30)
    state[2], state[3] = 0.03, 1.5
    road[0], road[1] = -0.01, -0.8
    got, want = one_step(params, state, road, force)
    assert np.all(want[5] == 0.0)  # airborne at the end of the step
    assert np.array_equal(got, want)


def test_mixed_lift_off_flags_clamp_only_where_set() -> None:
    params = variants(6, tire_lift_off=True)[:3] + variants(3, tire_lift_off=False)
    state, road, force = random_inputs(6)
    state[2], state[3] = 0.03, 1.5
    road[0], road[1] = -0.01, -0.8
    got, want = one_step(params, state, road, force)
    assert np.all(want[5, :3] == 0.0) and np.all(want[5, 3:] < 0.0)
    scale = np.max(np.abs(want), axis=1, keepdims=True)
    assert np.all(np.abs(got - want) <= 1e-13 * scale)


@pytest.mark.parametrize(
    ('fields', 'bitwise'),
    [
        ({'spring_type': 'tabulated'}, True),
        ({'spring_type': 'gas', 'gas_spring_volume_m3': 2e-3}, False),
        ({'damper_type': 'bilinear'}, True),
        ({'damper_type': 'tabulated'}, True),
        ({'bump_stop': True, 'bump_stop_damping_n_s_per_m': 900.0}, True),
        ({'friction_n': 30.0}, False),
    ],
    ids=lambda f: next(iter(f)) if isinstance(f, dict) else str(f),
)
def test_each_element_plant_step(fields: dict[str, object], bitwise: bool) -> None:
    """The scalar step to the bit, but for numpy's power and tanh (gas spring, friction)."""
    params = variants(25, **fields)
    assert plant_kind(params[0])[0] == 'elements'
    # Large deflections: the stops are touched, the tables extrapolated.
    got, want = one_step(params, *random_inputs(25, scale=3.0))
    if bitwise:
        assert np.array_equal(got, want)
    scale = np.max(np.abs(want), axis=1, keepdims=True)
    assert np.all(np.abs(got - want) <= 1e-13 * scale)


def test_affine_rows_are_the_rk4_polynomial_of_the_linear_model() -> None:
    """Phi = sum_{i<=4} (hA)^i / i! and the force column (h I + ... + h^4 A^3 / 24) B_f."""
    params = variants(5)
    c = {
        name: np.array([getattr(p, name) for p in params])
        for name in (
            'sprung_mass_kg',
            'unsprung_mass_kg',
            'spring_stiffness_n_per_m',
            'damping_n_s_per_m',
            'tire_stiffness_n_per_m',
            'tire_damping_n_s_per_m',
        )
    }
    w = np.array([p.static_tire_load_n for p in params])
    rows = affine_step_rows(*c.values(), w, H)
    for i, p in enumerate(params):
        a, b = linear_state_space(p)
        ha = H * a
        powers = [np.linalg.matrix_power(ha, k) for k in range(5)]
        phi = powers[0] + powers[1] + powers[2] / 2 + powers[3] / 6 + powers[4] / 24
        gamma_f = H * (powers[0] + powers[1] / 2 + powers[2] / 6 + powers[3] / 24) @ b[:, 0]
        np.testing.assert_allclose(rows[0:4, fr.ZS : fr.VU + 1, i], phi, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(rows[0:4, fr.FA, i], gamma_f, rtol=1e-12, atol=1e-18)
        # No constant term in the state (the static load cancels in contact); W in the tire.
        assert np.all(rows[0:4, fr.ONE, i] == 0.0)
        assert np.all(rows[fr.STAGE - fr.ZS :, fr.ONE, i] == w[i])


def test_without_lift_off_the_tire_pulls_and_no_stage_is_computed() -> None:
    params = variants(8, tire_lift_off=False)
    assert BatchQuarterCar(params, H)._rows.shape[0] == fr.STAGE - fr.ZS
    state, road, force = random_inputs(8)
    state[2], state[3] = 0.03, 1.5
    road[0], road[1] = -0.01, -0.8
    got, want = one_step(params, state, road, force)
    assert np.all(want[5] < 0.0)
    scale = np.max(np.abs(want), axis=1, keepdims=True)
    assert np.all(np.abs(got - want) <= 1e-13 * scale)


def test_a_diverged_variant_does_not_keep_the_others_on_the_road() -> None:
    """A NaN state in one column: the airborne others still take their stage path, bitwise."""
    params = variants(6)
    state, road, force = random_inputs(6)
    state[2], state[3] = 0.03, 1.5
    road[0], road[1] = -0.01, -0.8
    _, want = one_step(params[1:], state[:, 1:], road[:, 1:], force[1:])
    state[:, 0] = np.nan
    n = len(params)
    frames = np.zeros((2, fr.ROWS, n))
    frames[:, fr.ONE] = 1.0
    frames[0, fr.ZS : fr.VU + 1] = state
    frames[0, fr.ZR], frames[0, fr.VR] = road
    frames[0, fr.FA] = force
    BatchQuarterCar(params, H).step(Frame(frames[0]), Frame(frames[1]))
    got = np.vstack([frames[1, fr.ZS : fr.F_TIRE + 1], frames[1, fr.ACCEL]])
    assert np.all(np.isnan(got[:, 0]))
    assert np.all(want[5] == 0.0)
    assert np.array_equal(got[:, 1:], want)
