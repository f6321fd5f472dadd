"""The tuner on simulations finds a known optimum: the passive damper of the linear quarter car.

On a road whose vertical velocity is white noise, the mean squares of the linear quarter car's
outputs follow from the Lyapunov equation ``A P + P A^T + q B B^T = 0`` of its state-space model
(written here from the equations of motion, docs/model.md, independently of the package's own
linear model). The ISO 8608 road is such a road: its displacement PSD in space is
``Gd(n) = Gd(n0) (n / n0)^-2`` (waviness 2), so in time at speed v its height PSD is
``Gd(n0) n0^2 v / f^2`` and its velocity PSD ``(2 pi f)^2`` times that, ``4 pi^2 Gd(n0) n0^2 v``:
flat, one-sided; the two-sided intensity is half of it. It is white over the band generated,
0.011 v to 2.83 v Hz (0.22 to 57 Hz at 20 m/s), which holds the body and wheel-hop modes (1.2
and 8.2 Hz) and where the body acceleration response has fallen off on both sides.

Why the tolerances (finite duration, road realisation): the road is a sum of lines at a spacing
of v / L = 0.2 Hz with fixed amplitudes and random phases (core/roads/iso8608.py). Over a whole
period (5 s here: L = 100 m at 20 m/s) after the start-up transient (the first 2 s, left out:
``settle_s``), the mean square of a linear output is the sum over the lines of their variance
times the squared gain, whatever the phases: the realisation enters only through the transient
left out, and the duration through the line spacing, with which that sum approximates the
Lyapunov integral. Measured for road seeds 0 to 3 (this set-up): the simulated RMS values are
within 1 % of the Lyapunov values for c >= 757 N*s/m and 3 % at 400 N*s/m, and the damping
that minimises the simulated RMS body acceleration is within 2.6 % of the Lyapunov optimum. The
objective is flat there (20 % off the optimum costs 1.4 % of RMS), so the tolerance on the
damping is 5 %, and on the cost 0.2 % (what 5 % off the optimum costs on the Lyapunov curve).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import minimize_scalar

from suspension_ros.tuning.evaluate import Evaluator
from suspension_ros.tuning.optimise import TuneOptions, tune
from suspension_ros.tuning.problem import TuningProblem
from suspension_ros.tuning.specs import parse_constraint, parse_objective_term, parse_tuned_param

M_S, M_U, K_S, K_T = 300.0, 80.0, 17200.0, 196000.0  # seed 001's quarter car
#: ISO 8608 class C, Gd(n0) in m^3 at n0 = 0.1 cycles/m; the speed, m/s.
GD_N0, N0, SPEED = 256e-6, 0.1, 20.0

SCENARIO = """
/**:
  ros__parameters:
    time_step_s: 0.002
    duration_s: 7.0
/**/road_generator:
  ros__parameters:
    profile: iso8608
    start_time_s: 0.0
    vehicle_speed_m_s: 20.0
    iso_class: C
    iso_seed: 0
    iso_length_m: 100.0
/**/quarter_car_plant:
  ros__parameters:
    sprung_mass_kg: 300.0
    unsprung_mass_kg: 80.0
    spring_stiffness_n_per_m: 17200.0
    damping_n_s_per_m: 1200.0
    tire_stiffness_n_per_m: 196000.0
    tire_damping_n_s_per_m: 0.0
    tire_lift_off: false
/**/controller:
  ros__parameters:
    type: passive
