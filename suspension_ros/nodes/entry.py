"""The ``main`` of every node process: init, spin until done or signalled, shutdown, exit code.

:func:`run_node` runs one node (the node executables); :func:`run_nodes` runs several in one
process on one executor (``suspension_loop``), each node leaving the executor and being destroyed
as soon as it is done, as its own process would exit.

Executor: :class:`~suspension_ros.nodes.executor.LeanExecutor` (one persistent wait set, callbacks
called directly; about half the CPU per message of rclpy's executor here, see
``docs/executor.md``). The environment variable ``SUSPENSION_EXECUTOR`` chooses another:

- ``SUSPENSION_EXECUTOR=lean`` (or unset, or empty): the lean executor;
- ``SUSPENSION_EXECUTOR=rclpy``: rclpy's ``SingleThreadedExecutor``, for comparison and as a
  fallback should the lean one misbehave with some rclpy release.

Any other value is a configuration error (exit code 2).

Once its nodes exist, before the first spin, a process freezes its heap
(:func:`freeze_setup_heap`): the tens of thousands of objects that imports and set-up leave
behind then never go through a collection in the run (``docs/realtime.md``, "Start-up stalls").
"""

from __future__ import annotations

import faulthandler
import gc
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from types import FrameType

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from suspension_ros.core.errors import SuspensionError
from suspension_ros.nodes.executor import LeanExecutor
from suspension_ros.nodes.exit_timer import ExitTimer
from suspension_ros.nodes.realtime import apply_realtime_knobs

#: Exit codes: 0 done or stopped by a signal, 2 bad parameters, 3 peers never matched / failure.
EXIT_BAD_PARAMETER = 2
EXIT_FAILURE = 3

#: Longest a stopping process keeps taking what has already arrived (the recorder's backlog), s.
DRAIN_LIMIT_S = 5.0
#: Longest the clean-up after the run may take before the process exits without it, s.
SHUTDOWN_LIMIT_S = 10.0
#: The environment variable that chooses the executor, and its values.
EXECUTOR_ENV = 'SUSPENSION_EXECUTOR'
EXECUTORS = ('lean', 'rclpy')


class _StopRequest:
    """SIGINT / SIGTERM set a flag; the spin loop sees it within one spin_once timeout.

    rclpy's own handlers shut the context down at once, which drops what a busy node has
    received but not yet processed (a recorder's backlog) and races with the executor's wait;
    with a flag the nodes stop between callbacks and can drain first.
    """

    def __init__(self) -> None:
        self.signal: int | None = None
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, self._handle)

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        self.signal = signum


def freeze_setup_heap() -> int:
    """Move every object the collector tracks to its permanent generation; how many it froze.

    :func:`run_nodes` calls it once its nodes exist, before the first spin. By then ~43 000
    container objects are tracked (rclpy, numpy, the package, the nodes) and the process has
    had no full collection yet: the first one would traverse all of them wherever it lands, and
    the ~5 500 that node set-up leaves in the young generations are traversed by the first
    generation-1 collections in the loop, 4-13 ms each in the actuator and the plant in the
    first 0.3 s of a real-time run on 2 loaded cores, against a 10 ms input deadline
    (``docs/realtime.md``, "Start-up stalls"). Frozen objects are never traversed again; what
    the loop allocates is collected as usual.

    No ``gc.collect()`` first: a full collection of those objects took 22-257 ms (median 0.12 s)
    per node process on the loaded machine, CPU taken from peers that are starting too, and
    found 0 to 113 objects to free (140 node starts); ``gc.freeze()`` moves the lists without
    traversing them. Garbage frozen with them stays allocated for the life of the process.
    """
    gc.freeze()
    return gc.get_freeze_count()


