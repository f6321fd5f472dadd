"""The control laws vectorised over variants: each writes the commands of a frame.

Every law of :mod:`suspension_ros.core.controllers` has a form here. Variants batched together
share a *family* (:func:`controller_family`):

- ``linear``: the laws that are a fixed linear combination of the measurements of step k,
  ``u = sum_j G_j y_j`` over the frame rows (z_r, v_r, z_s, v_s, z_u, v_u): passive (G = 0),
  skyhook, groundhook, hybrid, LQR (``-K x`` with x = [z_s - z_u, v_s, z_u - z_r, v_u],
  expanded over the rows), pressure control and the mass-flow velocity law. Variants of any of
  these types share one family, so a batch may compare them. The expanded form sums the terms
  in another order than the scalar laws, so a command agrees with the scalar one to round-off
  (a few units in the last place), not to the bit (skyhook, groundhook: to the bit).
- ``skyhook_clipped``, ``skyhook_on_off``: the semi-active laws, switched per variant.
- ``pid``: the PID with output limit and clamping anti-windup, its integrator and filtered
  derivative per variant, any feedback signal per variant.
- ``mass_flow_sinusoidal``: the open-loop mass-flow sine of seed 000.

Each law is built from the scalar law :func:`~suspension_ros.core.controllers.factory.
make_controller` makes of the same parameters (validated there; the LQR's gains are that law's,
from scipy's Riccati solver), so the gains are exactly the scalar ones.
"""

from __future__ import annotations

import math
from typing import Protocol, Sequence

import numpy as np

from suspension_ros.core.batch import frame as fr
from suspension_ros.core.batch.frame import Frame
from suspension_ros.core.controllers.base import Controller
from suspension_ros.core.controllers.lqr import LqrController
from suspension_ros.core.controllers.params import ControllerParams

#: Controller types of the ``linear`` family.
LINEAR_TYPES = (
    'passive',
    'skyhook',
    'groundhook',
    'hybrid',
    'lqr',
    'pressure_control',
    'mass_flow_velocity',
)
#: The measurement rows a linear law may read, and their names in a :class:`Frame`.
MEASURED_ROWS = {fr.ZR: 'zr', fr.VR: 'vr', fr.ZS: 'zs', fr.VS: 'vs', fr.ZU: 'zu', fr.VU: 'vu'}


class BatchController(Protocol):
    """N control laws: ``command(time_s, frame)`` writes row COMMAND from the measurements."""

    def command(self, time_s: float, frame: Frame) -> None: ...


def controller_family(p: ControllerParams) -> str:
    """The vectorised form variants with ``p`` share (every law has one)."""
    return 'linear' if p.type in LINEAR_TYPES else p.type


def linear_gains(p: ControllerParams, law: Controller) -> dict[int, float]:
    """Frame row -> gain of a ``linear`` law, ``u = sum gain * row`` (rows without a gain: 0).

    ``law`` is the scalar law built from ``p`` (the LQR's gains are read from it).
    """
    t = p.type
    if t == 'passive':
        return {}
    if t == 'skyhook':
        return {fr.VS: -p.skyhook_gain_n_s_per_m}
    if t == 'groundhook':
        return {fr.VU: p.groundhook_gain_n_s_per_m}
    if t == 'hybrid':
        sky = p.hybrid_gain_n_s_per_m * p.hybrid_alpha
        ground = p.hybrid_gain_n_s_per_m * (1.0 - p.hybrid_alpha)
        return {fr.VS: -sky, fr.VU: ground}
    if t == 'lqr':
        assert isinstance(law, LqrController)
        k1, k2, k3, k4 = law.gain
        # -(k1 (z_s - z_u) + k2 v_s + k3 (z_u - z_r) + k4 v_u)
        return {fr.ZS: -k1, fr.ZU: k1 - k3, fr.ZR: k3, fr.VS: -k2, fr.VU: -k4}
    if t == 'pressure_control':
        c, k = p.pressure_control_damping_n_s_per_m, p.pressure_control_stiffness_n_per_m
        sky = p.pressure_control_skyhook_n_s_per_m
        # c (v_s - v_u) - k (z_s - z_u) - c_sky v_s
        return {fr.VS: c - sky, fr.VU: -c, fr.ZS: -k, fr.ZU: k}
    if t == 'mass_flow_velocity':
        g = p.mass_flow_gain_kg_per_m
        base = fr.VR if p.mass_flow_base == 'road' else fr.VU
        return {base: g, fr.VS: -g}
    raise ValueError(f'linear_gains: controller type {t!r} is not a linear law')


class BatchLinearLaw:
    """``u = sum_j G_j y_j`` per variant over the measurement rows (the ``linear`` family).

    Only the rows with a gain for some variant are read: a batch of skyhook laws is one
    multiplication per step, of passive ones none.
    """

    def __init__(self, params: Sequence[ControllerParams], laws: Sequence[Controller]) -> None:
        gains = [linear_gains(p, law) for p, law in zip(params, laws)]
        rows = sorted({row for g in gains for row, value in g.items() if value != 0.0})
        self._names = [MEASURED_ROWS[row] for row in rows]
        self._rows = rows
        self._gains = np.array([[g.get(row, 0.0) for g in gains] for row in rows]).reshape(
            len(rows), len(params)
        )
        self._scratch = np.empty(len(params))

    @property
    def rows(self) -> list[int]:
        """The frame rows the law reads, in the order it sums them."""
        return list(self._rows)

    @property
    def gains(self) -> np.ndarray:
        """The gain of each of :attr:`rows` per variant, shape (len(rows), N)."""
        return self._gains

    def command(self, time_s: float, frame: Frame) -> None:
        out = frame.command
        names = self._names
        if not names:
            out.fill(0.0)
            return
        np.multiply(self._gains[0], getattr(frame, names[0]), out=out)
        for i in range(1, len(names)):
            np.multiply(self._gains[i], getattr(frame, names[i]), out=self._scratch)
            out += self._scratch


