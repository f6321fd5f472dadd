"""``quarter_car_plant``: the quarter car; in lock-step it owns simulated time and publishes /clock.

Publishes ``plant/state``, ``plant/body_imu`` (and ``/clock`` in lock-step); subscribes
``road/profile`` and ``actuator/state``.

Lock-step, per step k: publish /clock = t_k, the state and the IMU at t_k; once the road sample
and the actuator output stamped t_k are both in, integrate to t_k+1 and publish step k+1. Before
step 0 it waits until its endpoints are matched (``min_state_subscribers`` subscriptions on
plant/state), failing after ``start_timeout_s`` with the list of what is missing.

Real-time: after the same start gate, a 1 kHz steady-clock timer integrates over the measured time since the last tick with
the newest road sample and actuator force it holds (zero-order hold), then publishes.
"""

from __future__ import annotations

import sys

from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

from suspension_ros.contract import (
    ACTUATOR_STATE, BODY_IMU, CLOCK, IMU_FRAME_ID, PLANT_STATE, ROAD_PROFILE,
    actuator_from_fields, imu_specific_force_z, plant_state_fields, road_from_fields,
)
from suspension_ros.core.quarter_car import QuarterCar, QuarterCarParams
from suspension_ros.core.road import RoadSample
from suspension_ros.core.scenario import PlantLoopParams
from suspension_ros.nodes import messages
from suspension_ros.nodes.base import LoopNodeBase
from suspension_ros.nodes.entry import EXIT_FAILURE, run_node
from suspension_ros.nodes.parameters import declare_group
from suspension_ros.nodes.step_sync import StepSync


class QuarterCarPlantNode(LoopNodeBase):
    """The plant shell; all physics is :class:`~suspension_ros.core.quarter_car.QuarterCar`."""

    def __init__(self) -> None:
        super().__init__('quarter_car_plant')
        self.params = declare_group(self, QuarterCarParams)
        self.loop_params = declare_group(self, PlantLoopParams)
        self.plant = QuarterCar(self.params)
        self.pub_state = self.create_publisher(JointState, PLANT_STATE.name, self.qos)
        self.pub_imu = self.create_publisher(Imu, BODY_IMU.name, self.qos)
        self.sub_road = self.create_subscription(JointState, ROAD_PROFILE.name, self._on_road, self.qos)
        self.sub_actuator = self.create_subscription(JointState, ACTUATOR_STATE.name, self._on_actuator, self.qos)
        self.k = 0
        self.pub_clock = self.create_publisher(Clock, CLOCK.name, self.qos) if self.lock_step else None
        self.sync = StepSync(('road', 'force'))
        self._road = RoadSample(0.0, 0.0)
        self._force_n = 0.0
        self._last_tick_ns: int | None = None
        # Both modes start only once the peers are matched, so no node misses the first steps.
        self._start_deadline_ns = self.steady.now().nanoseconds + int(self.shared.start_timeout_s * 1e9)
        self._start_timer = self.steady_timer(0.005, self._try_start)

    # -- start gate (both modes) ---------------------------------------------------------------
    def missing_peers(self) -> list[str]:
        """What is not matched yet, as readable items (empty when step 0 may start)."""
        missing = []
        want = max(1, self.loop_params.min_state_subscribers)
        if self.pub_state.get_subscription_count() < want:
            missing.append(f'{self.pub_state.topic_name}: {self.pub_state.get_subscription_count()} of {want} subscribers')
        if self.sub_road.get_publisher_count() < 1:
            missing.append(f'{self.sub_road.topic_name}: no publisher (road_generator)')
        if self.sub_actuator.get_publisher_count() < 1:
            missing.append(f'{self.sub_actuator.topic_name}: no publisher (actuator)')
        return missing

    def _try_start(self) -> None:
        missing = self.missing_peers()
        if not missing:
            self._start_timer.cancel()
            steps = self.step_count or 'unbounded'
            self.get_logger().info(f'peers matched; starting {steps} {self.shared.loop_mode} steps')
            if self.lock_step:
                self._publish_step()
            else:
                self.start_ticking()
        elif self.steady.now().nanoseconds > self._start_deadline_ns:
            self._start_timer.cancel()
            self.get_logger().error(
                f'peers not matched after start_timeout_s = {self.shared.start_timeout_s} s: ' + '; '.join(missing)
            )
            self.finish(EXIT_FAILURE)

    # -- lock-step -------------------------------------------------------------------------------
    def _publish_step(self) -> None:
        stamp = self.k * self.dt_ns
        self.pub_clock.publish(messages.clock(stamp))
        self._publish_state(stamp)

    def _publish_state(self, stamp_ns: int) -> None:
        out = self.plant.outputs()
        self.pub_state.publish(messages.joint_state(plant_state_fields(self.plant.state, out), stamp_ns))
        specific_force = imu_specific_force_z(out.body_acceleration_m_s2, self.params.gravity_m_s2)
        self.pub_imu.publish(messages.imu(specific_force, stamp_ns, IMU_FRAME_ID))

    def _on_road(self, msg: JointState) -> None:
        road = road_from_fields(messages.fields_of(msg))
        if self.lock_step:
            self.sync.put('road', messages.stamp_ns_of(msg), road)
            self._advance()
        else:
            self._road = road

    def _on_actuator(self, msg: JointState) -> None:
        force = actuator_from_fields(messages.fields_of(msg)).force_n
        if self.lock_step:
            self.sync.put('force', messages.stamp_ns_of(msg), force)
            self._advance()
        else:
            self._force_n = force

    def _advance(self) -> None:
        inputs = self.sync.take(self.k * self.dt_ns)
        if inputs is None or self.done:
            return
        road: RoadSample = inputs['road']
        self.plant.step(self.dt_s, road.height_m, road.rate_m_s, inputs['force'])
        if self.last_step(self.k):
            self.get_logger().info(f'run complete: {self.k + 1} steps')
            self.finish()
            return
        self.k += 1
        self._publish_step()

    # -- real-time ----------------------------------------------------------------------------
    def _tick(self) -> None:
        now = self.steady.now().nanoseconds
        if self._last_tick_ns is not None:
            # Integrate over the time that really passed, so simulated time keeps up with the
            # wall clock when a tick is late; capped so a stall cannot produce a huge step.
            h = min((now - self._last_tick_ns) / 1e9, 10.0 * self.dt_s)
            self.plant.step(h, self._road.height_m, self._road.rate_m_s, self._force_n)
        self._last_tick_ns = now
        self._publish_state(self.now_ns())
        self.k += 1
        if self.last_step(self.k - 1):
            self.finish()


def main(args: list[str] | None = None) -> int:
    return run_node(QuarterCarPlantNode, args)


if __name__ == '__main__':
    sys.exit(main())
