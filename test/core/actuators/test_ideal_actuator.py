"""Ideal actuator: first-order lag tau F' + F = u, with force saturation and a rate limit.

Reference: for a demand u held from F(0) = 0 the lag's exact solution is F(t) = u (1 - exp(-t/tau))
(linear first-order ODE, constant input). The actuator integrates the lag exactly per step, so it
must hit that curve at every sample, for any step sizes, as long as the rate limit does not bind.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from suspension_ros.core.actuators.base import needs_state
from suspension_ros.core.actuators.factory import make_actuator
from suspension_ros.core.actuators.ideal import IdealActuator
from suspension_ros.core.actuators.params import ActuatorParams
from suspension_ros.core.plant.state import PlantState

NO_RATE_LIMIT = 1e12  # N/s, the schema's maximum: never binds for the forces below


def drive(act: IdealActuator, dts: list[float], demand: float) -> np.ndarray:
    """Step ``act`` with a held demand; forces at the end of each step."""
    return np.array([act.step(dt, demand).force_n for dt in dts])


@pytest.mark.parametrize('tau', [0.005, 0.02])
def test_lag_step_response_is_exact_exponential(tau: float) -> None:
    act = IdealActuator(
        ActuatorParams(
            time_constant_s=tau, max_force_n=5000.0, max_force_rate_n_per_s=NO_RATE_LIMIT
        )
    )
    dt, demand = 0.001, 1000.0
    forces = drive(act, [dt] * 100, demand)
    t = dt * np.arange(1, 101)
    np.testing.assert_allclose(forces, demand * (1.0 - np.exp(-t / tau)), rtol=1e-12, atol=1e-9)
    # After one time constant: 63.2 % of the demand (1 - 1/e).
    k_tau = int(round(tau / dt)) - 1
    assert forces[k_tau] == pytest.approx(demand * (1.0 - math.exp(-1.0)), rel=1e-12)


def test_lag_is_exact_for_uneven_steps() -> None:
    """The result depends on elapsed time only, not on how it is cut into steps."""
    tau, demand = 0.01, -700.0
    dts = [0.0003, 0.0021, 0.001, 0.00007, 0.004, 0.0125]
    act = IdealActuator(ActuatorParams(time_constant_s=tau, max_force_rate_n_per_s=NO_RATE_LIMIT))
    forces = drive(act, dts, demand)
    t = np.cumsum(dts)
    np.testing.assert_allclose(forces, demand * (1.0 - np.exp(-t / tau)), rtol=1e-12, atol=1e-9)


def test_saturation_clips_demand_and_force() -> None:
    fmax = 2000.0
    act = IdealActuator(
        ActuatorParams(
            time_constant_s=0.005, max_force_n=fmax, max_force_rate_n_per_s=NO_RATE_LIMIT
        )
    )
    out = [act.step(0.001, 1.0e5) for _ in range(200)]
    assert all(o.demand_n == fmax for o in out)  # the reported demand is the saturated one
    forces = np.array([o.force_n for o in out])
    assert np.all(forces <= fmax)
    assert forces[-1] == pytest.approx(fmax, rel=1e-12)  # 40 tau later: there, to round-off
    # The lag runs towards the *saturated* demand: F = F_max (1 - exp(-t / tau)).
    t = 0.001 * np.arange(1, 201)
    np.testing.assert_allclose(forces, fmax * (1.0 - np.exp(-t / 0.005)), rtol=1e-12, atol=1e-9)
    neg = [act.step(0.001, -1.0e5) for _ in range(300)]
    assert min(o.force_n for o in neg) >= -fmax and neg[-1].force_n == pytest.approx(
        -fmax, rel=1e-9
    )
    assert all(o.demand_n == -fmax for o in neg)


@pytest.mark.parametrize('tau', [0.0, 0.005])
def test_rate_limit_bounds_change_per_step(tau: float) -> None:
    rate, dt = 1.0e5, 0.001  # 100 N per step at most
    act = IdealActuator(
        ActuatorParams(time_constant_s=tau, max_force_n=5000.0, max_force_rate_n_per_s=rate)
    )
    demands = [3000.0] * 40 + [-3000.0] * 80 + [0.0] * 40
    forces = np.array([0.0] + [act.step(dt, u).force_n for u in demands])
    steps = np.diff(forces)
    assert np.all(np.abs(steps) <= rate * dt * (1 + 1e-12))
    # It binds: the first step moves the full R dt (the unlimited lag would move 3000 (1 - e^-0.2)
    # = 544 N, or 3000 N with tau = 0).
    assert steps[0] == pytest.approx(rate * dt, rel=1e-12)
    if tau == 0.0:
        # No lag: a pure ramp at R until the demand is reached, 100, 200, ..., 3000 N.
        np.testing.assert_allclose(forces[1:31], 100.0 * np.arange(1, 31), rtol=1e-12)
        assert np.all(forces[31:41] == 3000.0)


def test_zero_time_constant_passes_saturated_demand_through() -> None:
    act = IdealActuator(
        ActuatorParams(
            time_constant_s=0.0, max_force_n=1500.0, max_force_rate_n_per_s=NO_RATE_LIMIT
        )
    )
    for u in (200.0, -1234.5, 0.0, 9000.0, -9000.0, 1499.0):
        out = act.step(0.001, u)
        expected = min(max(u, -1500.0), 1500.0)
        assert out.force_n == expected and out.demand_n == expected


def test_actuator_starts_at_zero_force() -> None:
    assert IdealActuator(ActuatorParams()).force_n == 0.0


def test_ideal_actuator_does_not_read_the_state_it_says_it_does_not_need() -> None:
    """needs_state = False lets the node skip plant/state: the force must not depend on it."""
    p = ActuatorParams()
    assert not needs_state(IdealActuator(p))
    a, b = IdealActuator(p), IdealActuator(p)
    for k in range(100):
        demand = 2000.0 * ((k // 10) % 2) - 500.0
        fa = a.step(1e-3, demand, PlantState(0.0, 0.0, 0.0, 0.0)).force_n
        fb = b.step(1e-3, demand, PlantState(0.1 * k, -3.0, 0.02, 5.0)).force_n
        assert fa == fb
    for kind in ('semi_active', 'pneumatic', 'hydraulic'):
        assert needs_state(make_actuator(dataclasses.replace(p, type=kind)))


def _old_step(p: ActuatorParams, f: float, dt: float, demand: float) -> tuple[float, float]:
    """The ideal actuator's step as written before ``advance`` (min/max, exp every step)."""
    target = min(max(demand, -p.max_force_n), p.max_force_n)
    lagged = target + (f - target) * math.exp(-dt / p.time_constant_s)
    max_move = p.max_force_rate_n_per_s * dt
    return f + min(max(lagged - f, -max_move), max_move), target


