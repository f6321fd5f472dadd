"""The kernels in Python without their per-step tests, the tests done afterwards on arrays.

:func:`~suspension_ros.core.offline.kernel.run_passive_steps` tests every step before it keeps it
(a finite input sum, the lift-off test, a finite new state sum; :func:`~suspension_ros.core
.offline.kernel.run_steps` also a finite demand): about a third of its Python bytecodes. The
tests decide nothing about the floats of a regular step, only whether a step is regular, and each
depends on values at the step and after it, which the rows record. So here the steps of a chunk
are taken untested (:func:`run_passive_untested`, :func:`run_steps_untested`: the kernels'
regular path, the same operations in the same order), then the tests are evaluated for the whole
chunk at once with numpy (:func:`first_irregular`, :func:`first_irregular_steps`), elementwise in
the kernels' operations and order (numpy's float64 ``+``, ``*``, ``-``, ``abs`` and ``<`` are the
IEEE operations Python's are): the rows before the first irregular step are the kernel's rows,
and from that step on the chunk is taken again by the tested kernel and the models' methods.

After an irregular step (the tire near lift-off comes in runs of steps) :data:`TESTED_AFTER`
steps go through the tested kernel before the next untested chunk, so a run that lifts off often
does not redo whole chunks. Compiled kernels test per step at no cost and do not use this.
"""

from __future__ import annotations

from collections.abc import Callable, MutableSequence, Sequence
from typing import Any

import numpy as np

from suspension_ros.core.offline.kernel import (
    CLIPPED_SKYHOOK,
    GROUNDHOOK,
    HYBRID,
    ON_OFF_SKYHOOK,
    PASSIVE,
    SKYHOOK,
    Gains,
    run_passive_steps,
    run_steps,
)

#: Steps per untested chunk (the arrays' tests cost ~15 numpy calls per chunk).
CHUNK = 1024
#: Steps taken by the tested kernel after an irregular one, before untested chunks again.
TESTED_AFTER = 256

State = tuple[float, float, float, float]


def run_passive_untested(
    k: int,
    stop: int,
    zs: float,
    vs: float,
    zu: float,
    vu: float,
    zr_in: Sequence[float],
    vr_in: Sequence[float],
    zs_out: MutableSequence[float],
    vs_out: MutableSequence[float],
    zu_out: MutableSequence[float],
    vu_out: MutableSequence[float],
    plant: tuple[float, ...],
) -> State:
    """Steps ``k .. stop-1`` of ``run_passive_steps``' regular branch, untested; the last state.

    The arguments as there (no ``lift_off``: no test). Rows of steps from an irregular one on are
    meaningless; :func:`first_irregular` finds it.
    """
    (a0, a1, a2, a3, a4, a5, b1, b2, b3, b4, b5, c0, c1, c2, c3, c4, c5, e1, e2, e3, e4, e5) = (
        plant[:22]
    )
    za, zb, zc, ze = a5 * 0.0, b5 * 0.0, c5 * 0.0, e5 * 0.0
    for j in range(k, stop):
        zs_out[j] = zs
        vs_out[j] = vs
        zu_out[j] = zu
        vu_out[j] = vu
        d = zs - zu
        dv = vs - vu
        e = zr_in[j] - zu
        ev = vr_in[j] - vu
        zs = zs + (a0 * vu + a1 * d + a2 * dv + a3 * e + a4 * ev + za)
        vs = vs + (b1 * d + b2 * dv + b3 * e + b4 * ev + zb)
        zu = zu + (c0 * vu + c1 * d + c2 * dv + c3 * e + c4 * ev + zc)
        vu = vu + (e1 * d + e2 * dv + e3 * e + e4 * ev + ze)
    return zs, vs, zu, vu


def first_irregular(
    k: int,
    stop: int,
    rows: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    last: State,
    zr: np.ndarray,
    vr: np.ndarray,
    plant: tuple[float, ...],
    lift_off: bool,
) -> int:
    """The first step of ``k .. stop-1`` that ``run_passive_steps`` would not take, else ``stop``.

    ``rows``: the state rows (z_s, v_s, z_u, v_u) as arrays over the run, filled for the chunk;
    ``last``: the state after step ``stop - 1``; ``zr``, ``vr``: the road arrays. The kernel's
    three tests in its operations and order.
    """
    return _first_failing(k, stop, rows, None, last, zr, vr, plant, lift_off)


