"""The fast loop's regular steps written out on plain floats: law, actuator and affine step.

:func:`~suspension_ros.core.offline.fast_loop.run_fast` calls the models' float-level methods per
step (``state_feedback``, :meth:`IdealActuator.advance
<suspension_ros.core.actuators.ideal.IdealActuator.advance>`, :attr:`AffineRk4Step.advance
<suspension_ros.core.plant.affine_rk4.AffineRk4Step.advance>`): three Python calls, a tuple built
and unpacked per step. The kernels here do a *regular* step without any call, in the same float
operations in the same order, on the models' own constants (:func:`law_family`,
:meth:`IdealActuator.step_constants
<suspension_ros.core.actuators.ideal.IdealActuator.step_constants>`,
:attr:`AffineRk4Step.constants <suspension_ros.core.plant.affine_rk4.AffineRk4Step.constants>`).

A step is regular when the demand is finite, the plant's inputs sum to a finite number, the
lift-off test passes (the affine map is exact) and the new state sums to a finite number. At the
first step that is not, a kernel stops and returns its index with the state before it; the
caller takes that step through the models' methods (the stage-by-stage RK4 where the tire may lift
off, the models' errors where a value is not finite) and calls the kernel again from the next
one. So a kernel never decides anything the models would decide differently: the models' methods
do every step a kernel does not.

Two kernels:

- :func:`run_steps`: any law of :func:`law_family` with the ideal actuator, one loop with the law
  and the actuator written out (the law chosen by a small integer per step);
- :func:`run_passive_steps`: the passive law from an idle actuator (force exactly +0.0, which a
  demand of 0.0 keeps: :attr:`IdealActuator.idle
  <suspension_ros.core.actuators.ideal.IdealActuator.idle>`), so ``F_a`` is +0.0 at every step.
  Folded: ``a5 * F_a`` is the constant ``a5 * 0.0`` (computed once, the same float), the input
  check ``isfinite(z_r + v_r + 0.0)`` is ``isfinite(z_r + v_r)`` (adding 0.0 keeps a sum finite
  or not), and the lift-off bound drops ``+ n_F * |0.0|``: that term is +0.0 and the bound
  (+0.0 or positive terms, margin >= 0) is never -0.0, the one float that adding +0.0 changes.

They run on Python lists or numpy arrays alike (indexing only), so a compiled copy of the same
source can run them (:mod:`suspension_ros.core.offline.compiled`). In Python the passive one
runs mostly untested, its tests done afterwards on whole chunks
(:mod:`suspension_ros.core.offline.speculative`).
"""

from __future__ import annotations

from collections.abc import Callable, MutableSequence, Sequence
from math import isfinite
from typing import Any

from suspension_ros.core.controllers.groundhook import GroundhookController
from suspension_ros.core.controllers.hybrid import HybridController
from suspension_ros.core.controllers.lqr import LqrController
from suspension_ros.core.controllers.passive import PassiveController
from suspension_ros.core.controllers.semi_active import (
    ClippedSkyhookController,
    OnOffSkyhookController,
)
from suspension_ros.core.controllers.skyhook import SkyhookController

#: The law families a kernel writes out (``law`` of :func:`run_steps`).
PASSIVE, SKYHOOK, GROUNDHOOK, HYBRID, CLIPPED_SKYHOOK, ON_OFF_SKYHOOK, LQR = range(7)

Gains = tuple[float, float, float, float]
#: What :func:`run_steps` returns: (step reached, z_s m, v_s m/s, z_u m, v_u m/s, force N).
Reached = tuple[int, float, float, float, float, float]

#: Per class: its family and its gains, as its ``state_feedback`` uses them (unused ones 0.0).
_FAMILIES: dict[type, tuple[int, Callable[[Any], Gains]]] = {
    PassiveController: (PASSIVE, lambda c: (0.0, 0.0, 0.0, 0.0)),
    SkyhookController: (SKYHOOK, lambda c: (c.gain_n_s_per_m, 0.0, 0.0, 0.0)),
    GroundhookController: (GROUNDHOOK, lambda c: (c.gain_n_s_per_m, 0.0, 0.0, 0.0)),
    HybridController: (HYBRID, lambda c: (c.ground_n_s_per_m, c.sky_n_s_per_m, 0.0, 0.0)),
    ClippedSkyhookController: (CLIPPED_SKYHOOK, lambda c: (c.gain_n_s_per_m, 0.0, 0.0, 0.0)),
    OnOffSkyhookController: (
        ON_OFF_SKYHOOK,
        lambda c: (c.on_n_s_per_m, c.off_n_s_per_m, 0.0, 0.0),
    ),
    LqrController: (LQR, lambda c: c.gain),
}
#: Each class's ``state_feedback`` as written: a class whose method was replaced (a test's
#: monkeypatch, a subclass) is not the law the kernel writes out.
_WRITTEN_OUT = {cls: cls.__dict__['state_feedback'] for cls in _FAMILIES}


def law_family(controller: Any) -> tuple[int, Gains] | None:
    """(family, gains) of a law the kernels write out, or None: call its ``state_feedback``.

    Exactly the classes of :data:`_FAMILIES` with their own ``state_feedback`` (not replaced on
    the class or the instance).
    """
    cls = type(controller)
    found = _FAMILIES.get(cls)
    if (
        found is None
        or cls.__dict__.get('state_feedback') is not _WRITTEN_OUT[cls]
        or 'state_feedback' in vars(controller)
    ):
        return None
    family, gains = found
    return family, tuple(float(g) for g in gains(controller))  # type: ignore[return-value]


