"""The linear quarter car's RK4 step as one affine map per variant, and its outputs.

With linear spring and damper and the tire in contact, the plant is ``x' = A x + B u`` with the
inputs held over the step (force constant, road ``z_r + v_r tau``), and classical RK4 applied to
it is exactly a polynomial in ``h A``: the new state is an affine function of the state and the
held inputs, ``x_k+1 = Phi x_k + Gamma [F_a, z_r, v_r]`` (Phi shape (4, 4), Gamma (4, 3) per
variant). The forces the plant reports at t_k+1 (suspension force, tire force with the road
held from step k) and the tire force of each of the four RK4 stages (what the lift-off clamp
tests) are affine in the same quantities.

:func:`affine_step_rows` stacks all of them as one coefficient array over the rows of a frame,
``ZR .. VU`` (:mod:`suspension_ros.core.batch.frame`, the constant row ``ONE`` carrying the
static tire load), so that one ``einsum`` per step gives, for every variant, the next state, its
outputs and the stage tire forces. The coefficients are computed by running the RK4 step
(:func:`~suspension_ros.core.batch.rk4.rk4_step`, with the linear forces unclamped) on each unit
input: no separate derivation of the polynomial to keep in step with the plant's integrator.
They agree with the stage-by-stage step to round-off (a few units in the last place per step).

Only where no stage force is negative is the map the plant's step; where one is (the tire would
lift off within the step), the plant's step takes the stage path
(:class:`~suspension_ros.core.batch.plant.BatchQuarterCar`).
"""

from __future__ import annotations

import numpy as np

from suspension_ros.core.batch import frame as fr
from suspension_ros.core.batch.rk4 import State, rk4_step

#: Rows of :func:`affine_step_rows`: state (4), F_SUSP, F_TIRE, the four stage tire forces, in
#: the order of the frame rows ZS .. STAGE_END - 1.
AFFINE_ROWS = fr.STAGE_END - fr.ZS


def affine_step_rows(
    sprung_mass_kg: np.ndarray,
    unsprung_mass_kg: np.ndarray,
    spring_stiffness_n_per_m: np.ndarray,
    damping_n_s_per_m: np.ndarray,
    tire_stiffness_n_per_m: np.ndarray,
    tire_damping_n_s_per_m: np.ndarray,
    static_tire_load_n: np.ndarray,
    h: float,
) -> np.ndarray:
    """Coefficients of one step, shape (AFFINE_ROWS, PLANT_INPUTS, N), C-contiguous.

    Row r, column j, variant n: the coefficient of frame row j (``ZR .. VU`` of step k) in
    frame row ``ZS + r`` of step k + 1 for variant n. Parameters are arrays of shape (N,) in SI
    units (kg, N/m, N*s/m, N); ``h`` is the step, s.
    """
    n = np.asarray(sprung_mass_kg).shape[0]
    rows = np.empty((AFFINE_ROWS, fr.PLANT_INPUTS, n))
    ks_neg = -np.asarray(spring_stiffness_n_per_m, dtype=float)
    cs = np.asarray(damping_n_s_per_m, dtype=float)
    kt = np.asarray(tire_stiffness_n_per_m, dtype=float)
    ct = np.asarray(tire_damping_n_s_per_m, dtype=float)
    w = np.asarray(static_tire_load_n, dtype=float)
    for j in range(fr.PLANT_INPUTS):
        unit = np.zeros((fr.PLANT_INPUTS, n))
        unit[j] = 1.0
        zr, vr, one, fa = unit[fr.ZR], unit[fr.VR], unit[fr.ONE], unit[fr.FA]
        x: State = (unit[fr.ZS], unit[fr.VS], unit[fr.ZU], unit[fr.VU])
        stages: list[np.ndarray] = []

        def forces(
            s: State, road: np.ndarray, rate: np.ndarray, force: np.ndarray
        ) -> tuple[np.ndarray, np.ndarray]:
            # Linear in every input, the static load entering through the constant row: the
            # plant's forces without the clamp. Each call is one RK4 stage.
            zs, vs, zu, vu = s
            f_susp = ks_neg * (zs - zu) - cs * (vs - vu) + force
            f_tire = w * one + kt * (road - zu) + ct * (rate - vu)
            stages.append(f_tire)
            return f_susp, f_tire

        new = rk4_step(x, zr, vr, fa, h, forces, sprung_mass_kg, unsprung_mass_kg, w * one)
        zs, vs, zu, vu = new
        rows[0:4, j] = new
        rows[fr.F_SUSP - fr.ZS, j] = ks_neg * (zs - zu) - cs * (vs - vu) + fa
        rows[fr.F_TIRE - fr.ZS, j] = w * one + kt * (zr + vr * h - zu) + ct * (vr - vu)
        rows[fr.STAGE - fr.ZS : fr.STAGE_END - fr.ZS, j] = stages
    return np.ascontiguousarray(rows)
