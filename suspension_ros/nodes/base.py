"""What every loop node shares: the shared parameters, the loop QoS, the step clock, finishing."""

from __future__ import annotations

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.timer import Timer

from suspension_ros.core.closed_loop import step_ns
from suspension_ros.core.scenario import SharedParams
from suspension_ros.nodes.parameters import declare_group
from suspension_ros.nodes.qos import loop_qos


class LoopNodeBase(Node):
    """A node of the 1 kHz loop.

    Attributes
    ----------
    shared : SharedParams
        Time step, duration, loop mode, QoS.
    dt_ns : int
        Loop step in integer nanoseconds; step k is stamped ``k * dt_ns`` in lock-step.
    step_count : int or None
        Steps in a run (None: until stopped).
    done, exit_code
        Set when the node has finished its part of the run; ``entry.run_node`` then returns.
    """

    def __init__(self, node_name: str) -> None:
        super().__init__(node_name)
        self.shared = declare_group(self, SharedParams)
        self.qos = loop_qos(self.shared)
        self.dt_ns = step_ns(self.shared.time_step_s)
        self.dt_s = self.dt_ns / 1e9
        self.step_count = self.shared.step_count
        self.lock_step = self.shared.loop_mode == 'lock_step'
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.done = False
        self.exit_code = 0

    def steady_timer(self, period_s: float, callback) -> Timer:  # noqa: ANN001 - rclpy callback
        """A timer on the steady clock: never follows /clock, never jumps with the wall clock."""
        return self.create_timer(period_s, callback, clock=self.steady)

    def now_ns(self) -> int:
        """Node clock (ROS time) in ns: the stamp of real-time messages."""
        return self.get_clock().now().nanoseconds

    def finish(self, exit_code: int = 0) -> None:
        """Mark this node's part of the run as over."""
        self.exit_code = exit_code
        self.done = True

    def last_step(self, k: int) -> bool:
        """Whether step ``k`` is the final step of a bounded run."""
        return self.step_count is not None and k >= self.step_count - 1
