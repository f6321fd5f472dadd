"""The ``main`` of every node: init, spin until done or signalled, clean shutdown, exit code."""

from __future__ import annotations

import sys
from typing import Callable, Protocol

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from suspension_ros.core.errors import SuspensionError

#: Exit codes: 0 done or stopped by a signal, 2 bad parameters, 3 peers never matched / failure.
EXIT_BAD_PARAMETER = 2
EXIT_FAILURE = 3


class LoopNode(Protocol):
    """A node that may finish by itself (lock-step runs of known length)."""

    done: bool
    exit_code: int


def run_node(make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create the node, spin it until it is done or shut down, and return the exit code.

    SIGINT and SIGTERM shut the context down (rclpy's default handlers); ``finally`` destroys the
    node, which is where nodes that hold files (the recorder) close them.
    """
    rclpy.init(args=args if args is not None else sys.argv)
    node: Node | None = None
    try:
        node = make_node()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while rclpy.ok() and not getattr(node, 'done', False):
            executor.spin_once(timeout_sec=0.1)
        return int(getattr(node, 'exit_code', 0))
    except SuspensionError as exc:
        print(f'{exc}', file=sys.stderr)
        return EXIT_BAD_PARAMETER
    except (KeyboardInterrupt, ExternalShutdownException):
        return int(getattr(node, 'exit_code', 0)) if node is not None else 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
