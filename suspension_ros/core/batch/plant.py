"""N quarter cars stepped at once: the plant of a batch, on frames of shape (ROWS, N).

:class:`BatchQuarterCar` is :class:`~suspension_ros.core.plant.quarter_car.QuarterCar` for N
variants whose parameters differ but whose elements are of one kind (all linear, or e.g. all a
gas spring with a bilinear damper and bump stops; :func:`plant_kind`). Per step it reads frame
k (road, held actuator force, state) and writes into frame k + 1 the state at t_k+1 and what the
scalar plant's ``outputs()`` reports there: suspension force, tire force and body acceleration,
with the road and the force of step k held (:mod:`suspension_ros.core.batch.frame`).

- **Linear spring and damper** (the default plant): one affine map per variant, applied to all
  of them in one ``einsum`` (:mod:`suspension_ros.core.batch.affine`), which also gives the tire
  force of the four RK4 stages. Where one of them is negative for a variant with
  ``tire_lift_off`` (the tire would leave the road within the step), that variant's step is
  redone stage by stage with the clamp (:func:`~suspension_ros.core.batch.rk4.rk4_step`),
  vectorised over those variants: the scalar plant's step, to the last bit.
- **Nonlinear elements** (tabulated or gas spring, bilinear or tabulated damper, bump stops,
  friction): the stage-by-stage RK4 for every variant, with the vectorised elements
  (:mod:`suspension_ros.core.batch.elements`).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from suspension_ros.core.batch import frame as fr
from suspension_ros.core.batch.affine import affine_step_rows
from suspension_ros.core.batch.elements import BatchElements, element_kind
from suspension_ros.core.batch.frame import Frame
from suspension_ros.core.batch.rk4 import Forces, State, rk4_step
from suspension_ros.core.plant.factory import make_elements
from suspension_ros.core.plant.params import QuarterCarParams

#: The minimum of an array along an axis, without ``ndarray.min``'s Python wrapper.
_min = np.minimum.reduce
#: The same ignoring NaN: a diverged variant's NaN must not hide another's negative value.
_fmin = np.fmin.reduce
try:
    # numpy.einsum without its Python wrapper, which only passes ``out`` on when ``optimize`` is
    # off and costs a few microseconds a call (some 5 % of a step of 1000 variants).
    from numpy._core.multiarray import c_einsum as _einsum
except ImportError:  # another numpy layout: the public function
    _einsum = np.einsum


def plant_kind(p: QuarterCarParams) -> tuple[str, ...]:
    """What variants must share to be stepped by one :class:`BatchQuarterCar`.

    ``('linear',)`` for linear spring and damper without bump stops and friction (the scalar
    plant's linear fast path), else ``('elements', spring, damper, stops, friction)``.
    """
    e = make_elements(p)
    if e.is_linear:
        return ('linear',)
    spring, damper, stops, friction = element_kind(e)
    return ('elements', spring, damper, str(stops), str(friction))


def _column(params: Sequence[QuarterCarParams], name: str) -> np.ndarray:
    return np.array([getattr(p, name) for p in params], dtype=np.float64)


class BatchQuarterCar:
    """The quarter cars of N variants of one :func:`plant_kind`, stepped on frames.

    Parameters
    ----------
    params : sequence of QuarterCarParams
        One per variant (N), validated, all of one :func:`plant_kind`.
    dt_s : float
        The loop step h, s (the affine map is built for it).
    kind : tuple of str, optional
        The :func:`plant_kind` of every variant, when the caller knows it (the planner's
        groups); else found from ``params`` (and checked to be one).

    Attributes
    ----------
    failed : numpy.ndarray of bool, shape (N,)
        Variants whose elements left their domain (a gas spring at zero volume); their values
        are not the scalar plant's, the caller runs them one by one.
    """

    def __init__(
        self,
        params: Sequence[QuarterCarParams],
        dt_s: float,
        kind: tuple[str, ...] | None = None,
    ) -> None:
        if kind is None:
            kinds = {plant_kind(p) for p in params}
            if len(kinds) != 1:
                raise ValueError(
                    f'BatchQuarterCar: the variants differ in their elements: {kinds}'
                )
            kind = kinds.pop()
        self.n = len(params)
        self.h = float(dt_s)
        self.linear = kind == ('linear',)
        self._ms = _column(params, 'sprung_mass_kg')
        self._mu = _column(params, 'unsprung_mass_kg')
        self._ks_neg = -_column(params, 'spring_stiffness_n_per_m')
        self._cs = _column(params, 'damping_n_s_per_m')
        self._kt = _column(params, 'tire_stiffness_n_per_m')
        self._ct = _column(params, 'tire_damping_n_s_per_m')
        self._w = np.array([p.static_tire_load_n for p in params], dtype=np.float64)
        self._lift = np.array([p.tire_lift_off for p in params], dtype=bool)
        self._all_lift = bool(self._lift.all())
        self._any_lift = bool(self._lift.any())
        # The clamp as one maximum: 0 where the tire lifts off, -inf (no clamp) where not.
        self._floor = np.where(self._lift, 0.0, -np.inf)
        self._x0 = (
            _column(params, 'initial_sprung_displacement_m'),
            np.zeros(self.n),
            _column(params, 'initial_unsprung_displacement_m'),
            np.zeros(self.n),
        )
        self._elements: BatchElements | None = None
        if self.linear:
            rows = affine_step_rows(
                self._ms,
                self._mu,
                -self._ks_neg,
                self._cs,
                self._kt,
                self._ct,
                self._w,
                self.h,
            )
            # Without lift-off no stage tire force is looked at: the map stops at the outputs.
            self._rows = rows if self._any_lift else np.ascontiguousarray(rows[: fr.STAGE - fr.ZS])
        else:
            self._elements = BatchElements([make_elements(p) for p in params])
        self.failed = np.zeros(self.n, dtype=bool)
        #: Steps in which some variant took the stage path for the lift-off clamp (linear plant).
        self.clamped_steps = 0

    @property
    def affine_form(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool] | None:
        """The linear plant's step as data, or None (nonlinear elements).

        (coefficients (K, PLANT_INPUTS, N), clamp floor (N,) in N, sprung mass (N,) in kg,
        whether the K = 10 rows hold the stage tire forces to test): what :meth:`step` applies,
        for a kernel that does its regular steps (:mod:`~suspension_ros.core.batch.compiled`).
        """
        if not self.linear:
            return None
        return self._rows, self._floor, self._ms, self._any_lift

    def _linear_forces(self, idx: np.ndarray | slice) -> Forces:
        """The scalar plant's linear ``_forces`` for the variants ``idx``."""
        ks_neg, cs = self._ks_neg[idx], self._cs[idx]
        kt, ct, w, floor = self._kt[idx], self._ct[idx], self._w[idx], self._floor[idx]

        def forces(
            x: State, zr: np.ndarray, vr: np.ndarray, fa: np.ndarray
        ) -> tuple[np.ndarray, np.ndarray]:
            zs, vs, zu, vu = x
            f_susp = ks_neg * (zs - zu) - cs * (vs - vu) + fa
            f_tire = w + kt * (zr - zu) + ct * (vr - vu)
            return f_susp, np.maximum(f_tire, floor)

        return forces

    def _element_forces(self) -> Forces:
        """The scalar plant's ``_forces_elements`` for every variant."""
        elements = self._elements
        assert elements is not None
        kt, ct, w, floor = self._kt, self._ct, self._w, self._floor

        def forces(
            x: State, zr: np.ndarray, vr: np.ndarray, fa: np.ndarray
        ) -> tuple[np.ndarray, np.ndarray]:
            zs, vs, zu, vu = x
            f_susp = elements.suspension_force_n(zs - zu, vs - vu, fa)
            f_tire = w + kt * (zr - zu) + ct * (vr - vu)
            return f_susp, np.maximum(f_tire, floor)

        return forces

    def _forces(self, idx: np.ndarray | slice) -> Forces:
        return self._linear_forces(idx) if self.linear else self._element_forces()

    def start(self, frame: Frame) -> None:
        """Write the initial state and its outputs (flat road, idle actuator) into ``frame``."""
        for row, values in zip((frame.zs, frame.vs, frame.zu, frame.vu), self._x0):
            row[:] = values
        zero = np.zeros(self.n)
        self._write_outputs(frame, slice(None), self._x0, zero, zero, zero)

    def _write_outputs(
        self,
        frame: Frame,
        idx: np.ndarray | slice,
        x: State,
        zr_end: np.ndarray,
        vr: np.ndarray,
        fa: np.ndarray,
    ) -> None:
        f_susp, f_tire = self._forces(idx)(x, zr_end, vr, fa)
        frame.f_susp[idx] = f_susp
        frame.f_tire[idx] = f_tire
        frame.accel[idx] = f_susp / self._ms[idx]

    def step(self, frame: Frame, nxt: Frame) -> None:
        """Integrate every variant over one step: frame k in, state and outputs of k + 1 out.

        Reads rows ZR .. VU of ``frame``; writes ZS .. VU, F_SUSP, F_TIRE and ACCEL of ``nxt``
        (and the STAGE rows, scratch).
        """
        if self._elements is not None:
            self._stage_step(frame, nxt, slice(None))
            self.failed |= self._elements.failed
            return
        if not self._any_lift:
            _einsum('ijn,jn->in', self._rows, frame.plant_inputs, out=nxt.state_outputs)
            np.divide(nxt.f_susp, self._ms, out=nxt.accel)
            return
        _einsum('ijn,jn->in', self._rows, frame.plant_inputs, out=nxt.plant_outputs)
        if self._all_lift:
            # NaN is skipped (fmin) and compares False in _clamp: a diverged variant does not
            # take the stage path, nor keep the others from taking it.
            if _fmin(nxt.stage, axis=None) < 0.0:
                self._clamp(frame, nxt)
            np.maximum(nxt.f_tire, 0.0, out=nxt.f_tire)
        else:
            if (_min(nxt.stage, axis=0) < self._floor).any():
                self._clamp(frame, nxt)
            np.maximum(nxt.f_tire, self._floor, out=nxt.f_tire)
        np.divide(nxt.f_susp, self._ms, out=nxt.accel)

    def _clamp(self, frame: Frame, nxt: Frame) -> None:
        """Redo the step stage by stage where a stage tire force is negative (lift-off on)."""
        idx = np.flatnonzero((nxt.stage < 0.0).any(axis=0) & self._lift)
        self.clamped_steps += 1
        self._stage_step(frame, nxt, idx)

    def _stage_step(self, frame: Frame, nxt: Frame, idx: np.ndarray | slice) -> None:
        """The scalar plant's RK4 step for the variants ``idx``, with its outputs."""
        zr, vr, fa = frame.zr[idx], frame.vr[idx], frame.fa[idx]
        x: State = (frame.zs[idx], frame.vs[idx], frame.zu[idx], frame.vu[idx])
        new = rk4_step(
            x,
            zr,
            vr,
            fa,
            self.h,
            self._forces(idx),
            self._ms[idx],
            self._mu[idx],
            self._w[idx],
        )
        for row, values in zip((nxt.zs, nxt.vs, nxt.zu, nxt.vu), new):
            row[idx] = values
        # outputs() holds the road as z_r + v_r * h at the end of the step.
        self._write_outputs(nxt, idx, new, zr + vr * self.h, vr, fa)
