"""The quarter car's RK4 step vectorised over variants, in the scalar plant's arithmetic.

:meth:`suspension_ros.core.plant.quarter_car.QuarterCar.step` on arrays of shape (m,), one value
per variant: the same four stages, the same first-order hold of the road inside the step, the
same force laws (given as ``forces``, so that the linear suspension and the element sum share
it), and the expressions evaluated in the scalar code's order, so that each variant's new state
is the scalar plant's to the last bit wherever the force laws are (the tire lift-off clamp
included: the forces apply it per stage).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

#: ``(z_s, v_s, z_u, v_u)``, m and m/s, each of shape (m,).
State = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
#: ``forces(state, z_r, v_r, f_a) -> (F_susp, F_t)``, N: suspension force on the body and the
#: total tire force (clamped at 0 where the tire lifts off), each (m,).
Forces = Callable[[State, np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def derivative(
    x: State,
    zr: np.ndarray,
    vr: np.ndarray,
    fa: np.ndarray,
    forces: Forces,
    sprung_mass_kg: np.ndarray,
    unsprung_mass_kg: np.ndarray,
    static_tire_load_n: np.ndarray,
) -> State:
    """Time derivative of the state (the scalar ``QuarterCar._derivative``), each (m,)."""
    f_susp, f_tire = forces(x, zr, vr, fa)
    return (
        x[1],
        f_susp / sprung_mass_kg,
        x[3],
        (f_tire - f_susp - static_tire_load_n) / unsprung_mass_kg,
    )


def rk4_step(
    x: State,
    zr: np.ndarray,
    vr: np.ndarray,
    fa: np.ndarray,
    h: float,
    forces: Forces,
    sprung_mass_kg: np.ndarray,
    unsprung_mass_kg: np.ndarray,
    static_tire_load_n: np.ndarray,
) -> State:
    """The state after one step of ``h`` s with road ``zr`` (m), ``vr`` (m/s), force ``fa`` (N).

    Parameters are arrays of shape (m,) (or scalars that broadcast); the road is held as
    ``z_r + v_r tau`` over the step and the force constant, as the scalar plant holds them.
    """

    def f(state: State, road: np.ndarray) -> State:
        return derivative(
            state,
            road,
            vr,
            fa,
            forces,
            sprung_mass_kg,
            unsprung_mass_kg,
            static_tire_load_n,
        )

    half = 0.5 * h
    k1 = f(x, zr)
    zr_mid = zr + half * vr
    k2 = f(_axpy(x, half, k1), zr_mid)
    k3 = f(_axpy(x, half, k2), zr_mid)
    k4 = f(_axpy(x, h, k3), zr + h * vr)
    sixth = h / 6.0
    return (
        x[0] + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        x[1] + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        x[2] + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        x[3] + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
    )


def _axpy(x: State, a: float, k: State) -> State:
    """``x + a k`` per component (``xi + 0.5 * h * ki`` in the scalar code: ``a`` first)."""
    return (x[0] + a * k[0], x[1] + a * k[1], x[2] + a * k[2], x[3] + a * k[3])
