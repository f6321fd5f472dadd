"""``road_generator``: publishes ``road/profile`` (height and rate under the wheel).

Lock-step: on each /clock tick t_k from the plant, the road sample for t_k, stamped t_k.
Real-time: a 1 kHz steady-clock timer samples the road at the time since the first tick.
"""

from __future__ import annotations

import sys

from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from suspension_ros.contract import CLOCK, ROAD_PROFILE, road_fields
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
        if self.lock_step:
            self.create_subscription(Clock, CLOCK.name, self._on_clock, self.qos)
            self._last_stamp = -1
        else:
            self._t0_ns: int | None = None
            self.steady_timer(self.dt_s, self._tick)

    def _publish(self, t_ns: int, stamp_ns: int) -> None:
        self.pub.publish(messages.joint_state(road_fields(self.road.sample(t_ns / 1e9)), stamp_ns))

    def _on_clock(self, msg: Clock) -> None:
        stamp = msg.clock.sec * messages.NS_PER_S + msg.clock.nanosec
        if stamp <= self._last_stamp:  # a repeated tick: its sample is out already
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
