"""Actuator force, power and energy on constructed force/velocity pairs with closed-form answers.

F = F0 sin(w t), v = V0 sin(w t + phi) gives P = (F0 V0 / 2)(cos phi - cos(2 w t + phi)): over
whole periods T the net energy is F0 V0 T cos(phi) / 2; for phi = pi/2 the positive part is
(F0 V0 / 2) T / pi (mean of max(cos, 0) is 1/pi) and the negative part its opposite.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from suspension_ros.metrics.actuator_metrics import (
    actuator_energy,
    actuator_power_w,
    consumption,
    force_statistics,
    valve_activity,
)

DT = 1e-3
N = 4000  # 4 s: whole periods of 1 Hz
T = N * DT
W = 2 * math.pi * 1.0
t = np.arange(N) * DT
F0, V0 = 800.0, 0.3


def test_force_statistics() -> None:
    rms_f, peak_f = force_statistics(F0 * np.sin(W * t + 0.2))
    assert rms_f == pytest.approx(F0 / math.sqrt(2), rel=1e-12)
    assert peak_f == pytest.approx(F0, rel=1e-4)


@pytest.mark.parametrize('phi', [0.0, 0.4, math.pi / 2, 2.5, math.pi])
def test_net_energy(phi: float) -> None:
    e = actuator_energy(F0 * np.sin(W * t), V0 * np.sin(W * t + phi), DT)
    assert e.net_j == pytest.approx(F0 * V0 * T * math.cos(phi) / 2, abs=1e-9 * F0 * V0 * T)
    assert e.mean_power_w == pytest.approx(F0 * V0 * math.cos(phi) / 2, abs=1e-9 * F0 * V0)
    assert e.positive_j >= 0.0 >= e.negative_j
    assert e.net_j == pytest.approx(e.positive_j + e.negative_j)


def test_quadrature_pair_splits_energy() -> None:
    e = actuator_energy(F0 * np.sin(W * t), V0 * np.sin(W * t + math.pi / 2), DT)
    assert e.positive_j == pytest.approx(
        F0 * V0 / 2 * T / math.pi, rel=1e-4
    )  # max(.,0) kinks: O(dt^2)
    assert e.negative_j == pytest.approx(
        -F0 * V0 / 2 * T / math.pi, rel=1e-4
    )  # max(.,0) kinks: O(dt^2)
    assert e.peak_power_w == pytest.approx(F0 * V0 / 2, rel=1e-4)  # max(.,0) kinks: O(dt^2)


def test_passive_damper_only_absorbs() -> None:
    """F = -c v: P = -c v^2, E- = -c V0^2 T / 2, E+ = 0."""
    c = 1500.0
    v = V0 * np.sin(W * t)
    e = actuator_energy(-c * v, v, DT)
    assert e.positive_j == 0.0
    assert e.negative_j == pytest.approx(-c * V0**2 * T / 2, rel=1e-12)
    np.testing.assert_array_equal(actuator_power_w(-c * v, v), -c * v * v)


def test_consumption() -> None:
    """Flow q0 sin: consumed = exhausted = q0 T / pi over whole periods; constant inflow: q T."""
    q0 = 2e-3
    c = consumption(q0 * np.sin(W * t), DT)
    assert c.consumed == pytest.approx(q0 * T / math.pi, rel=1e-4)  # max(.,0) kinks: O(dt^2)
    assert c.exhausted == pytest.approx(q0 * T / math.pi, rel=1e-4)  # max(.,0) kinks: O(dt^2)
    assert consumption(np.full(N, 1e-4), DT).consumed == pytest.approx(1e-4 * T, rel=1e-12)


def test_valve_activity_counts_each_opening_from_shut() -> None:
    """Pulses of known number and length: openings and open fraction by hand."""
    # Shut, a 3-step pulse to the supply, shut, then the outlet 2 steps straight into the inlet
    # 1 step (open all along: one opening), shut; 12 steps.
    u = np.array([0, 0.5, 1.0, 0.5, 0, 0, -0.5, -1.0, 0.5, 0, 0, 0])
    a = valve_activity(u)
    assert a.openings == 2
    assert a.open_fraction == pytest.approx(6 / 12)
    # Open at the first step: the valve counts as shut before the record, so that is an opening.
    assert valve_activity(np.array([1.0, 1.0, 0.0, 0.3])).openings == 2
    assert valve_activity(np.zeros(5)) == type(a)(0, 0.0)
    with pytest.raises(ValueError, match='valve opening'):
        valve_activity(np.zeros((2, 2)))


def test_errors() -> None:
    with pytest.raises(ValueError, match='differ in shape'):
        actuator_power_w(np.ones(3), np.ones(4))
    with pytest.raises(ValueError, match='dt_s'):
        actuator_energy(np.ones(3), np.ones(3), 0.0)


def test_chunked_accumulator_equals_whole() -> None:
    from suspension_ros.metrics.actuator_metrics import ActuatorAccumulator

    rng = np.random.default_rng(4)
    f = 500.0 * rng.standard_normal(N)
    v = 0.2 * rng.standard_normal(N)
    q = 1e-3 * rng.standard_normal(N)
    acc = ActuatorAccumulator(DT)
    start = 0
    for size in (1, 2, 997, 3000):
        acc.add(f[start : start + size], v[start : start + size], q[start : start + size])
        start += size
    assert start == N
    assert acc.force_statistics() == pytest.approx(force_statistics(f), rel=1e-12)
    whole, part = actuator_energy(f, v, DT), acc.energy()
    for name in ('positive_j', 'negative_j', 'net_j', 'mean_power_w', 'peak_power_w'):
        assert getattr(part, name) == pytest.approx(getattr(whole, name), rel=1e-10), name
    c = acc.consumption()
    assert c is not None
    whole_c = consumption(q, DT)
    assert (c.consumed, c.exhausted) == pytest.approx(
        (whole_c.consumed, whole_c.exhausted), rel=1e-10
    )
    assert ActuatorAccumulator(DT).consumption() is None