class BatchClippedSkyhook:
    """``-c_sky v_s`` where ``v_s (v_s - v_u) > 0``, else 0 (``ClippedSkyhookController``)."""

    def __init__(self, params: Sequence[ControllerParams]) -> None:
        self._neg_gain = -np.array([p.skyhook_gain_n_s_per_m for p in params])

    @property
    def neg_gain(self) -> np.ndarray:
        """``-c_sky`` per variant, N*s/m, shape (N,)."""
        return self._neg_gain

    def command(self, time_s: float, frame: Frame) -> None:
        vs = frame.vs
        on = vs * (vs - frame.vu) > 0.0
        frame.command[:] = np.where(on, self._neg_gain * vs, 0.0)


class BatchOnOffSkyhook:
    """``-c v_rel``, c = c_on where ``v_s v_rel > 0``, else c_off (``OnOffSkyhookController``)."""

    def __init__(self, params: Sequence[ControllerParams]) -> None:
        self._on = np.array([p.on_off_high_damping_n_s_per_m for p in params])
        self._off = np.array([p.on_off_low_damping_n_s_per_m for p in params])

    @property
    def dampings(self) -> tuple[np.ndarray, np.ndarray]:
        """The high and the low damping per variant, N*s/m, shape (N,) each."""
        return self._on, self._off

    def command(self, time_s: float, frame: Frame) -> None:
        vs = frame.vs
        v_rel = vs - frame.vu
        c = np.where(vs * v_rel > 0.0, self._on, self._off)
        frame.command[:] = -c * v_rel


class BatchPid:
    """:class:`~suspension_ros.core.controllers.pid.PidController` for N variants.

    The feedback signal per variant, ``e = z_s - a z_r - b z_u`` with (a, b) = (0, 0)
    body_displacement, (1, 0) body_minus_road, (0, 1) deflection (a term times 0 leaves z_s as
    it is, so e is the scalar law's value to the bit).
    """

    def __init__(self, params: Sequence[ControllerParams], dt_s: float) -> None:
        self._kp = np.array([p.pid_kp_n_per_m for p in params])
        self._ki = np.array([p.pid_ki_n_per_m_s for p in params])
        self._neg_ki = -self._ki
        self._kd = np.array([p.pid_kd_n_s_per_m for p in params])
        self._lim = np.array([p.pid_output_limit_n for p in params])
        self._neg_lim = -self._lim
        self._tf = np.array([p.pid_derivative_filter_time_constant_s for p in params])
        self._tf_dt = self._tf + dt_s
        self._road = np.array(
            [1.0 if p.pid_feedback == 'body_minus_road' else 0.0 for p in params]
        )
        self._wheel = np.array([1.0 if p.pid_feedback == 'deflection' else 0.0 for p in params])
        self._dt = dt_s
        n = len(params)
        self._integral = np.zeros(n)
        self._derivative = np.zeros(n)
        self._previous: np.ndarray | None = None

    def command(self, time_s: float, frame: Frame) -> None:
        e = frame.zs - self._road * frame.zr - self._wheel * frame.zu
        if self._previous is not None:
            self._derivative = (self._tf * self._derivative + e - self._previous) / self._tf_dt
        self._previous = e
        pd = self._kp * e + self._kd * self._derivative
        integral = self._integral + e * self._dt
        u = -(pd + self._ki * integral)
        lim = self._lim
        hold = ((u > lim) | (u < self._neg_lim)) & (u * (self._neg_ki * e) > 0.0)
        if hold.any():
            integral = np.where(hold, self._integral, integral)
            u = np.where(hold, -(pd + self._ki * integral), u)
        self._integral = integral
        frame.command[:] = np.minimum(np.maximum(u, self._neg_lim), lim)


class BatchMassFlowSine:
    """``G sin(2 pi f (t - t0) - phi)`` for t >= t0, 0 before.

    (``MassFlowSinusoidalController``.)
    """

    def __init__(self, params: Sequence[ControllerParams]) -> None:
        self._amplitude = np.array([p.mass_flow_amplitude_kg_s for p in params])
        self._omega = np.array([2.0 * math.pi * p.mass_flow_frequency_hz for p in params])
        self._phase = np.array([p.mass_flow_phase_lag_rad for p in params])
        self._start = np.array([p.mass_flow_start_time_s for p in params])

    def command(self, time_s: float, frame: Frame) -> None:
        tau = time_s - self._start
        value = self._amplitude * np.sin(self._omega * tau - self._phase)
        frame.command[:] = np.where(tau < 0.0, 0.0, value)


def make_batch_controller(
    params: Sequence[ControllerParams], laws: Sequence[Controller], dt_s: float
) -> BatchController:
    """The vectorised law of N variants of one :func:`controller_family`.

    ``laws`` are the scalar laws built from ``params`` (one per variant); ``dt_s`` the loop step.
    """
    families = {controller_family(p) for p in params}
    if len(families) != 1:
        raise ValueError(f'make_batch_controller: the variants differ in family: {families}')
    family = families.pop()
    if family == 'linear':
        return BatchLinearLaw(params, laws)
    if family == 'skyhook_clipped':
        return BatchClippedSkyhook(params)
    if family == 'skyhook_on_off':
        return BatchOnOffSkyhook(params)
    if family == 'pid':
        return BatchPid(params, dt_s)
    if family == 'mass_flow_sinusoidal':
        return BatchMassFlowSine(params)
    raise ValueError(f'make_batch_controller: no vectorised form of controller type {family!r}')
