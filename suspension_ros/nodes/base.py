"""What every node of the graph shares: shared parameters, QoS, the steady clock, finishing."""

from __future__ import annotations

import time
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.timer import Timer

from suspension_ros.core.scenario import SharedParams
from suspension_ros.core.units import NS_PER_S, step_ns
from suspension_ros.nodes.parameters import declare_group
from suspension_ros.nodes.qos import loop_qos

#: How long a finishing node waits for its subscribers to acknowledge its last messages, s.
ACK_TIMEOUT_S = 5.0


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

    def __init__(self, node_name: str, **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        self.shared = declare_group(self, SharedParams)
        self.qos = loop_qos(self.shared)
        self.dt_ns = step_ns(self.shared.time_step_s)
        self.dt_s = self.dt_ns / NS_PER_S
        self.step_count = self.shared.step_count
        self.lock_step = self.shared.loop_mode == 'lock_step'
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._system_time = not self.get_parameter('use_sim_time').value
        self.done = False
        self.exit_code = 0

    def steady_timer(self, period_s: float, callback) -> Timer:  # noqa: ANN001 - rclpy callback
        """A timer on the steady clock: never follows /clock, never jumps with the wall clock."""
        return self.create_timer(period_s, callback, clock=self.steady)

    def now_ns(self) -> int:
        """Node clock (ROS time) in ns: the stamp of real-time messages.

        Without sim time the ROS clock is the system clock; ``time.time_ns`` reads the same
        CLOCK_REALTIME in a fraction of a microsecond instead of ~7 µs through rclpy.
        """
        if self._system_time:
            return time.time_ns()
        return self.get_clock().now().nanoseconds

    @staticmethod
    def steady_ns() -> int:
        """Steady time in ns: CLOCK_MONOTONIC, the clock of rclpy's STEADY_TIME and the timers."""
        return time.monotonic_ns()

    def finish(self, exit_code: int = 0) -> None:
        """Mark this node's part of the run as over, once its last messages are delivered.

        A reliable writer that is destroyed takes the samples its readers have not acknowledged
        with it; a recorder that lags behind the loop would lose the end of the run. So the loop
        publishers wait (bounded) for every reader to acknowledge before the process exits.
        """
        for pub in self.publishers:
            if pub.topic_name.startswith(('/rosout', '/parameter_events', '/diagnostics')):
                continue
            if not pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S)):
                self.get_logger().warning(
                    f'{pub.topic_name}: not every subscriber acknowledged the last messages'
                )
        self.exit_code = exit_code
        self.done = True