def run_passive(
    steps: int,
    state: State,
    zr_in: list[float],
    vr_in: list[float],
    rows: tuple[Any, Any, Any, Any],
    views: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    road: tuple[np.ndarray, np.ndarray],
    plant: tuple[float, ...],
    lift_off: bool,
    step: Callable[[int, State], State],
) -> State:
    """Steps 0 .. steps-1 of the passive law from an idle actuator; the state after them.

    ``rows``: the four state rows (Python-writable, e.g. ``array.array``) and ``views`` the same
    memory as numpy arrays; ``road``: ``zr_in``, ``vr_in`` as arrays. ``step(k, state)`` takes an
    irregular step k through the plant's own step (records its row, may raise) and returns the
    next state.
    """
    zs_out, vs_out, zu_out, vu_out = rows
    k = 0
    while k < steps:
        stop = min(k + CHUNK, steps)
        last = run_passive_untested(k, stop, *state, zr_in, vr_in, *rows, plant)
        j = first_irregular(k, stop, views, last, road[0], road[1], plant, lift_off)
        if j == stop:
            state, k = last, stop
            continue
        state = (zs_out[j], vs_out[j], zu_out[j], vu_out[j])
        k = j
        tested_stop = min(j + TESTED_AFTER, steps)
        while k < tested_stop:
            k, zs, vs, zu, vu, _ = run_passive_steps(
                k, tested_stop, *state, zr_in, vr_in, *rows, plant, lift_off
            )
            state = (zs, vs, zu, vu)
            if k < tested_stop:
                state = step(k, state)
                k += 1
    return state


def run_steps_untested(
    k: int,
    stop: int,
    zs: float,
    vs: float,
    zu: float,
    vu: float,
    f: float,
    zr_in: Sequence[float],
    vr_in: Sequence[float],
    zs_out: MutableSequence[float],
    vs_out: MutableSequence[float],
    zu_out: MutableSequence[float],
    vu_out: MutableSequence[float],
    cmd_out: MutableSequence[float],
    fa_out: MutableSequence[float],
    dem_out: MutableSequence[float],
    law: int,
    gains: Gains,
    actuator: tuple[float, bool, float, float],
    plant: tuple[float, ...],
) -> tuple[float, float, float, float, float]:
    """Steps ``k .. stop-1`` of ``run_steps``' regular path, untested; the last state and force.

    The arguments as there (no ``lift_off``). Every row is written, the demand, force and
    saturated demand too; rows from an irregular step on are meaningless
    (:func:`first_irregular_steps` finds it).
    """
    g0, g1, g2, g3 = gains
    f_max, lag, decay, m = actuator
    (a0, a1, a2, a3, a4, a5, b1, b2, b3, b4, b5, c0, c1, c2, c3, c4, c5, e1, e2, e3, e4, e5) = (
        plant[:22]
    )
    for j in range(k, stop):
        zr = zr_in[j]
        if law == PASSIVE:
            cmd = 0.0
        elif law == SKYHOOK:
            cmd = -g0 * vs
        elif law == GROUNDHOOK:
            cmd = g0 * vu
        elif law == HYBRID:
            cmd = g0 * vu - g1 * vs
        elif law == CLIPPED_SKYHOOK:
            cmd = -g0 * vs if vs * (vs - vu) > 0.0 else 0.0
        elif law == ON_OFF_SKYHOOK:
            v_rel = vs - vu
            cmd = -(g0 if vs * v_rel > 0.0 else g1) * v_rel
        else:
            cmd = -(g0 * (zs - zu) + g1 * vs + g2 * (zu - zr) + g3 * vu)
        target = -f_max if -f_max > cmd else cmd
        target = f_max if f_max < target else target
        lagged = target + (f - target) * decay if lag else target
        move = lagged - f
        move = -m if -m > move else move
        move = m if m < move else move
        f = f + move
        zs_out[j] = zs
        vs_out[j] = vs
        zu_out[j] = zu
        vu_out[j] = vu
        cmd_out[j] = cmd
        fa_out[j] = f
        dem_out[j] = target
        d = zs - zu
        dv = vs - vu
        e = zr - zu
        ev = vr_in[j] - vu
        zs = zs + (a0 * vu + a1 * d + a2 * dv + a3 * e + a4 * ev + a5 * f)
        vs = vs + (b1 * d + b2 * dv + b3 * e + b4 * ev + b5 * f)
        zu = zu + (c0 * vu + c1 * d + c2 * dv + c3 * e + c4 * ev + c5 * f)
        vu = vu + (e1 * d + e2 * dv + e3 * e + e4 * ev + e5 * f)
    return zs, vs, zu, vu, f