def run_steps(
    k: int,
    n: int,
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
    lift_off: bool,
) -> Reached:
    """Regular steps ``k .. n-1`` of a law of :func:`law_family` and the ideal actuator.

    ``zs .. vu``: the plant state at step k (m, m/s); ``f``: the actuator's force before it, N.
    ``zr_in``, ``vr_in``: road height m and rate m/s per step. Per step j the state at t_j goes
    to ``zs_out[j] .. vu_out[j]``, the demand, force and saturated demand (N) to ``cmd_out[j]``,
    ``fa_out[j]``, ``dem_out[j]``. ``law``, ``gains``: :func:`law_family`; ``actuator``:
    :meth:`IdealActuator.step_constants`; ``plant``: :attr:`AffineRk4Step.constants` and
    ``lift_off`` its :attr:`~AffineRk4Step.lift_off`.

    Returns (j, state at j, force before j): j = n when every step was regular, else the first
    one that was not (module docstring; what was written for row j is not the step's).
    """
    g0, g1, g2, g3 = gains
    f_max, lag, decay, m = actuator
    (a0, a1, a2, a3, a4, a5, b1, b2, b3, b4, b5, c0, c1, c2, c3, c4, c5, e1, e2, e3, e4, e5) = (
        plant[:22]
    )
    n_d, n_dv, n_e, n_ev, n_fa, w, kt, ct, margin = plant[22:]
    for j in range(k, n):
        zr = zr_in[j]
        vr = vr_in[j]
        # The law's state_feedback, as its class writes it.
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
        # IdealActuator.advance.
        if not isfinite(cmd):
            return j, zs, vs, zu, vu, f
        target = -f_max if -f_max > cmd else cmd
        target = f_max if f_max < target else target
        lagged = target + (f - target) * decay if lag else target
        move = lagged - f
        move = -m if -m > move else move
        move = m if m < move else move
        fa = f + move
        # AffineRk4Step.advance, its affine branch.
        if not isfinite(zr + vr + fa):
            return j, zs, vs, zu, vu, f
        d = zs - zu
        dv = vs - vu
        e = zr - zu
        ev = vr - vu
        if lift_off and (
            w + kt * e + ct * ev
            < margin
            + n_d * abs(d)
            + n_dv * abs(dv)
            + n_e * abs(e)
            + n_ev * abs(ev)
            + n_fa * abs(fa)
        ):
            return j, zs, vs, zu, vu, f
        zs_out[j] = zs
        vs_out[j] = vs
        zu_out[j] = zu
        vu_out[j] = vu
        # In place: each row reads the differences and v_u, which the earlier rows keep.
        zs = zs + (a0 * vu + a1 * d + a2 * dv + a3 * e + a4 * ev + a5 * fa)
        vs = vs + (b1 * d + b2 * dv + b3 * e + b4 * ev + b5 * fa)
        zu = zu + (c0 * vu + c1 * d + c2 * dv + c3 * e + c4 * ev + c5 * fa)
        vu = vu + (e1 * d + e2 * dv + e3 * e + e4 * ev + e5 * fa)
        if not isfinite(zs + vs + zu + vu):
            return j, zs_out[j], vs_out[j], zu_out[j], vu_out[j], f
        cmd_out[j] = cmd
        fa_out[j] = fa
        dem_out[j] = target
        f = fa
    return n, zs, vs, zu, vu, f


def run_passive_steps(
    k: int,
    n: int,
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
    lift_off: bool,
) -> Reached:
    """:func:`run_steps` of the passive law from an idle actuator: ``F_a`` +0.0 throughout.

    The arguments as there, without the law, the actuator and their rows (which stay 0); the
    folds of the module docstring. Returns (j, state at j, 0.0).
    """
    (a0, a1, a2, a3, a4, a5, b1, b2, b3, b4, b5, c0, c1, c2, c3, c4, c5, e1, e2, e3, e4, e5) = (
        plant[:22]
    )
    n_d, n_dv, n_e, n_ev, _, w, kt, ct, margin = plant[22:]
    # a5 * F_a etc. with F_a = +0.0: the products the step makes, computed once.
    za, zb, zc, ze = a5 * 0.0, b5 * 0.0, c5 * 0.0, e5 * 0.0
    for j in range(k, n):
        zr = zr_in[j]
        vr = vr_in[j]
        if not isfinite(zr + vr):
            return j, zs, vs, zu, vu, 0.0
        d = zs - zu
        dv = vs - vu
        e = zr - zu
        ev = vr - vu
        if lift_off and (
            w + kt * e + ct * ev
            < margin + n_d * abs(d) + n_dv * abs(dv) + n_e * abs(e) + n_ev * abs(ev)
        ):
            return j, zs, vs, zu, vu, 0.0
        zs_out[j] = zs
        vs_out[j] = vs
        zu_out[j] = zu
        vu_out[j] = vu
        zs = zs + (a0 * vu + a1 * d + a2 * dv + a3 * e + a4 * ev + za)
        vs = vs + (b1 * d + b2 * dv + b3 * e + b4 * ev + zb)
        zu = zu + (c0 * vu + c1 * d + c2 * dv + c3 * e + c4 * ev + zc)
        vu = vu + (e1 * d + e2 * dv + e3 * e + e4 * ev + ze)
        if not isfinite(zs + vs + zu + vu):
            return j, zs_out[j], vs_out[j], zu_out[j], vu_out[j], 0.0
    return n, zs, vs, zu, vu, 0.0
