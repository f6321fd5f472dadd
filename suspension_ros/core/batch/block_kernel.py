"""A block of batch steps written out on plain loops: law, ideal actuator, affine plant step.

For a group of linear quarter cars with the ideal actuator and a state-feedback law
(:mod:`~suspension_ros.core.batch.compiled` says which groups), :func:`run_block` does what
:func:`~suspension_ros.core.batch.loop.run_group` does per step with the numpy forms
(:class:`~suspension_ros.core.batch.controllers.BatchLinearLaw`, ``BatchClippedSkyhook``,
``BatchOnOffSkyhook``, :class:`~suspension_ros.core.batch.actuators.BatchIdealActuator`,
:class:`~suspension_ros.core.batch.plant.BatchQuarterCar`'s affine step), for many steps in
one call: per step one pass over the N variants, each variant's arithmetic that of the numpy
forms in their order (the affine map summed over the input rows in row order, as the
``einsum`` sums them), so that what it writes into the frames is theirs to round-off.

It is plain Python on numpy arrays (indexing only) so that numba can compile it; run
uncompiled it is far slower than the numpy forms and is not used so.

A step is done by the kernel unless some variant with ``tire_lift_off`` has a negative tire
force in one of the four RK4 stages (the plant's own test: its affine map is then not the
plant's step). At the first such step the kernel returns its index; the caller does that step
with the numpy forms (the stage path, counted in ``clamped_steps``) and calls the kernel again
from the next one. Non-finite values are not tested here: they go on through the arithmetic as
in the numpy forms (a NaN stage force compares False, as there) and the caller's tests at each
store flag the variant.
"""

from __future__ import annotations

import numpy as np

#: Law families of :func:`run_block` (``law``).
LINEAR, CLIPPED_SKYHOOK, ON_OFF_SKYHOOK = range(3)

# The frame rows (suspension_ros.core.batch.frame), as literals: numba compiles module globals
# as constants, and this module stays importable without the frame module's import chain.
_ZR, _VR, _ONE, _FA, _ZS, _VS, _ZU, _VU = range(8)
_F_SUSP, _F_TIRE, _STAGE, _ACCEL, _COMMAND, _DEMAND = 8, 9, 10, 14, 15, 16
_INPUTS = 8