"""

DAMPER = 'quarter_car_plant:damping_n_s_per_m=200:3000'


def lyapunov_rms(c: float) -> dict[str, float]:
    """RMS body acceleration, dynamic tire load and travel of the linear car, white road velocity.

    State x = [z_s - z_u, v_s, z_u - z_r, v_u], input w = dz_r/dt with E[w(t) w(t + tau)] =
    q delta(tau), q = 2 pi^2 Gd(n0) n0^2 v.
    """
    a = np.array(
        [
            [0.0, 1.0, 0.0, -1.0],
            [-K_S / M_S, -c / M_S, 0.0, c / M_S],
            [0.0, 0.0, 0.0, 1.0],
            [K_S / M_U, c / M_U, -K_T / M_U, -c / M_U],
        ]
    )
    b = np.array([[0.0], [0.0], [-1.0], [0.0]])
    q = 2.0 * np.pi**2 * GD_N0 * N0**2 * SPEED
    p = scipy.linalg.solve_continuous_lyapunov(a, -q * b @ b.T)
    outputs = {
        'rms_body_acceleration_m_s2': a[1],
        'rms_dynamic_tire_load_n': np.array([0.0, 0.0, -K_T, 0.0]),
        'rms_suspension_travel_m': np.array([1.0, 0.0, 0.0, 0.0]),
    }
    return {key: float(np.sqrt(row @ p @ row)) for key, row in outputs.items()}


def lyapunov_optimum() -> float:
    """The damping minimising the Lyapunov RMS body acceleration, N*s/m."""
    found = minimize_scalar(
        lambda c: lyapunov_rms(c)['rms_body_acceleration_m_s2'],
        bounds=(100.0, 5000.0),
        method='bounded',
        options={'xatol': 1e-3},
    )
    return float(found.x)


@pytest.fixture
def road(tmp_path: Path) -> Path:
    path = tmp_path / 'white_velocity_road.yaml'
    path.write_text(SCENARIO)
    return path


def test_the_lyapunov_optimum_is_the_closed_form() -> None:
    # For body acceleration on white road velocity the optimum is c = k_s sqrt((m_s + m_u) /
    # k_t) (the mean square is proportional to (m_s + m_u) k_s^2 / c + k_t c over m_s^2): a
    # check of the test's own model before it judges the tuner.
    assert lyapunov_optimum() == pytest.approx(K_S * np.sqrt((M_S + M_U) / K_T), rel=1e-5)


def test_the_tuner_finds_the_damping_of_least_body_acceleration(road: Path) -> None:
    problem = TuningProblem(
        roads=(road,),
        params=(parse_tuned_param(DAMPER),),
        objective=(parse_objective_term('rms_body_acceleration_m_s2'),),
        settle_s=2.0,
    )
    with Evaluator(problem) as evaluator:
        result = tune(problem, evaluator, TuneOptions(seed=0, popsize=5, maxiter=5))
    best = lyapunov_optimum()
    (c,) = result.x
    assert c == pytest.approx(best, rel=0.05)
    rms = lyapunov_rms
    assert rms(c)['rms_body_acceleration_m_s2'] <= 1.002 * rms(best)['rms_body_acceleration_m_s2']
    # The simulated value itself is the Lyapunov one within the 1 % measured near the optimum.
    assert result.objective == pytest.approx(rms(c)['rms_body_acceleration_m_s2'], rel=0.01)
    assert result.feasible and result.polish.ran


def test_with_a_travel_constraint_the_tuner_finds_where_it_binds(road: Path) -> None:
    # RMS travel falls with damping, so a bound below its value at the unconstrained optimum
    # moves the optimum up to the damping where the travel meets the bound: 1200 N*s/m here, by
    # construction. The simulated travel there is the Lyapunov one within 0.3 % (seeds 0 to 3),
    # which moves the crossing by 0.3 % over the travel's elasticity to damping (|d ln r / d ln
    # c| computed below): tolerance 3 %.
    target_c = 1200.0
    bound = lyapunov_rms(target_c)['rms_suspension_travel_m']
    assert bound < lyapunov_rms(lyapunov_optimum())['rms_suspension_travel_m']
    elasticity = abs(
        np.log(lyapunov_rms(1.01 * target_c)['rms_suspension_travel_m'] / bound) / np.log(1.01)
    )
    assert 0.003 / elasticity < 0.03
    problem = TuningProblem(
        roads=(road,),
        params=(parse_tuned_param(DAMPER),),
        objective=(parse_objective_term('rms_body_acceleration_m_s2'),),
        constraints=(parse_constraint(f'rms_suspension_travel_m<={bound!r}'),),
        settle_s=2.0,
    )
    with Evaluator(problem) as evaluator:
        result = tune(problem, evaluator, TuneOptions(seed=0, popsize=5, maxiter=5))
    (c,) = result.x
    assert c == pytest.approx(target_c, rel=0.03)
    travel = result.outcomes[0].value('rms_suspension_travel_m')
    assert result.feasible and travel <= bound * (1.0 + 1e-6)
    # Active: the polish ends on the bound, not somewhere inside.
    assert travel == pytest.approx(bound, rel=1e-3)
