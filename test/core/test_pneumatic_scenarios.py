"""Pneumatic control laws and the seed scenarios run offline (seeds 000 and 002).

References: the laws' formulas (pneumatic_laws.py); the seed 000 claim that the velocity-difference
law lowers the transmissibility at resonance vs the passive air spring, checked by a dwell at 3
frequencies with the sine road (steady-state half peak-to-peak of the body over the road
amplitude).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from suspension_ros.core.closed_loop import ClosedLoop, simulate
from suspension_ros.core.controllers.base import ControllerInput
from suspension_ros.core.controllers.pneumatic_laws import (
    MassFlowSinusoidalController,
    MassFlowVelocityController,
    PressureControlController,
    cancelling_mass_flow_gain_kg_per_m,
)
from suspension_ros.core.plant.state import PlantState
from suspension_ros.core.roads.sample import RoadSample
from suspension_ros.core.scenario import load_scenario
from suspension_ros.node_params import NODE_PARAMS

SEED000 = 'config/seed000_mass_flow.yaml'
SEED002 = 'config/seed002_air_suspension.yaml'


def measured(
    t: float = 0.0,
    zs: float = 0.0,
    vs: float = 0.0,
    zu: float = 0.0,
    vu: float = 0.0,
    vr: float = 0.0,
) -> ControllerInput:
    return ControllerInput(t, PlantState(zs, vs, zu, vu), RoadSample(0.0, vr), 0.0)


def test_mass_flow_velocity_law() -> None:
    law = MassFlowVelocityController(-0.02, 'unsprung')
    assert law.command(0.001, measured(vs=0.1, vu=0.3, vr=9.0)) == pytest.approx(-0.02 * 0.2)
    road = MassFlowVelocityController(-0.02, 'road')
    assert road.command(0.001, measured(vs=0.1, vu=0.3, vr=0.5)) == pytest.approx(-0.02 * 0.4)


def test_mass_flow_sinusoidal_law_has_its_phase_lag() -> None:
    law = MassFlowSinusoidalController(2e-3, 2.0, math.pi / 2, 1.0)
    assert law.command(0.001, measured(t=0.5)) == 0.0  # before t0
    assert law.command(0.001, measured(t=1.0)) == pytest.approx(-2e-3)  # sin(-pi/2)
    assert law.command(0.001, measured(t=1.125)) == pytest.approx(
        0.0, abs=1e-15
    )  # quarter period later


def test_pressure_control_law() -> None:
    law = PressureControlController(1400.0, 8000.0, 2000.0)
    got = law.command(0.001, measured(zs=0.01, vs=0.2, zu=0.0, vu=-0.1))
    assert got == pytest.approx(1400.0 * 0.3 - 8000.0 * 0.01 - 2000.0 * 0.2)


def test_cancelling_gain_of_seed000() -> None:
    s = load_scenario(SEED000)
    p0 = (
        s.actuator.pneumatic_atmospheric_pressure_pa
        + s.actuator.pneumatic_static_load_n / s.actuator.pneumatic_area_m2
    )
    k = cancelling_mass_flow_gain_kg_per_m(p0, 25e-4, 286.9, 300.0)
    assert k == pytest.approx(-0.02322, rel=1e-3)
    assert s.controller.mass_flow_gain_kg_per_m == pytest.approx(
        k / 2, rel=0.01
    )  # the file takes half


def test_seed002_corner_runs_offline() -> None:
    s = load_scenario(SEED002, node_params=NODE_PARAMS)
    assert s.warnings == ()
    r = simulate(s)
    assert np.all(np.isfinite(r.sprung_position_m)) and np.all(np.isfinite(r.actuator_force_n))
    assert np.max(np.abs(r.actuator_force_n)) > 10.0  # the valves did act
    # the static load stays carried: the body returns close to its static height after the hump
    assert abs(r.sprung_position_m[-1]) < 0.03
    assert np.min(r.tire_force_n) >= 0.0


def test_simulate_records_the_actuator_channels_of_each_step() -> None:
    """The record's actuator_channels are what the model reported at each step, by name."""
    s = load_scenario(SEED002, overrides=['duration_s:=1.2'], node_params=NODE_PARAMS)
    record = simulate(s)
    loop = ClosedLoop(s)
    steps = [dict(loop.step().actuator.channels) for _ in range(len(record))]
    assert set(record.actuator_channels) == set(steps[0]) >= {'mass_flow_kg_s', 'valve_opening'}
    for name, values in record.actuator_channels.items():
        np.testing.assert_array_equal(values, [step[name] for step in steps], err_msg=name)
    assert np.any(record.actuator_channels['valve_opening'] != 0.0)  # the hump opened the valves
    # An actuator without channels of its own (the ideal one) leaves the record's empty.
    ideal = simulate(load_scenario('config/quarter_car_bump.yaml', ['duration_s:=0.1']))
    assert ideal.actuator_channels == {}


def dwell_transmissibility(frequency_hz: float, controller: str) -> float:
    s = load_scenario(
        SEED000,
        overrides=[
            f'road_generator:sine_frequency_hz:={frequency_hz!r}',
            f'controller:type:={controller}',
        ],
    )
    r = simulate(s, duration_s=6.0)
    z = r.sprung_position_m[len(r.time_s) // 2 :]
    return (z.max() - z.min()) / 2.0 / s.road.sine_amplitude_m


def test_seed000_velocity_law_lowers_transmissibility_at_resonance() -> None:
    passive = {f: dwell_transmissibility(f, 'passive') for f in (1.75, 3.0)}
    active = {f: dwell_transmissibility(f, 'mass_flow_velocity') for f in (1.75, 3.0)}
    assert (
        passive[1.75] > 3.0
    )  # the passive air spring resonates near 1.75 Hz (n P0 A^2 / V0 with 178 kg)
    assert active[1.75] < 0.5 * passive[1.75]
    assert active[3.0] < passive[3.0]


def test_seed000_sinusoidal_law_lowers_transmissibility_at_its_frequency() -> None:
    assert dwell_transmissibility(1.75, 'mass_flow_sinusoidal') < 0.5 * dwell_transmissibility(
        1.75, 'passive'
    )


def test_bag_recorder_accepts_pressure_topics() -> None:
    pytest.importorskip('rclpy')
    from suspension_ros.nodes.bag_recorder import topic_type

    assert topic_type('actuator/pressure/air') == 'sensor_msgs/msg/FluidPressure'
    assert topic_type('/actuator/pressure/a') == 'sensor_msgs/msg/FluidPressure'
    assert topic_type('plant/state') == 'sensor_msgs/msg/JointState'
    assert topic_type('actuator/pressure/') is None
    assert topic_type('actuator/pressure/a/b') is None
    assert topic_type('nonsense') is None
