"""``actuator``: turns the demanded force into the achieved one; publishes ``actuator/state``.

Publishes ``actuator/pressure/<chamber>`` (FluidPressure, absolute Pa) for each chamber of a
pneumatic or hydraulic model. Subscribes ``controller/command`` and ``plant/state`` (the stroke and stroke rate that
pneumatic, hydraulic and semi-active models need). Lock-step: once the command and state
stamped t_k are in, advance over [t_k, t_k+1] and publish the force, stamped t_k.
Real-time: from the first plant state on, a 1 kHz steady-clock timer advances on the newest command; the output keeps the
command's stamp (that of the plant state it answers).
"""

from __future__ import annotations

import sys

from sensor_msgs.msg import FluidPressure, JointState

from suspension_ros.contract import (
    ACTUATOR_STATE, CONTROLLER_COMMAND, PLANT_STATE, actuator_fields, command_from_fields, plant_state_from_fields,
    pressure_topic,
)
from suspension_ros.core.actuators import ActuatorOutput, ActuatorParams, make_actuator
from suspension_ros.core.quarter_car import PlantState
from suspension_ros.nodes import messages
from suspension_ros.nodes.base import LoopNodeBase
from suspension_ros.nodes.entry import run_node
from suspension_ros.nodes.parameters import declare_group
from suspension_ros.nodes.step_sync import StepSync


class ActuatorNode(LoopNodeBase):
    """The actuator shell; the models are in :mod:`suspension_ros.core`."""

    def __init__(self) -> None:
        super().__init__('actuator')
        self.params = declare_group(self, ActuatorParams)
        self.model = make_actuator(self.params)
        self.pub = self.create_publisher(JointState, ACTUATOR_STATE.name, self.qos)
        self.pub_pressure = {
            chamber: self.create_publisher(FluidPressure, pressure_topic(chamber).name, self.qos)
            for chamber in self.model.chambers
        }
        self.create_subscription(JointState, CONTROLLER_COMMAND.name, self._on_command, self.qos)
        self.create_subscription(JointState, PLANT_STATE.name, self._on_state, self.qos)
        self.k = 0
        if self.lock_step:
            self.sync = StepSync(('command', 'state'))
        else:
            self._demand_n = 0.0
            self._state = PlantState(0.0, 0.0, 0.0, 0.0)
            self._command_stamp_ns: int | None = None
            self._last_tick_ns: int | None = None

    def _on_command(self, msg: JointState) -> None:
        demand = command_from_fields(messages.fields_of(msg))
        if self.lock_step:
            self.sync.put('command', messages.stamp_ns_of(msg), demand)
            self._advance()
        else:
            self._demand_n = demand
            self._command_stamp_ns = messages.stamp_ns_of(msg)

    def _on_state(self, msg: JointState) -> None:
        state = plant_state_from_fields(messages.fields_of(msg))[0]
        if self.lock_step:
            self.sync.put('state', messages.stamp_ns_of(msg), state)
            self._advance()
        else:
            self._state = state
            self.start_ticking()

    def _advance(self) -> None:
        stamp = self.k * self.dt_ns
        inputs = self.sync.take(stamp)
        if inputs is None or self.done:
            return
        out = self.model.step(self.dt_s, inputs['command'], inputs['state'])
        self._publish(out, stamp)
        if self.last_step(self.k):
            self.finish()
        self.k += 1

    def _publish(self, out: ActuatorOutput, stamp_ns: int) -> None:
        self.pub.publish(messages.joint_state(actuator_fields(out), stamp_ns))
        for chamber, pressure in out.pressures_pa:
            self.pub_pressure[chamber].publish(messages.fluid_pressure(pressure, stamp_ns, chamber))

    def _tick(self) -> None:
        now = self.steady.now().nanoseconds
        h = self.dt_s if self._last_tick_ns is None else min((now - self._last_tick_ns) / 1e9, 10.0 * self.dt_s)
        self._last_tick_ns = now
        out = self.model.step(h, self._demand_n, self._state)
        # Stamped like the command it executed, i.e. with the plant state the force answers.
        stamp = self.now_ns() if self._command_stamp_ns is None else self._command_stamp_ns
        self._publish(out, stamp)
        self.k += 1
        if self.last_step(self.k - 1):
            self.finish()


def main(args: list[str] | None = None) -> int:
    return run_node(ActuatorNode, args)


if __name__ == '__main__':
    sys.exit(main())
