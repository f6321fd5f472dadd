"""``controller``: the control law; publishes ``controller/command`` (demanded force, N).

Subscribes ``plant/state``, ``road/profile`` and ``plant/body_imu`` (gravity removed with
``gravity_m_s2``). Lock-step: once all three inputs stamped t_k are in, the command for t_k.
Real-time: from the first plant state on, a 1 kHz steady-clock timer computes the command from the newest inputs and stamps it
with the stamp of the plant state it used.
"""

from __future__ import annotations

import sys

from sensor_msgs.msg import Imu, JointState

from suspension_ros.contract import (
    BODY_IMU, CONTROLLER_COMMAND, PLANT_STATE, ROAD_PROFILE, body_acceleration_from_imu_z,
    command_fields, plant_state_from_fields, road_from_fields,
)
from suspension_ros.core.controllers import ControllerInput, ControllerParams, make_controller
from suspension_ros.core.quarter_car import PlantState
from suspension_ros.core.road import RoadSample
from suspension_ros.core.scenario import BodyImuParams
from suspension_ros.nodes import messages
from suspension_ros.nodes.base import LoopNodeBase
from suspension_ros.nodes.entry import run_node
from suspension_ros.nodes.parameters import declare_group
from suspension_ros.nodes.step_sync import StepSync


class ControllerNode(LoopNodeBase):
    """The controller shell; the laws are in :mod:`suspension_ros.core.controllers`."""

    def __init__(self) -> None:
        super().__init__('controller')
        self.params = declare_group(self, ControllerParams)
        self.gravity_m_s2 = declare_group(self, BodyImuParams).gravity_m_s2
        self.law = make_controller(self.params)
        self.pub = self.create_publisher(JointState, CONTROLLER_COMMAND.name, self.qos)
        self.create_subscription(JointState, PLANT_STATE.name, self._on_state, self.qos)
        self.create_subscription(JointState, ROAD_PROFILE.name, self._on_road, self.qos)
        self.create_subscription(Imu, BODY_IMU.name, self._on_imu, self.qos)
        self.k = 0
        if self.lock_step:
            self.sync = StepSync(('state', 'road', 'accel'))
        else:
            self._state = PlantState(0.0, 0.0, 0.0, 0.0)
            self._road = RoadSample(0.0, 0.0)
            self._accel = 0.0
            self._state_stamp_ns: int | None = None

    def _on_state(self, msg: JointState) -> None:
        self._put('state', msg, plant_state_from_fields(messages.fields_of(msg))[0])

    def _on_road(self, msg: JointState) -> None:
        self._put('road', msg, road_from_fields(messages.fields_of(msg)))

    def _on_imu(self, msg: Imu) -> None:
        self._put('accel', msg, body_acceleration_from_imu_z(msg.linear_acceleration.z, self.gravity_m_s2))

    def _put(self, name: str, msg: JointState | Imu, value: object) -> None:
        if not self.lock_step:
            setattr(self, f'_{name}', value)
            if name == 'state':
                self._state_stamp_ns = messages.stamp_ns_of(msg)
                self.start_ticking()
            return
        self.sync.put(name, messages.stamp_ns_of(msg), value)
        stamp = self.k * self.dt_ns
        inputs = self.sync.take(stamp)
        if inputs is None or self.done:
            return
        measured = ControllerInput(stamp / 1e9, inputs['state'], inputs['road'], inputs['accel'])
        self.pub.publish(messages.joint_state(command_fields(self.law.command(self.dt_s, measured)), stamp))
        if self.last_step(self.k):
            self.finish()
        self.k += 1

    def _tick(self) -> None:
        # A command carries the stamp of the plant state it answers (the node clock until one
        # arrived): the latency from that state to the force it causes is then measurable anywhere.
        stamp = self.now_ns() if self._state_stamp_ns is None else self._state_stamp_ns
        measured = ControllerInput(stamp / 1e9, self._state, self._road, self._accel)
        self.pub.publish(messages.joint_state(command_fields(self.law.command(self.dt_s, measured)), stamp))
        self.k += 1
        if self.last_step(self.k - 1):
            self.finish()


def main(args: list[str] | None = None) -> int:
    return run_node(ControllerNode, args)


if __name__ == '__main__':
    sys.exit(main())
