"""Time as the loop counts it: integer nanoseconds, the unit of every ROS 2 stamp.

A ``builtin_interfaces/Time`` is ``sec`` (int32) plus ``nanosec`` (uint32, below one second);
everything here holds a stamp as one integer of nanoseconds, so that step k of the loop is
``k * dt_ns`` exactly. No imports at all: core, the CDR codec, bags, nodes and the benchmark all
use this module.
"""

from __future__ import annotations

#: Nanoseconds per second.
NS_PER_S = 1_000_000_000


def stamp_ns(sec: int, nanosec: int) -> int:
    """The stamp ``sec`` s + ``nanosec`` ns (a ``builtin_interfaces/Time``) in integer ns."""
    return sec * NS_PER_S + nanosec


def sec_nanosec(ns: int) -> tuple[int, int]:
    """``(sec, nanosec)`` of the integer-ns stamp ``ns``, nanosec in [0, NS_PER_S).

    Floor division: a negative stamp gets a negative ``sec`` and a non-negative ``nanosec``, as
    ``builtin_interfaces/Time`` requires.
    """
    return divmod(ns, NS_PER_S)


def step_ns(time_step_s: float) -> int:
    """The loop step ``time_step_s`` (s) in integer ns (step k is stamped k * step_ns exactly)."""
    return int(round(time_step_s * NS_PER_S))
