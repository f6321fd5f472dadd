"""The actuators vectorised over variants: the ideal force actuator and the semi-active damper.

Each advances N actuators over one step on the commands of a frame and writes what the scalar
model's ``step`` returns: the force held over the step (row ``FA``) and the demand it worked to
(row ``DEMAND``) (:mod:`suspension_ros.core.batch.frame`). The arithmetic is the scalar models'
(:mod:`suspension_ros.core.actuators.ideal`, :mod:`~suspension_ros.core.actuators.semi_active`),
in their order, with the per-step constants (``exp(-dt / tau)``, ``R_max dt``) computed once as
the scalar models compute them each step, so a variant's force is the scalar model's to the last
bit for the same commands and states.

The pneumatic and hydraulic actuators have no form here: their chamber pressures and valves run
one by one (:func:`batch_actuator_kind` returns None for them).

A command the scalar model would refuse (NaN or infinite) is not refused here: it shows as a
non-finite value in the frame, which the batch detects; that variant is then run one by one,
where the scalar model raises.
"""

from __future__ import annotations

import math
from typing import Protocol, Sequence

import numpy as np

from suspension_ros.core.actuators.params import ActuatorParams
from suspension_ros.core.actuators.semi_active import V_REL_HOLD_M_S
from suspension_ros.core.batch.frame import Frame

#: Actuator types with a vectorised form.
BATCH_ACTUATORS = ('ideal', 'semi_active')


class BatchActuator(Protocol):
    """N actuators: ``step(frame)`` reads COMMAND (and the state), writes FA and DEMAND."""

    def step(self, frame: Frame) -> None: ...


def batch_actuator_kind(p: ActuatorParams) -> str | None:
    """The vectorised form variants with ``p`` share (its type), or None: run one by one."""
    return p.type if p.type in BATCH_ACTUATORS else None


def _column(params: Sequence[ActuatorParams], name: str) -> np.ndarray:
    return np.array([getattr(p, name) for p in params], dtype=np.float64)


def _decay(time_constants_s: np.ndarray, dt_s: float) -> np.ndarray:
    """``exp(-dt / tau)`` per variant as the scalar models compute it; 0 where tau = 0.

    ``target + (c - target) * 0`` is ``target``, the scalar model's value without a lag.
    """
    return np.array([math.exp(-dt_s / tau) if tau > 0.0 else 0.0 for tau in time_constants_s])


class BatchIdealActuator:
    """:class:`~suspension_ros.core.actuators.ideal.IdealActuator` for N variants.

    First-order lag (exact exponential) on the demand clipped to +-F_max, then the rate limit.
    """

    def __init__(self, params: Sequence[ActuatorParams], dt_s: float) -> None:
        n = len(params)
        self._max = _column(params, 'max_force_n')
        self._min = -self._max
        self._decay = _decay(_column(params, 'time_constant_s'), dt_s)
        self._max_move = _column(params, 'max_force_rate_n_per_s') * dt_s
        self._min_move = -self._max_move
        #: The force held over the last step, N: the FA row of the frame the last step wrote
        #: (a view, not a copy: the loop leaves the previous frame intact until the next step).
        self._force = np.zeros(n)
        self._scratch = np.empty(n)

    @property
    def step_constants(self) -> np.ndarray:
        """Per-step constants, shape (5, N): -F_max, F_max (N), exp(-dt / tau), -R dt, R dt (N).

        For a kernel that does this model's steps (:mod:`~suspension_ros.core.batch.compiled`).
        """
        return np.stack([self._min, self._max, self._decay, self._min_move, self._max_move])

    @property
    def force(self) -> np.ndarray:
        """The force held over the last step, N, shape (N,) (a row of the loop's frames)."""
        return self._force

    def hold(self, force: np.ndarray) -> None:
        """Take ``force`` (shape (N,), N) as the force of the last step, done by another form."""
        self._force = force

    def step(self, frame: Frame) -> None:
        target = frame.demand
        np.maximum(frame.command, self._min, out=target)
        np.minimum(target, self._max, out=target)
        f = self._force
        move = self._scratch
        # lagged = target + (f - target) e;  f += clip(lagged - f, -R dt, R dt)
        np.subtract(f, target, out=move)
        move *= self._decay
        move += target
        move -= f
        np.maximum(move, self._min_move, out=move)
        np.minimum(move, self._max_move, out=move)
        np.add(f, move, out=frame.fa)
        self._force = frame.fa


class BatchSemiActiveDamper:
    """:class:`~suspension_ros.core.actuators.semi_active.SemiActiveDamper` for N variants.

    Target coefficient from the command (``force`` mode: ``clip(-F / v_rel, c_min, c_max)``,
    held where ``|v_rel| <= 1e-9 m/s``; ``damping_coefficient`` mode: the command clipped), lag
    on c, force ``-c v_rel`` from the state at the start of the step. Variants may differ in
    ``command_mode``.
    """

    def __init__(self, params: Sequence[ActuatorParams], dt_s: float) -> None:
        self._lo = _column(params, 'c_min_n_s_per_m')
        self._hi = _column(params, 'c_max_n_s_per_m')
        self._decay = _decay(_column(params, 'damping_time_constant_s'), dt_s)
        force_mode = np.array([p.command_mode == 'force' for p in params], dtype=bool)
        self._all_force = bool(force_mode.all())
        self._any_force = bool(force_mode.any())
        self._force_mode = force_mode
        self._c = self._lo.copy()
        self._target = self._lo.copy()

    def step(self, frame: Frame) -> None:
        v_rel = frame.vs - frame.vu
        command = frame.command
        lo, hi = self._lo, self._hi
        if self._any_force:
            moving = (v_rel > V_REL_HOLD_M_S) | (v_rel < -V_REL_HOLD_M_S)
            with np.errstate(divide='ignore', invalid='ignore'):
                c = -command / v_rel
            from_force = np.where(moving, np.minimum(np.maximum(c, lo), hi), self._target)
        if self._all_force:
            target = from_force
        else:
            from_coefficient = np.minimum(np.maximum(command, lo), hi)
            target = (
                np.where(self._force_mode, from_force, from_coefficient)
                if self._any_force
                else from_coefficient
            )
        self._target = target
        self._c = target + (self._c - target) * self._decay
        np.multiply(-self._c, v_rel, out=frame.fa)
        np.multiply(-target, v_rel, out=frame.demand)


def make_batch_actuator(params: Sequence[ActuatorParams], dt_s: float) -> BatchActuator:
    """The vectorised actuator of N variants of one type (``ideal`` or ``semi_active``)."""
    types = {p.type for p in params}
    if types == {'ideal'}:
        return BatchIdealActuator(params, dt_s)
    if types == {'semi_active'}:
        return BatchSemiActiveDamper(params, dt_s)
    raise ValueError(f'make_batch_actuator: no vectorised form for actuator types {types}')