def make_executor(context: Context | None = None) -> Executor:
    """The executor ``SUSPENSION_EXECUTOR`` names (default: lean), on ``context`` (None: default).

    Raises
    ------
    SuspensionError
        An unknown value.
    """
    choice = os.environ.get(EXECUTOR_ENV, '').strip().lower() or 'lean'
    if choice == 'lean':
        return LeanExecutor(context=context)
    if choice == 'rclpy':
        return SingleThreadedExecutor(context=context)
    raise SuspensionError(
        f'{EXECUTOR_ENV}={os.environ[EXECUTOR_ENV]!r}: use one of {", ".join(EXECUTORS)}'
    )


def _done(node: Node) -> bool:
    return bool(getattr(node, 'done', False))


def _exit_code(node: Node) -> int:
    return int(getattr(node, 'exit_code', 0))


def _drain(nodes: Sequence[Node], executor: Executor) -> None:
    """Run the callbacks of what already arrived, until nothing new was written for 0.2 s.

    Only nodes that report ``drain_progress()`` (the recorder: messages written) count; without
    one there is nothing to drain. Measured on the monotonic clock: a node's own clock may be sim
    time, frozen after the run.
    """
    progress = [p for p in (getattr(n, 'drain_progress', None) for n in nodes) if p is not None]
    if not progress:
        return

    def written() -> int:
        return sum(p() for p in progress)

    start = last_change = time.monotonic()
    count = written()
    while (
        rclpy.ok()
        and time.monotonic() - start < DRAIN_LIMIT_S
        and time.monotonic() - last_change < 0.2
    ):
        executor.spin_once(timeout_sec=0.02)
        if written() != count:
            count = written()
            last_change = time.monotonic()


class _ShutdownWatchdog:
    """Ends the process with the run's exit code if the clean-up inside the ``with`` block hangs.

    Fast DDS can block for ever while a node is destroyed (seen a few times in a few hundred
    launches: ``rclpy.node.destroy_node`` -> ``rmw_destroy_node``, holding the GIL, so signals
    and Python threads cannot run). The node's work is done by then (the recorder closes its bag
    and every node writes its run record before rmw is touched). Three stages, each one for the
    case the previous cannot handle:

    - ``SHUTDOWN_LIMIT_S - 1``: faulthandler (a C thread, no GIL needed) writes every thread's
      Python stack to stderr, so the node's log shows which clean-up call hung;
    - ``SHUTDOWN_LIMIT_S - 0.5``: a Python timer thread prints one line and exits with
      ``exit_code()`` (when the hang left the GIL free);
    - ``SHUTDOWN_LIMIT_S``: a C-level timer (:class:`~suspension_ros.nodes.exit_timer.ExitTimer`)
      calls ``_exit`` with the exit code it was last given by :meth:`refresh` (GIL held). Where
      that timer is unavailable, SIGALRM's default action ends the process instead (exit -14).
    """

    def __init__(self, exit_code: Callable[[], int]) -> None:
        self._exit_code = exit_code
        self._timer: threading.Timer | None = None
        self._native = ExitTimer()
        self._native_armed = False
        self._deadline = 0.0

    def _abandon(self) -> None:
        print(
            f'clean-up did not finish within {SHUTDOWN_LIMIT_S:g} s (DDS shutdown hang); exiting',
            file=sys.stderr,
            flush=True,
        )
        os._exit(self._exit_code())

    def refresh(self) -> None:
        """Give the C-level timer the current exit code (it cannot ask for it when it fires)."""
        if self._native_armed:
            sys.stdout.flush()
            sys.stderr.flush()
            remaining = max(0.05, self._deadline - time.monotonic())
            self._native.arm(remaining, self._exit_code())

    def __enter__(self) -> '_ShutdownWatchdog':
        sys.stdout.flush()
        sys.stderr.flush()
        self._deadline = time.monotonic() + SHUTDOWN_LIMIT_S
        self._native_armed = self._native.arm(SHUTDOWN_LIMIT_S, self._exit_code())
        if not self._native_armed:
            signal.signal(signal.SIGALRM, signal.SIG_DFL)
            signal.alarm(int(SHUTDOWN_LIMIT_S) + 1)
        self._timer = threading.Timer(SHUTDOWN_LIMIT_S - 0.5, self._abandon)
        self._timer.daemon = True
        self._timer.start()
        faulthandler.dump_traceback_later(SHUTDOWN_LIMIT_S - 1.0, exit=False, file=sys.stderr)
        return self

    def __exit__(self, *exc_info: object) -> None:
        if self._timer is not None:
            self._timer.cancel()
        self._native.cancel()
        if not self._native_armed:
            signal.alarm(0)
        faulthandler.cancel_dump_traceback_later()


