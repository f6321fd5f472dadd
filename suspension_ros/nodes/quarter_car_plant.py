"""``quarter_car_plant``: the quarter car; it owns the cycle, and in lock-step simulated time.

Publishes ``plant/body_imu`` and ``plant/state`` (and in lock-step the clock on its
``clock_topic``); subscribes ``road/profile`` and ``actuator/state``. Before step 0 it waits until
its endpoints are matched (``min_state_subscribers`` subscriptions on plant/state, a publisher on
each input), failing after ``start_timeout_s`` with the list of what is missing.

Lock-step, per step k: publish the clock t_k, the IMU and the state at t_k; once the road sample
and the actuator output stamped t_k are both in, integrate to t_k+1 and publish step k+1.

Real time: a 1 kHz steady-clock timer integrates over the measured time since the last tick with
the newest road sample and actuator force it holds (zero-order hold), then publishes the state
stamped with the node clock.

With ``timing_record_path`` set, the plant writes its run record (an ``.npz``,
:mod:`suspension_ros.timing_record`) at the end of the run, as every loop node does (steps
planned and done, states published, exit code), plus in both modes the system-clock times of its
start gate and of its finish (what the benchmark times the loop by); in real time also the tick
times, the stamps of the states and of the force applied at each tick, and every force arrival:
the state -> applied force latency measured where it matters.
"""

from __future__ import annotations

import sys
from typing import Any, Sequence

from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

from suspension_ros.contract import (
    actuator_from_fields,
    imu_specific_force_z,
    plant_state_fields,
    road_from_fields,
)
from suspension_ros.core.errors import NonFiniteInput
from suspension_ros.core.failsafe import InputCheck
from suspension_ros.core.names import ACTUATOR_STATE, BODY_IMU, PLANT_STATE, ROAD_PROFILE
from suspension_ros.core.plant.params import QuarterCarParams
from suspension_ros.core.plant.quarter_car import QuarterCar
from suspension_ros.core.roads.sample import RoadSample
from suspension_ros.core.scenario import PlantLoopParams
from suspension_ros.nodes import messages
from suspension_ros.nodes.entry import EXIT_FAILURE, run_node
from suspension_ros.nodes.stage import ClockOwnerStage


class QuarterCarPlantNode(ClockOwnerStage):
    """Plant shell; physics in :class:`~suspension_ros.core.plant.quarter_car.QuarterCar`."""

    FORCE_INPUTS = ('force',)

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__('quarter_car_plant', **node_kwargs)
        self.params = self.groups[QuarterCarParams]
        self.loop_params = self.groups[PlantLoopParams]
        # Prepared for the loop step: in lock-step every step takes the affine RK4 (or its stage
        # fallback) exactly as the offline loop does, so the two give the same floats.
        self.plant = QuarterCar(self.params, time_step_s=self.dt_s)
        self.pub_imu = self.create_publisher(Imu, BODY_IMU.name, self.qos)
        self.pub_state = self.create_publisher(JointState, PLANT_STATE.name, self.qos)
        self.pub_clock = (
            self.create_publisher(Clock, self.loop_params.clock_topic, self.qos)
            if self.lock_step and self.loop_params.clock_topic
            else None
        )
        read_road, read_force = messages.JointStateReader(), messages.JointStateReader()

        def road(data: bytes) -> tuple[int, RoadSample]:
            stamp, fields = read_road(data)
            return stamp, road_from_fields(fields)

        def force(data: bytes) -> tuple[int, float]:
            stamp, fields = read_force(data)
            return stamp, actuator_from_fields(fields).force_n

        check = self.check = InputCheck.for_plant(self.failsafe)
        self.sub_road = self.add_input(
            'road',
            ROAD_PROFILE,
            JointState,
            road,
            RoadSample(0.0, 0.0),
            plausible=lambda r: (
                check.ok('road_height', r.height_m) and check.ok('road_rate', r.rate_m_s)
            ),
        )
        self.sub_actuator = self.add_input(
            'force',
            ACTUATOR_STATE,
            JointState,
            force,
            0.0,
            plausible=lambda f: check.ok('actuator_force', f),
        )

    def missing_peers(self) -> list[str]:
        missing = []
        want = max(1, self.loop_params.min_state_subscribers)
        if self.pub_state.get_subscription_count() < want:
            have = self.pub_state.get_subscription_count()
            missing.append(f'{self.pub_state.topic_name}: {have} of {want} subscribers')
        if self.sub_road.get_publisher_count() < 1:
            missing.append(f'{self.sub_road.topic_name}: no publisher (road_generator)')
        if self.sub_actuator.get_publisher_count() < 1:
            missing.append(f'{self.sub_actuator.topic_name}: no publisher (actuator)')
        return missing

    def publish_step(self, stamp_ns: int) -> None:
        if self.pub_clock is not None:
            self.pub_clock.publish(messages.clock(stamp_ns))
        out = self.plant.outputs()
        # The IMU before the state: a controller that answers the state then holds this step's IMU.
        specific_force = imu_specific_force_z(out.body_acceleration_m_s2, self.params.gravity_m_s2)
        self.pub_imu.publish(messages.imu(specific_force, stamp_ns, self.loop_params.imu_frame_id))
        self.pub_state.publish(
            messages.joint_state(plant_state_fields(self.plant.state, out), stamp_ns)
        )
        self.published += 1

    def advance(self, inputs: dict[str, Any], h_s: float, stale: Sequence[str] = ()) -> None:
        road: RoadSample = inputs['road']
        # Without a fresh force the car keeps its springs and dampers: no actuator force.
        force = 0.0 if 'force' in stale else inputs['force']
        try:
            self.plant.step(h_s, road.height_m, road.rate_m_s, force)
        except NonFiniteInput as exc:
            self.finish_run(EXIT_FAILURE, f'the plant cannot go on at step {self.k}: {exc}')

    def rejection_reason(self, name: str) -> str:
        return self.check.last_rejection

    def stale_action(self, name: str) -> str:
        if name == 'force':
            return 'applying no actuator force (the passive suspension) until it is fresh'
        return 'holding the last road sample until it is fresh'


def main(args: list[str] | None = None) -> int:
    """``quarter_car_plant [--ros-args ...]``: run the plant node; its exit code."""
    return run_node(QuarterCarPlantNode, args)


if __name__ == '__main__':
    sys.exit(main())