def first_irregular_steps(
    k: int,
    stop: int,
    rows: Sequence[np.ndarray],
    last: State,
    zr: np.ndarray,
    vr: np.ndarray,
    plant: tuple[float, ...],
    lift_off: bool,
) -> int:
    """:func:`first_irregular` for ``run_steps``: its four tests, the demand's too.

    ``rows``: the seven rows (state, demand, force, saturated demand) as arrays over the run.
    """
    return _first_failing(k, stop, rows[:4], rows[4:6], last, zr, vr, plant, lift_off)


def _first_failing(
    k: int,
    stop: int,
    state_rows: Sequence[np.ndarray],
    law_rows: Sequence[np.ndarray] | None,
    last: State,
    zr: np.ndarray,
    vr: np.ndarray,
    plant: tuple[float, ...],
    lift_off: bool,
) -> int:
    """The tests of :func:`first_irregular` (``law_rows`` None) or :func:`first_irregular_steps`.

    ``law_rows``: the demand and force rows; with them the demand's finiteness, the force in the
    input sum and its term of the lift-off bound, as ``run_steps`` has them.
    """
    zs, vs, zu, vu = (r[k:stop] for r in state_rows)
    z_r, v_r = zr[k:stop], vr[k:stop]
    n_d, n_dv, n_e, n_ev, n_fa, w, kt, ct, margin = plant[22:]
    # Rows after an irregular step may hold inf and NaN: no warnings, they are not used.
    with np.errstate(all='ignore'):
        if law_rows is None:
            bad = ~np.isfinite(z_r + v_r)
        else:
            cmd, fa = (r[k:stop] for r in law_rows)
            bad = ~np.isfinite(cmd)
            bad |= ~np.isfinite(z_r + v_r + fa)
        if lift_off:
            d = zs - zu
            dv = vs - vu
            e = z_r - zu
            ev = v_r - vu
            bound = (
                margin + n_d * np.abs(d) + n_dv * np.abs(dv) + n_e * np.abs(e) + n_ev * np.abs(ev)
            )
            if law_rows is not None:
                bound = bound + n_fa * np.abs(fa)
            bad |= w + kt * e + ct * ev < bound
        # The new state of step j is row j + 1, and ``last`` for the chunk's last step.
        sums = np.empty(stop - k)
        sums[:-1] = (zs + vs + zu + vu)[1:]
        sums[-1] = last[0] + last[1] + last[2] + last[3]
        bad |= ~np.isfinite(sums)
    found = np.flatnonzero(bad)
    return k + int(found[0]) if found.size else stop


def run_law(
    steps: int,
    state: State,
    f: float,
    zr_in: list[float],
    vr_in: list[float],
    rows: Sequence[Any],
    views: Sequence[np.ndarray],
    road: tuple[np.ndarray, np.ndarray],
    law: int,
    gains: Gains,
    actuator: tuple[float, bool, float, float],
    plant: tuple[float, ...],
    lift_off: bool,
    step: Callable[[int, State, float], tuple[State, float]],
) -> tuple[State, float]:
    """:func:`run_passive` for a law of ``law_family`` and the ideal actuator.

    ``f``: the actuator's force before step 0, N; ``rows``, ``views``: the seven rows; ``law``,
    ``gains``, ``actuator`` as for ``run_steps``. ``step(k, state, f)`` takes an irregular step
    k through the models' methods (records its rows, may raise) and returns the next state and
    force. Returns the state and force after the last step.
    """
    k = 0
    while k < steps:
        stop = min(k + CHUNK, steps)
        *last, f_last = run_steps_untested(
            k, stop, *state, f, zr_in, vr_in, *rows, law, gains, actuator, plant
        )
        j = first_irregular_steps(k, stop, views, tuple(last), *road, plant, lift_off)  # type: ignore[arg-type]
        if j == stop:
            state, f, k = tuple(last), f_last, stop  # type: ignore[assignment]
            continue
        state = (rows[0][j], rows[1][j], rows[2][j], rows[3][j])
        # The force before step j: what step j - 1 left (the rows before j are regular).
        f = rows[5][j - 1] if j > k else f
        k = j
        tested_stop = min(j + TESTED_AFTER, steps)
        while k < tested_stop:
            k, zs, vs, zu, vu, f = run_steps(
                k, tested_stop, *state, f, zr_in, vr_in, *rows, law, gains, actuator, plant,
                lift_off,
            )  # fmt: skip
            state = (zs, vs, zu, vu)
            if k < tested_stop:
                state, f = step(k, state, f)
                k += 1
    return state, f