def _retire(node: Node, executor: Executor | None) -> None:
    """Out of the executor first, then destroy (where nodes that hold files close them).

    Destroying a node the executor still holds can spin for ever in destroy_when_not_in_use.
    """
    if executor is not None:
        executor.remove_node(node)
    node.destroy_node()


def run_nodes(makers: Sequence[Callable[[], Node]], args: list[str] | None = None) -> int:
    """Create the nodes in order, spin them on one executor until each is done; the exit code.

    - A node whose ``done`` turns true leaves the executor and is destroyed at once (its
      endpoints disappear from the graph, as when its own process exits), while the others go on.
    - On SIGINT/SIGTERM the nodes that report ``drain_progress()`` (the recorder) first process
      what has already arrived; then every node is destroyed, the last created first.
    - Exit code: the largest ``exit_code`` of the nodes (0 when none has one),
      :data:`EXIT_BAD_PARAMETER` when a node rejects its parameters (a
      :class:`~suspension_ros.core.errors.SuspensionError`, printed as one line).

    Parameters
    ----------
    makers
        Callables that each create one node (node classes), in creation order.
    args
        Command line for ``rclpy.init`` (None: ``sys.argv``); its ROS arguments go to every node.
    """
    rclpy.init(
        args=args if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO
    )
    stop = _StopRequest()
    live: list[Node] = []
    finished_codes: list[int] = []
    executor: Executor | None = None

    def worst() -> int:
        return max(finished_codes + [_exit_code(n) for n in live], default=0)

    try:
        # Scheduling and CPU affinity from the environment, before the first node (and its DDS
        # threads) exists; every thread of the process is set either way.
        apply_realtime_knobs(lambda line: print(line, file=sys.stderr, flush=True))
        executor = make_executor()
        for make in makers:
            node = make()
            live.append(node)
            executor.add_node(node)
        freeze_setup_heap()
        while live and rclpy.ok() and stop.signal is None:
            executor.spin_once(timeout_sec=0.1)
            finished = [n for n in live if _done(n)]
            if not finished:
                continue
            if len(finished) == len(live):
                break  # the last ones are destroyed below, under the watchdog
            for node in finished:
                live.remove(node)
                # A hang here would stop the nodes still running: that run failed.
                with _ShutdownWatchdog(lambda: EXIT_FAILURE):
                    _retire(node, executor)
                finished_codes.append(_exit_code(node))  # after its clean-up, which can fail too
        if stop.signal is not None:
            _drain(live, executor)
    except SuspensionError as exc:
        print(f'{exc}', file=sys.stderr)
        return EXIT_BAD_PARAMETER
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        with _ShutdownWatchdog(worst) as watchdog:
            for node in reversed(live):
                try:
                    _retire(node, executor)
                except Exception as exc:  # one node's failed clean-up must not skip the others'
                    print(
                        f'{node.get_name()}: clean-up failed: {exc!r}', file=sys.stderr, flush=True
                    )
                watchdog.refresh()  # its clean-up may have changed the exit code
            if executor is not None:
                executor.shutdown()
            rclpy.try_shutdown()
    # After the clean-up: a node can still fail there (the recorder closing its bag, disk full).
    return worst()


def run_node(make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create one node, spin it until it is done or signalled, and return its exit code.

    :func:`run_nodes` with one node: on SIGINT/SIGTERM a node that reports ``drain_progress()``
    first processes what it has already received; destroying the node is where nodes that hold
    files close them.
    """
    return run_nodes([make_node], args)
