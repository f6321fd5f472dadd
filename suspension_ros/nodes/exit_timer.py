"""A timer that ends the process with a chosen exit code without needing the GIL.

Why: Fast DDS can block for ever while a node is destroyed (``rmw_destroy_node``), inside an
rclpy call that holds the GIL, so no Python thread and no Python signal handler can run. A
POSIX timer with ``SIGEV_THREAD`` notification (``timer_create(2)``) makes the C library start a
thread of its own when the timer expires and call the notify function with the timer's
``sigval``; with ``_exit`` as that function and the exit code as the value, the process ends
with that code whatever the interpreter is doing. ``_exit`` skips atexit handlers and buffers:
what must be on disk (bags, run records) is closed before the timer is armed, and the caller
flushes stdout/stderr first.

The ``sigval`` union (int and pointer) is passed in the first integer register on x86-64 and
aarch64 Linux, where ``_exit(int)`` reads it. Where ``timer_create`` or ``_exit`` cannot be found
(another C library), :meth:`ExitTimer.arm` returns False and the caller falls back to a signal.
"""

from __future__ import annotations

import ctypes
import ctypes.util

from suspension_ros.core.units import NS_PER_S

#: ``sigev_notify`` value: call a function in a new thread (Linux ``<bits/sigevent-consts.h>``).
_SIGEV_THREAD = 2
_CLOCK_MONOTONIC = 1


class _Timespec(ctypes.Structure):
    _fields_ = [('tv_sec', ctypes.c_long), ('tv_nsec', ctypes.c_long)]


class _Itimerspec(ctypes.Structure):
    _fields_ = [('it_interval', _Timespec), ('it_value', _Timespec)]


class _SigevThread(ctypes.Structure):
    _fields_ = [('function', ctypes.c_void_p), ('attribute', ctypes.c_void_p)]


class _SigevUnion(ctypes.Union):
    # The kernel's struct sigevent is 64 bytes: the padding fixes the union's size.
    _fields_ = [('pad', ctypes.c_int * 12), ('tid', ctypes.c_int), ('thread', _SigevThread)]


class _Sigevent(ctypes.Structure):
    _fields_ = [
        ('value', ctypes.c_void_p),
        ('signo', ctypes.c_int),
        ('notify', ctypes.c_int),
        ('un', _SigevUnion),
    ]


def _libc() -> ctypes.CDLL | None:
    try:
        libc = ctypes.CDLL(ctypes.util.find_library('c') or None, use_errno=True)
        libc.timer_create, libc.timer_settime, libc.timer_delete, libc._exit  # noqa: B018
    except (OSError, AttributeError):
        return None
    return libc


class ExitTimer:
    """One-shot timer: ``arm(seconds, code)`` ends the process with ``code`` after ``seconds``.

    ``arm`` again replaces the pending expiry (new code, new delay); :meth:`cancel` removes it.
    """

    def __init__(self) -> None:
        self._libc = _libc()
        self._timer: ctypes.c_void_p | None = None

    def arm(self, seconds: float, exit_code: int) -> bool:
        """Exit with ``exit_code`` (0-255) in ``seconds`` (s, > 0); False when unsupported here."""
        self.cancel()
        if self._libc is None:
            return False
        event = _Sigevent()
        event.notify = _SIGEV_THREAD
        event.value = int(exit_code) & 0xFF
        event.un.thread.function = ctypes.cast(self._libc._exit, ctypes.c_void_p).value
        timer = ctypes.c_void_p()
        if self._libc.timer_create(_CLOCK_MONOTONIC, ctypes.byref(event), ctypes.byref(timer)):
            return False
        whole = int(seconds)
        expiry = _Itimerspec(_Timespec(0, 0), _Timespec(whole, int((seconds - whole) * NS_PER_S)))
        if self._libc.timer_settime(timer, 0, ctypes.byref(expiry), None):
            self._libc.timer_delete(timer)
            return False
        self._timer = timer
        return True

    def cancel(self) -> None:
        """Remove a pending expiry (nothing when none is armed)."""
        if self._timer is not None and self._libc is not None:
            self._libc.timer_delete(self._timer)
        self._timer = None