@pytest.mark.parametrize('rate', [1.0e6, 1.0e5])
def test_advance_gives_the_floats_of_min_max_and_exp_every_step(rate: float) -> None:
    """Saturated, rate-limited and free steps, uneven step lengths: the very same floats."""
    p = ActuatorParams(time_constant_s=0.005, max_force_n=3000.0, max_force_rate_n_per_s=rate)
    act = IdealActuator(p)
    rng = np.random.default_rng(11)
    f = 0.0
    for k in range(3000):
        dt = 0.001 if k % 7 else float(rng.uniform(1e-4, 3e-3))
        demand = float(rng.normal(0.0, 4000.0))
        f, target = _old_step(p, f, dt, demand)
        assert act.advance(dt, demand) == (f, target)
        assert act.force_n == f
    assert abs(f) <= 3000.0


def test_an_idle_actuator_stays_at_plus_zero_on_a_zero_demand() -> None:
    """What the offline loop's fast path relies on to skip a passive run's actuator."""
    rng = np.random.default_rng(2)
    for tau in (0.0, 0.005):
        act = IdealActuator(ActuatorParams(time_constant_s=tau))
        assert act.idle
        for _ in range(200):
            force, demand = act.advance(float(rng.uniform(1e-5, 0.1)), 0.0)
            assert (force, demand) == (0.0, 0.0) and math.copysign(1.0, force) > 0.0
            assert act.idle
    act.advance(0.001, 10.0)
    assert not act.idle
