"""``road_generator``: publishes ``road/profile`` (height and rate under the wheel).

Lock-step: on each plant state stamped t_k (of its own namespace), the road sample for t_k,
stamped t_k. Following ``plant/state`` rather than the global ``/clock`` keeps corners that share a
domain apart: each road answers its own plant.
Real-time: from the first plant state on, a 1 kHz steady-clock timer samples the road at the time
since the first tick.
"""

from __future__ import annotations

import sys

from sensor_msgs.msg import JointState

from suspension_ros.contract import PLANT_STATE, ROAD_PROFILE, road_fields
from suspension_ros.core.road import RoadParams, make_road
from suspension_ros.nodes import messages
from suspension_ros.nodes.base import LoopNodeBase
from suspension_ros.nodes.entry import run_node
from suspension_ros.nodes.parameters import declare_group


class RoadGeneratorNode(LoopNodeBase):
    """The road shell; the profiles are in :mod:`suspension_ros.core.road`."""

    def __init__(self) -> None:
        super().__init__('road_generator')
        self.road = make_road(declare_group(self, RoadParams))
        self.pub = self.create_publisher(JointState, ROAD_PROFILE.name, self.qos)
        self.k = 0
        self.create_subscription(JointState, PLANT_STATE.name, self._on_state, self.qos)
        self._last_stamp = -1
        self._t0_ns: int | None = None

    def _publish(self, t_ns: int, stamp_ns: int) -> None:
        self.pub.publish(messages.joint_state(road_fields(self.road.sample(t_ns / 1e9)), stamp_ns))

    def _on_state(self, msg: JointState) -> None:
        if not self.lock_step:
            self.start_ticking()
            return
        stamp = messages.stamp_ns_of(msg)
        if stamp <= self._last_stamp:  # a repeated state: its sample is out already
            return
        self._last_stamp = stamp
        self._publish(stamp, stamp)
        if self.last_step(stamp // self.dt_ns):
            self.finish()

    def _tick(self) -> None:
        now = self.steady.now().nanoseconds
        if self._t0_ns is None:
            self._t0_ns = now
        self._publish(now - self._t0_ns, self.now_ns())
        self.k += 1
        if self.last_step(self.k - 1):
            self.finish()


def main(args: list[str] | None = None) -> int:
    return run_node(RoadGeneratorNode, args)


if __name__ == '__main__':
    sys.exit(main())
