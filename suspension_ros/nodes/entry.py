"""The ``main`` of every node: init, spin until done or signalled, clean shutdown, exit code."""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from types import FrameType
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from suspension_ros.core.errors import SuspensionError

#: Exit codes: 0 done or stopped by a signal, 2 bad parameters, 3 peers never matched / failure.
EXIT_BAD_PARAMETER = 2
EXIT_FAILURE = 3

#: Longest a stopping node keeps taking what has already arrived (the recorder's backlog), s.
DRAIN_LIMIT_S = 5.0
#: Longest the clean-up after the run may take before the process exits without it, s.
SHUTDOWN_LIMIT_S = 10.0


class _StopRequest:
    """SIGINT / SIGTERM set a flag; the spin loop sees it within one spin_once timeout.

    rclpy's own handlers shut the context down at once, which drops what a busy node has
    received but not yet processed (a recorder's backlog) and races with the executor's wait
    (ros2/rclpy#398); with a flag the node stops between callbacks and can drain first.
    """

    def __init__(self) -> None:
        self.signal: int | None = None
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, self._handle)

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        self.signal = signum


def _drain(node: Node, executor: SingleThreadedExecutor) -> None:
    """Run the callbacks of what already arrived, until nothing new was written for 0.2 s.

    Measured on the monotonic clock: the node's own clock may be sim time, frozen after the run.
    """
    progress = getattr(node, 'drain_progress', None)
    if progress is None:
        return
    start = last_change = time.monotonic()
    count = progress()
    while rclpy.ok() and time.monotonic() - start < DRAIN_LIMIT_S and time.monotonic() - last_change < 0.2:
        executor.spin_once(timeout_sec=0.02)
        if progress() != count:
            count = progress()
            last_change = time.monotonic()


def _abandon_shutdown(node: Node | None) -> None:
    code = int(getattr(node, 'exit_code', 0)) if node is not None else 0
    print(f'clean-up did not finish within {SHUTDOWN_LIMIT_S:g} s (DDS shutdown hang); exiting', file=sys.stderr, flush=True)
    os._exit(code)


def run_node(make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create the node, spin it until it is done or signalled, and return the exit code.

    On SIGINT/SIGTERM a node that reports ``drain_progress()`` (the recorder: messages written)
    first processes what it has already received; ``finally`` destroys the node, which is where
    nodes that hold files close them.
    """
    rclpy.init(args=args if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = _StopRequest()
    node: Node | None = None
    executor: SingleThreadedExecutor | None = None
    try:
        node = make_node()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while rclpy.ok() and stop.signal is None and not getattr(node, 'done', False):
            executor.spin_once(timeout_sec=0.1)
        if stop.signal is not None:
            _drain(node, executor)
        return int(getattr(node, 'exit_code', 0))
    except SuspensionError as exc:
        print(f'{exc}', file=sys.stderr)
        return EXIT_BAD_PARAMETER
    except (KeyboardInterrupt, ExternalShutdownException):
        return int(getattr(node, 'exit_code', 0)) if node is not None else 0
    finally:
        # Fast DDS can block for ever while a participant is destroyed (seen a few times in a
        # hundred runs: rmw_destroy_node waits on the discovery thread, signals do not help).
        # The node's work is done by now (the recorder closes its bag before rmw is touched), so a
        # watchdog ends the process if clean-up hangs.
        watchdog = threading.Timer(SHUTDOWN_LIMIT_S, _abandon_shutdown, args=(node,))
        watchdog.daemon = True
        watchdog.start()
        # And if the hang holds the GIL, the kernel ends the process (SIGALRM's default action).
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
        signal.alarm(int(SHUTDOWN_LIMIT_S) + 5)
        # Out of the executor first: destroying a node the executor still holds can spin for ever
        # in destroy_when_not_in_use (seen once in ~44 graph runs).
        if executor is not None:
            if node is not None:
                executor.remove_node(node)
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        watchdog.cancel()
        signal.alarm(0)