def run_block(
    buffer: np.ndarray,
    start: int,
    stop: int,
    force_before: np.ndarray,
    law: int,
    law_rows: np.ndarray,
    law_gains: np.ndarray,
    actuator: np.ndarray,
    coefficients: np.ndarray,
    floor: np.ndarray,
    sprung_mass_kg: np.ndarray,
    check_stages: bool,
) -> int:
    """Steps ``start .. stop - 1`` of the frames in ``buffer``; the first one it did not do.

    Parameters
    ----------
    buffer : numpy.ndarray, shape (m + 1, ROWS, N)
        The loop's frames: frame j holds the road (rows ZR, VR) and the state and outputs at
        step j; step j writes COMMAND, DEMAND and FA of frame j and the plant's rows of
        frame j + 1 (``stop <= m``).
    start, stop : int
        The steps to do, frame indices.
    force_before : numpy.ndarray, shape (N,)
        The actuator's force before step ``start``, N (after it, the FA row of the previous
        frame is).
    law : int
        :data:`LINEAR`, :data:`CLIPPED_SKYHOOK` or :data:`ON_OFF_SKYHOOK`.
    law_rows : numpy.ndarray of int64, shape (R,)
        ``LINEAR``: the frame rows the law reads, in the order it sums them (may be empty:
        the command is 0).
    law_gains : numpy.ndarray, shape (R, N)
        ``LINEAR``: the gain of each row per variant; ``CLIPPED_SKYHOOK``: row 0 ``-c_sky``
        (N*s/m); ``ON_OFF_SKYHOOK``: rows 0 and 1 the high and low damping (N*s/m).
    actuator : numpy.ndarray, shape (5, N)
        The ideal actuator's per-step constants: -F_max, F_max (N), exp(-dt / tau) (0 without
        lag), -R_max dt, R_max dt (N).
    coefficients : numpy.ndarray, shape (K, PLANT_INPUTS, N)
        The affine step (:func:`~suspension_ros.core.batch.affine.affine_step_rows`): K = 10
        with the stage tire forces, 6 without (no variant with ``tire_lift_off``).
    floor : numpy.ndarray, shape (N,)
        The tire-force clamp: 0.0 where the tire lifts off, -inf where not (N).
    sprung_mass_kg : numpy.ndarray, shape (N,)
        The body mass, kg (the acceleration is F_susp / m_s).
    check_stages : bool
        Whether the stage rows are there and tested (K = 10).

    Returns
    -------
    int
        ``stop`` when every step was done, else the first step some variant needs the plant's
        stage path for (its frames then hold partial values the caller overwrites).
    """
    n = buffer.shape[2]
    k_rows = coefficients.shape[0]
    n_law = law_rows.shape[0]
    lo, hi, decay = actuator[0], actuator[1], actuator[2]
    lo_move, hi_move = actuator[3], actuator[4]
    # Each pass is one loop over the variants on whole rows (contiguous, no branch but
    # selects): what LLVM turns into vector instructions.
    for j in range(start, stop):
        x = buffer[j]
        y = buffer[j + 1]
        f_prev = force_before if j == start else buffer[j - 1, _FA]
        vs, vu = x[_VS], x[_VU]
        command, demand, fa = x[_COMMAND], x[_DEMAND], x[_FA]
        # The law (BatchLinearLaw, BatchClippedSkyhook, BatchOnOffSkyhook.command).
        if law == LINEAR:
            if n_law == 0:
                for i in range(n):
                    command[i] = 0.0
            else:
                g, row = law_gains[0], x[law_rows[0]]
                for i in range(n):
                    command[i] = g[i] * row[i]
                for r in range(1, n_law):
                    g, row = law_gains[r], x[law_rows[r]]
                    for i in range(n):
                        command[i] = command[i] + g[i] * row[i]
        elif law == CLIPPED_SKYHOOK:
            g = law_gains[0]
            for i in range(n):
                command[i] = g[i] * vs[i] if vs[i] * (vs[i] - vu[i]) > 0.0 else 0.0
        else:
            on, off = law_gains[0], law_gains[1]
            for i in range(n):
                v_rel = vs[i] - vu[i]
                damping = on[i] if vs[i] * v_rel > 0.0 else off[i]
                command[i] = -damping * v_rel
        # BatchIdealActuator.step: np.maximum / np.minimum pass NaN on, as these selects do.
        for i in range(n):
            u = command[i]
            target = lo[i] if u < lo[i] else u
            target = hi[i] if target > hi[i] else target
            demand[i] = target
            f = f_prev[i]
            move = (f - target) * decay[i]
            move = move + target
            move = move - f
            move = lo_move[i] if move < lo_move[i] else move
            move = hi_move[i] if move > hi_move[i] else move
            fa[i] = f + move
        # The affine step: each output row summed over the input rows in their order.
        x0, x1, x2, x3, x4, x5, x6, x7 = x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]
        for r in range(k_rows):
            c = coefficients[r]
            c0, c1, c2, c3, c4, c5, c6, c7 = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]
            out = y[_ZS + r]
            for i in range(n):
                out[i] = (
                    c0[i] * x0[i]
                    + c1[i] * x1[i]
                    + c2[i] * x2[i]
                    + c3[i] * x3[i]
                    + c4[i] * x4[i]
                    + c5[i] * x5[i]
                    + c6[i] * x6[i]
                    + c7[i] * x7[i]
                )
        f_susp, f_tire, accel = y[_F_SUSP], y[_F_TIRE], y[_ACCEL]
        if check_stages:
            s0, s1, s2, s3 = y[_STAGE], y[_STAGE + 1], y[_STAGE + 2], y[_STAGE + 3]
            needs_stage = 0
            for i in range(n):
                fl = floor[i]
                below = (s0[i] < fl) | (s1[i] < fl) | (s2[i] < fl) | (s3[i] < fl)
                needs_stage += 1 if below else 0
                f_tire[i] = fl if f_tire[i] < fl else f_tire[i]
            if needs_stage:
                return j
        for i in range(n):
            accel[i] = f_susp[i] / sprung_mass_kg[i]
    return stop
