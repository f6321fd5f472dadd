"""The offline closed loop: road, controller, actuator and plant, stepped as the node graph steps.

Per step k (t_k = k * dt, the lock-step protocol of the node graph):

1. the plant reports its state and outputs at t_k;
2. the road is sampled at t_k; the controller computes its demand from the measurements of
   step k; the actuator advances over [t_k, t_k+1] on that demand and returns its force;
3. the plant integrates to t_k+1 with the road sample and the actuator force of step k.

The node shells call these same objects in this same order, so a lock-step run of the graph and
:func:`simulate` give the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

from suspension_ros.core.controllers import Controller, ControllerInput, make_controller
from suspension_ros.core.errors import ParameterError
from suspension_ros.core.actuators import Actuator, ActuatorOutput, make_actuator
from suspension_ros.core.quarter_car import PlantOutputs, PlantState, QuarterCar
from suspension_ros.core.road import RoadProfile, RoadSample, make_road
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import Scenario

NS_PER_S = 1_000_000_000


def step_ns(time_step_s: float) -> int:
    """The loop step in integer nanoseconds (stamps are k * step_ns exactly)."""
    return int(round(time_step_s * NS_PER_S))


@dataclass(frozen=True)
class StepResult:
    """Everything that happened in one step, stamped t_k."""

    stamp_ns: int
    state: PlantState
    outputs: PlantOutputs
    road: RoadSample
    command_n: float
    actuator: ActuatorOutput


class ClosedLoop:
    """The four models of a scenario wired together; :meth:`step` advances one loop step."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.dt_ns = step_ns(scenario.shared.time_step_s)
        self.dt_s = self.dt_ns / NS_PER_S
        self.road: RoadProfile = make_road(scenario.road)
        self.controller: Controller = make_controller(scenario.controller)
        self.actuator: Actuator = make_actuator(scenario.actuator)
        self.plant = QuarterCar(scenario.plant)
        self.k = 0

    def step(self) -> StepResult:
        """Run step k and advance the plant to t_k+1."""
        stamp_ns = self.k * self.dt_ns
        t_s = stamp_ns / NS_PER_S
        state = self.plant.state
        outputs = self.plant.outputs()
        road = self.road.sample(t_s)
        command = self.controller.command(
            self.dt_s, ControllerInput(t_s, state, road, outputs.body_acceleration_m_s2)
        )
        actuator = self.actuator.step(self.dt_s, command, state)
        self.plant.step(self.dt_s, road.height_m, road.rate_m_s, actuator.force_n)
        self.k += 1
        return StepResult(stamp_ns, state, outputs, road, command, actuator)


def simulate(scenario: Scenario, duration_s: float | None = None) -> RunRecord:
    """Run a scenario offline for ``duration_s`` (default: the scenario's) and record every step."""
    loop = ClosedLoop(scenario)
    duration = scenario.shared.duration_s if duration_s is None else duration_s
    if not duration > 0.0:
        raise ParameterError(
            f'{scenario.source}: duration_s = {duration!r} s: an offline run needs a duration > 0 '
            '(0, "until stopped", is for the node graph)'
        )
    n = int(round(duration / loop.dt_s))
    rec = RunRecord.empty(n)
    for k in range(n):
        r = loop.step()
        rec.time_s[k] = r.stamp_ns / NS_PER_S
        rec.road_height_m[k] = r.road.height_m
        rec.road_rate_m_s[k] = r.road.rate_m_s
        rec.sprung_position_m[k] = r.state.sprung_position_m
        rec.sprung_velocity_m_s[k] = r.state.sprung_velocity_m_s
        rec.unsprung_position_m[k] = r.state.unsprung_position_m
        rec.unsprung_velocity_m_s[k] = r.state.unsprung_velocity_m_s
        rec.suspension_force_n[k] = r.outputs.suspension_force_n
        rec.tire_force_n[k] = r.outputs.tire_force_n
        rec.body_acceleration_m_s2[k] = r.outputs.body_acceleration_m_s2
        rec.command_n[k] = r.command_n
        rec.actuator_force_n[k] = r.actuator.force_n
        rec.actuator_demand_n[k] = r.actuator.demand_n
    rec.static_tire_load_n = scenario.plant.static_tire_load_n
    rec.label = scenario.source
    return rec
