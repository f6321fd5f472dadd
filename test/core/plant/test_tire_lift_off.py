"""Tire lift-off: a large bump throws the wheel off the road; the tire never pulls it back down.

Reasoning for the airborne test. With c_t = 0 (seed 001) the contact force is F_t = max(0, W + k_t
(z_r - z_u)), W = (m_s + m_u) g. In equilibrium coordinates the tire at rest is already compressed
by the static deflection d0 = W / k_t (3726.5 N / 196000 N/m = 19.0 mm), so F_t = 0 exactly when
the wheel has risen relative to the road by more than d0: z_u - z_r >= d0. While airborne only the
suspension and gravity act on the wheel: m_u a_u = -F_susp - W.

The plant reports F_t at t_k with the road it held over the last step, extrapolated to t_k
(z_r,k-1 + v_r,k-1 dt: the left limit, see QuarterCar.outputs); that is the road used here.
"""

from __future__ import annotations

import numpy as np

from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.plant.quarter_car import QuarterCar
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import load_scenario

G0 = 9.80665
MS, MU, KT = 300.0, 80.0, 196000.0  # seed 001 (QuarterCarParams defaults)
W = (MS + MU) * G0
D0 = W / KT  # static tire deflection, m
DT = 0.001

# 0.15 m over 1 m at 20 m/s: the road accelerates upward at up to h/2 (2 pi v / L)^2 = 1180 m/s^2
# and then falls away faster than the wheel can follow (gravity plus spring gives at most a few
# tens of m/s^2 downward), so the wheel must leave the road.
BIG_BUMP = [
    'road_generator:profile:=cosine_bump',
    'bump_height_m:=0.15',
    'bump_length_m:=1.0',
    'vehicle_speed_m_s:=20.0',
    'road_generator:start_time_s:=0.5',
    f'time_step_s:={DT}',
    'duration_s:=1.5',
]


def run(lift_off: bool) -> RunRecord:
    """The big bump, passive, with or without the compressive-only tire."""
    return simulate(
        load_scenario(overrides=[*BIG_BUMP, f'tire_lift_off:={str(lift_off).lower()}'])
    )


def held_road(rec: RunRecord) -> np.ndarray:
    """Road height the plant's outputs at t_k refer to: z_r,k-1 + v_r,k-1 dt (0 at k = 0)."""
    z = np.zeros(len(rec))
    z[1:] = rec.road_height_m[:-1] + rec.road_rate_m_s[:-1] * DT
    return z


def first_stage_step(rec: RunRecord) -> int:
    """The first step a prepared plant fed the record's inputs takes stage by stage."""
    plant = QuarterCar(load_scenario(overrides=BIG_BUMP).plant, time_step_s=DT)
    assert plant.affine is not None
    for k in range(len(rec)):
        plant.step(
            DT,
            float(rec.road_height_m[k]),
            float(rec.road_rate_m_s[k]),
            float(rec.actuator_force_n[k]),
        )
        if plant.affine.stage_steps:
            return k
    raise AssertionError('no step left the affine map')


def longest_run(mask: np.ndarray) -> int:
    """Length of the longest run of consecutive True values."""
    best = cur = 0
    for m in mask:
        cur = cur + 1 if m else 0
        best = max(best, cur)
    return best


def test_wheel_leaves_the_road_and_force_stays_compressive() -> None:
    rec = run(lift_off=True)
    ft = rec.tire_force_n
    assert ft.min() == 0.0  # exactly zero, never negative
    assert np.all(ft >= 0.0)
    airborne = ft == 0.0
    # A real flight phase (measured: 159 ms, then a second short hop), not a single-sample glitch.
    assert longest_run(airborne) * DT >= 0.05

    clearance = rec.unsprung_position_m - held_road(rec)  # wheel rise relative to the road, m
    # Zero force <=> the wheel has risen more than the static tire deflection (strict physics:
    # the tire force formula is continuous and crosses 0 exactly at clearance = d0).
    assert np.all(clearance[airborne] >= D0)
    assert np.all(clearance[~airborne] < D0)
    # In contact, the force is the linear tire law.
    linear_law = W + KT * (held_road(rec) - rec.unsprung_position_m)
    np.testing.assert_allclose(ft[~airborne], linear_law[~airborne], rtol=1e-12)
    # It really flies: at its highest the gap under the tire is centimetres, not round-off.
    assert (clearance - D0).max() > 0.02


def test_airborne_wheel_moves_under_suspension_force_and_gravity_only() -> None:
    """In flight m_u a_u = -F_susp - W: check with central differences of the wheel velocity."""
    rec = run(lift_off=True)
    air = rec.tire_force_n == 0.0
    inner = (
        np.flatnonzero(air[1:-1] & air[:-2] & air[2:]) + 1
    )  # flight samples with airborne neighbours
    assert inner.size > 40
    a_fd = (rec.unsprung_velocity_m_s[inner + 1] - rec.unsprung_velocity_m_s[inner - 1]) / (2 * DT)
    a_flight = -(rec.suspension_force_n[inner] + W) / MU
    # Central difference error ~ dt^2/6 * jerk; the jerk in flight is (k_s v + c_s a)/m_u ~ 1e3
    # m/s^3 -> ~2e-4 m/s^2; 1e-2 m/s^2 allowed against accelerations of ~100 m/s^2.
    np.testing.assert_allclose(a_fd, a_flight, rtol=0.0, atol=1e-2)
    # Non-trivial: just after take-off the compressed spring and gravity throw the wheel down at
    # more than 10 g (the road force is not there to hold it up).
    assert a_flight.min() < -10 * G0


def test_without_lift_off_the_linear_tire_pulls_the_wheel_down() -> None:
    """tire_lift_off:=false on the same road: the force goes negative (the option matters)."""
    with_lift = run(lift_off=True)
    linear = run(lift_off=False)
    assert linear.tire_force_n.min() < -W  # measured ~ -5.9 W: the tire 'pulls' with several g
    first_zero = int(np.flatnonzero(with_lift.tire_force_n == 0.0)[0])
    # Identical until the first moment the force would turn negative: only that case differs.
    # Bit for bit up to the first step the lift-off plant hands to the stage-by-stage RK4 (its
    # tire near lift-off; core/plant/affine_rk4.py), which comes before that moment, and equal to
    # round-off from there to it.
    first_staged = first_stage_step(with_lift)
    assert first_staged < first_zero
    np.testing.assert_array_equal(
        linear.sprung_position_m[: first_staged + 1],
        with_lift.sprung_position_m[: first_staged + 1],
    )
    upto = first_zero + 1  # the state at the first zero-force sample was reached in contact
    for name, rows in (
        ('sprung_position_m', upto),
        ('unsprung_position_m', upto),
        ('tire_force_n', first_zero),
    ):
        a, b = getattr(linear, name)[:rows], getattr(with_lift, name)[:rows]
        np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-12 * np.abs(b).max(), err_msg=name)
    assert not np.allclose(linear.unsprung_position_m, with_lift.unsprung_position_m, atol=1e-3)
