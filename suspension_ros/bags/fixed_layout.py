"""Bulk decoding of fixed-layout CDR messages: numpy over the raw bytes of many messages at once.

A publisher's messages keep their shape: the same frame id, the same JointState names and array
lengths, so every field of every message sits at the same byte offset. :func:`learn_layout`
parses one message field by field (plain CDR, little endian, the alignment rules rosbags reads by)
and returns its :class:`FixedLayout`: the size, the bytes that fix the layout (encapsulation
kind, string and sequence lengths, the strings themselves; not alignment padding, which rclpy
leaves uninitialised) and the offset of the stamp and of every float64. :func:`matching` then
checks thousands of messages against it at once (a few 8-byte words per message), and
:func:`stamps` and :func:`doubles` read their fields at those offsets with unaligned numpy
views over the bytes. A message of another layout (another frame id or name list, big endian,
trailing padding, another type) is not matched: the caller decodes it one by one with rosbags
or :mod:`suspension_ros.cdr`, so the values are those of the per-message decoders either way
(tested against both, ``test/bags/test_fixed_layout.py``).

Shapes: ``sensor_msgs/JointState``, ``sensor_msgs/Imu``, ``sensor_msgs/FluidPressure``,
``rosgraph_msgs/Clock``, ``nav_msgs/Odometry``, ``geometry_msgs/TwistStamped`` (the types of
:mod:`suspension_ros.cdr`). No rclpy here.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Callable, Generic, TypeVar

import numpy as np

from suspension_ros.core.units import NS_PER_S

__all__ = [
    'CLOCK',
    'Columns',
    'PROBE_BASE',
    'FLUID_PRESSURE',
    'FixedLayout',
    'IMU',
    'LayoutCache',
    'JOINT_STATE',
    'ODOMETRY',
    'TWIST_STAMPED',
    'doubles',
    'learn_layout',
    'matching',
    'probe_index',
    'probe_message',
    'stamps',
]

#: What a reader makes of one layout (:class:`LayoutCache`).
P = TypeVar('P')

JOINT_STATE = 'sensor_msgs/msg/JointState'
IMU = 'sensor_msgs/msg/Imu'
FLUID_PRESSURE = 'sensor_msgs/msg/FluidPressure'
CLOCK = 'rosgraph_msgs/msg/Clock'
ODOMETRY = 'nav_msgs/msg/Odometry'
TWIST_STAMPED = 'geometry_msgs/msg/TwistStamped'

#: Byte offset of ``header.stamp`` (int32 sec, uint32 nanosec) after the encapsulation header.
STAMP_AT = 4
#: float64 after the header of each fixed-block type: Imu (orientation 4, its covariance 9,
#: angular velocity 3 and covariance 9, linear acceleration 3 and covariance 9), FluidPressure
#: (pressure, variance), Odometry after child_frame_id (pose 3 + 4 + 36, twist 3 + 3 + 36),
#: TwistStamped (linear 3, angular 3).
_BLOCK_DOUBLES = {IMU: 37, FLUID_PRESSURE: 2, ODOMETRY: 85, TWIST_STAMPED: 6}


@dataclass(frozen=True)
class FixedLayout:
    """Where every field of one message shape sits (byte offsets from the message's start).

    Attributes
    ----------
    msgtype : str
        ROS 2 type name.
    size : int
        Bytes of the message, encapsulation header included.
    words : tuple of (int, int, int)
        ``(offset, mask, expected)`` of the 8-byte little-endian words holding a byte that fixes
        the layout: a message matches when ``word & mask == expected`` for every one.
    double_at : ndarray of int64
        Offset of every float64 of the message, in message order (a JointState: position,
        velocity, effort; the block types: the block).
    frame_id : str
        ``header.frame_id`` (empty for a Clock).
    names : tuple of str
        A JointState's ``name``; empty otherwise.
    lengths : tuple of int
        A JointState's position, velocity and effort lengths; empty otherwise.
    """

    msgtype: str
    size: int
    words: tuple[tuple[int, int, int], ...]
    double_at: np.ndarray
    frame_id: str = ''
    names: tuple[str, ...] = ()
    lengths: tuple[int, ...] = ()

    def joint_index(self, array: str, i: int) -> int:
        """Index in :attr:`double_at` of element ``i`` of a JointState's ``array``."""
        n_position, n_velocity, _ = self.lengths
        base = {'position': 0, 'velocity': n_position, 'effort': n_position + n_velocity}[array]
        return base + i


class _NoLayout(Exception):
    """The message is not one this module reads at fixed offsets."""


class _Parser:
    """Walks one little-endian plain-CDR message, noting which bytes fix its layout."""

    def __init__(self, data: bytes) -> None:
        if len(data) < 12 or data[0] != 0 or data[1] != 1:
            raise _NoLayout('not plain little-endian CDR')
        self.data = data
        self.pos = 4
        self.fixed = [0, 1]  # the encapsulation kind; the two option bytes are not read
        self.double_at: list[int] = []

    def align(self, size: int) -> None:
        self.pos += (-(self.pos - 4)) % size  # padding: not part of the layout

    def uint32(self) -> int:
        self.align(4)
        if self.pos + 4 > len(self.data):
            raise _NoLayout('ends early')
        (value,) = struct.unpack_from('<I', self.data, self.pos)
        self.fixed.extend(range(self.pos, self.pos + 4))
        self.pos += 4
        return value

    def string(self) -> str:
        n = self.uint32()
        end = self.pos + n
        if n == 0 or end > len(self.data) or self.data[end - 1] != 0:
            raise _NoLayout('bad string')
        try:
            text = self.data[self.pos : end - 1].decode('utf-8')
        except UnicodeDecodeError:
            raise _NoLayout('string not UTF-8') from None
        self.fixed.extend(range(self.pos, end))
        self.pos = end
        return text

    def stamp(self) -> None:
        self.align(4)
        self.pos += 8
        if self.pos > len(self.data):
            raise _NoLayout('ends early')

    def doubles(self, count: int) -> None:
        if count == 0:
            return  # rosbags does not align the elements of an empty sequence
        self.align(8)
        self.double_at.extend(range(self.pos, self.pos + 8 * count, 8))
        self.pos += 8 * count
        if self.pos > len(self.data):
            raise _NoLayout('ends early')

    def layout(self, msgtype: str, **fields: object) -> FixedLayout:
        if self.pos != len(self.data):
            raise _NoLayout('bytes after the last field')  # e.g. rclpy's trailing padding
        size = len(self.data)
        fixed = np.zeros(size + 8, dtype=bool)
        fixed[self.fixed] = True
        padded = self.data + bytes(8)
        words = []
        for at in range(0, size, 8):
            mask = sum(0xFF << (8 * k) for k in range(8) if fixed[at + k])
            if mask:
                word = int.from_bytes(padded[at : at + 8], 'little')
                words.append((at, mask, word & mask))
        return FixedLayout(
            msgtype, size, tuple(words), np.asarray(self.double_at, dtype=np.int64), **fields
        )  # type: ignore[arg-type]


def _joint_state(p: _Parser) -> FixedLayout:
    p.stamp()
    frame_id = p.string()
    count = p.uint32()
    if 5 * count > len(p.data):
        raise _NoLayout('bad name count')
    names = tuple(p.string() for _ in range(count))
    lengths = []
    for _ in range(3):
        n = p.uint32()
        if 8 * n > len(p.data):
            raise _NoLayout('bad sequence length')
        p.doubles(n)
        lengths.append(n)
    return p.layout(JOINT_STATE, frame_id=frame_id, names=names, lengths=tuple(lengths))


def _block(msgtype: str) -> Callable[[_Parser], FixedLayout]:
    def learn(p: _Parser) -> FixedLayout:
        p.stamp()
        frame_id = p.string()
        if msgtype == ODOMETRY:
            p.string()  # child_frame_id, part of the layout
        p.doubles(_BLOCK_DOUBLES[msgtype])
        return p.layout(msgtype, frame_id=frame_id)

    return learn


def _clock(p: _Parser) -> FixedLayout:
    p.stamp()
    return p.layout(CLOCK)


_LEARNERS: dict[str, Callable[[_Parser], FixedLayout]] = {
    JOINT_STATE: _joint_state,
    CLOCK: _clock,
    **{msgtype: _block(msgtype) for msgtype in _BLOCK_DOUBLES},
}


def learn_layout(msgtype: str, data: bytes | memoryview) -> FixedLayout | None:
    """The fixed layout of the message ``data`` of type ``msgtype``, or None.

    None for a type this module does not know, and for bytes it does not read at fixed offsets:
    not plain little-endian CDR, a string that is not UTF-8, bytes after the last field (the
    caller decodes such messages one by one).
    """
    learner = _LEARNERS.get(msgtype)
    if learner is None:
        return None
    try:
        return learner(_Parser(bytes(data)))
    except _NoLayout:
        return None


def _view(buf: np.ndarray, dtype: str) -> np.ndarray:
    """Every ``dtype`` value starting at each byte of ``buf`` (overlapping, unaligned)."""
    size = np.dtype(dtype).itemsize
    return np.ndarray((buf.size - size + 1,), dtype=dtype, buffer=buf, offset=0, strides=(1,))


def matching(layout: FixedLayout, buf: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Whether each message starting at ``start`` (indices into ``buf``) has ``layout``.

    The caller has checked that each message is ``layout.size`` bytes long and that ``buf``
    extends at least 8 bytes past every message's start (a padded buffer).

    Returns
    -------
    ndarray of bool, shape (n,)
    """
    ok = np.ones(start.size, dtype=bool)
    words = _view(buf, '<u8')
    for at, mask, expected in layout.words:
        ok &= (words[start + at] & np.uint64(mask)) == np.uint64(expected)
    return ok


def stamps(buf: np.ndarray, start: np.ndarray) -> np.ndarray:
    """``header.stamp`` (a Clock's ``clock``) of each message starting at ``start``, int64 ns."""
    sec = _view(buf, '<i4')[start + STAMP_AT].astype(np.int64)
    nanosec = _view(buf, '<u4')[start + STAMP_AT + 4].astype(np.int64)
    return sec * NS_PER_S + nanosec


def doubles(buf: np.ndarray, start: np.ndarray, double_at: np.ndarray) -> np.ndarray:
    """The float64 at byte offsets ``double_at`` of each message starting at ``start``.

    Returns
    -------
    ndarray of float64, shape (n, len(double_at))
    """
    return _view(buf, '<f8')[start[:, None] + double_at[None, :]]


#: Value of float64 number ``k`` of a probe message: ``PROBE_BASE + k`` (never a model value).
PROBE_BASE = 1.0e12


def probe_message(layout: FixedLayout) -> Any | None:
    """A stand-in for the rosbags message of ``layout`` whose float64 fields carry their index.

    Each float64 ``k`` of the layout (:attr:`FixedLayout.double_at`) reads ``PROBE_BASE + k``,
    so what an extractor written for rosbags messages returns for it tells where in the layout
    each of its values comes from (:func:`probe_index`) or that it is a constant (the contract's
    zeros for an empty array, a NaN for a missing channel). JointState and Imu only (None
    otherwise): the types the bag readers extract from.
    """
    codes = [PROBE_BASE + k for k in range(layout.double_at.size)]
    header = SimpleNamespace(frame_id=layout.frame_id)
    if layout.msgtype == JOINT_STATE:
        n_position, n_velocity, _ = layout.lengths
        return SimpleNamespace(
            header=header,
            name=list(layout.names),
            position=codes[:n_position],
            velocity=codes[n_position : n_position + n_velocity],
            effort=codes[n_position + n_velocity :],
        )
    if layout.msgtype == IMU:

        def vector(at: int, names: str) -> SimpleNamespace:
            return SimpleNamespace(**{n: codes[at + i] for i, n in enumerate(names)})

        return SimpleNamespace(
            header=header,
            orientation=vector(0, 'xyzw'),
            orientation_covariance=codes[4:13],
            angular_velocity=vector(13, 'xyz'),
            angular_velocity_covariance=codes[16:25],
            linear_acceleration=vector(25, 'xyz'),
            linear_acceleration_covariance=codes[28:37],
        )
    return None


def probe_index(layout: FixedLayout, value: float) -> int | None:
    """Index into :attr:`FixedLayout.double_at` that a probe's ``value`` came from, or None."""
    k = value - PROBE_BASE
    if k >= 0 and k == int(k) and int(k) < layout.double_at.size:
        return int(k)
    return None


@dataclass(frozen=True)
class Columns:
    """Where each of an extractor's values comes from in one layout: a float64 or a constant.

    ``index[j]`` is the index into :attr:`FixedLayout.double_at` of value j, or -1 when value
    j is the constant ``constant[j]``.
    """

    layout: FixedLayout
    index: np.ndarray
    constant: np.ndarray

    @classmethod
    def of(cls, layout: FixedLayout, values: tuple[float, ...]) -> Columns:
        """The columns of ``values``, an extractor's output for :func:`probe_message`."""
        found = [probe_index(layout, float(v)) for v in values]
        index = np.asarray([-1 if k is None else k for k in found], dtype=np.int64)
        constant = np.asarray(
            [float(v) if k is None else 0.0 for v, k in zip(values, found)], dtype=float
        )
        return cls(layout, index, constant)

    def read(self, buf: np.ndarray, start: np.ndarray) -> np.ndarray:
        """The values of each message starting at ``start``, shape (n, len(index))."""
        out = np.empty((start.size, self.index.size), dtype=float)
        read = self.index >= 0
        out[:, ~read] = self.constant[~read]
        if read.any():
            out[:, read] = doubles(buf, start, self.layout.double_at[self.index[read]])
        return out


#: Layouts remembered per connection (a publisher seldom has more than one).
MAX_LAYOUTS = 4
#: New layouts learnt per call of :meth:`LayoutCache.split` before the rest is left over.
LEARN_PER_CALL = 2


class LayoutCache(Generic[P]):
    """The layouts one connection's messages came in, each with what a reader makes of it.

    Parameters
    ----------
    msgtype : str
        The connection's message type.
    plan : callable
        ``plan(layout, probe)`` -> what the reader reads from messages of ``layout`` (an object
        with a ``layout`` attribute, usually built from its extractor's output for ``probe``,
        :func:`probe_message`), or None when it cannot (its messages are then decoded one by
        one, and fail there with the reader's own error if they must).
    """

    def __init__(self, msgtype: str, plan: Callable[[FixedLayout, Any], P | None]) -> None:
        self.msgtype = msgtype
        self._plan = plan
        self._plans: list[P] = []

    def learn(self, data: bytes) -> P | None:
        """The plan of the layout of message ``data`` (remembered), or None."""
        layout = learn_layout(self.msgtype, data)
        probe = None if layout is None else probe_message(layout)
        plan = None if layout is None or probe is None else self._plan(layout, probe)
        if plan is not None:
            self._plans.insert(0, plan)
            del self._plans[MAX_LAYOUTS:]
        return plan

    def split(
        self, buf: np.ndarray, start: np.ndarray, size: np.ndarray
    ) -> tuple[list[tuple[P, np.ndarray]], np.ndarray]:
        """Messages (``start``, ``size`` into ``buf``) of a known or learnable layout.

        Returns ``[(plan, indices), ...]`` (indices into ``start``) and the indices of the rest,
        in order.
        """
        left = np.ones(start.size, dtype=bool)
        groups: list[tuple[P, np.ndarray]] = []

        def take(plan: P) -> None:
            layout: FixedLayout = plan.layout  # type: ignore[attr-defined]
            candidates = np.flatnonzero(left & (size == layout.size))
            if candidates.size:
                hit = candidates[matching(layout, buf, start[candidates])]
                if hit.size:
                    groups.append((plan, hit))
                    left[hit] = False

        for plan in list(self._plans):
            take(plan)
        unlearnt = np.zeros(start.size, dtype=bool)
        for _ in range(LEARN_PER_CALL):
            todo = np.flatnonzero(left & ~unlearnt)
            if todo.size == 0:
                break
            first = int(todo[0])
            begin = int(start[first])
            plan = self.learn(buf[begin : begin + int(size[first])].tobytes())
            if plan is None:
                unlearnt[first] = True
            else:
                take(plan)
        return groups, np.flatnonzero(left)
