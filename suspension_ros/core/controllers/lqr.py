"""Continuous LQR on the linear quarter car, full state feedback.

Gains from scipy's Riccati solver.

Design model (tire always in contact, linear spring and damper, road rate as the disturbance)::

    x = [z_s - z_u, v_s, z_u - z_r, v_u]     (suspension travel m, body velocity m/s,
                                              tire deflection m, wheel velocity m/s)
    x' = A x + B u + L v_r                   (u = F_a, N; v_r road rate, m/s)

    A = [[ 0,       1,      0,      -1          ],     B = [ 0,       L = [ 0,
         [-k_s/m_s, -c_s/m_s, 0,     c_s/m_s     ],          1/m_s,        0,
         [ 0,       0,      0,       1          ],          0,           -1,
         [ k_s/m_u,  c_s/m_u, -k_t/m_u, -(c_s+c_t)/m_u]]    -1/m_u ]      c_t/m_u ]

Why this state and not the plant's ``[z_s, v_s, z_u, v_u]``: the cost below is then a function of
relative displacements only, so a road step or a slope (a new static equilibrium with
``z_s = z_u = z_r``) is ``x = 0`` again; regulating the absolute ``z_s`` to 0 would hold the body
down after a step at the price of suspension travel and actuator force for ever. It is Hrovat's
standard quarter-car LQ formulation. All four states come from ``plant/state`` (z_s, v_s, z_u,
v_u) and ``road/profile`` (z_r), which every controller receives (:class:`ControllerInput`).

Cost, with the body acceleration ``a_s = C_a x + D_a u`` (``C_a`` the second row of A,
``D_a = 1/m_s``), i.e. ``y = C x + D u`` for ``y = [a_s, z_s - z_u, z_u - z_r]``::

    J = integral( q_a a_s^2 + q_t (z_s - z_u)^2 + q_d (z_u - z_r)^2 + r u^2 ) dt
      = integral( x'Qx + 2 x'N u + u'R u ) dt,   W = diag(q_a, q_t, q_d),
        Q = C' W C,   N = C' W D,   R = D' W D + r.

The acceleration term depends on ``u``, hence the cross term ``N``: ``X`` solves the Riccati
equation with it, ``A'X + XA - (XB + N) R^-1 (B'X + N') + Q = 0`` (``solve_continuous_are(...,
s=N)``), and ``K = R^-1 (B'X + N')``; the control is ``u = -K x``. The design model's parameters
are the controller's own (``model_*``): the controller node does not see the plant's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from suspension_ros.core.controllers.base import StateFeedbackLaw
from suspension_ros.core.errors import ParameterError


@dataclass(frozen=True)
class QuarterCarModel:
    """Linear design model of the LQR (SI): masses kg, stiffnesses N/m, dampings N*s/m."""

    sprung_mass_kg: float
    unsprung_mass_kg: float
    spring_stiffness_n_per_m: float
    damping_n_s_per_m: float
    tire_stiffness_n_per_m: float
    tire_damping_n_s_per_m: float = 0.0

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``A`` (4, 4), ``B`` (4, 1) and ``L`` (4, 1) of the module docstring."""
        ms, mu = self.sprung_mass_kg, self.unsprung_mass_kg
        ks, cs = self.spring_stiffness_n_per_m, self.damping_n_s_per_m
        kt, ct = self.tire_stiffness_n_per_m, self.tire_damping_n_s_per_m
        a = np.array(
            [
                [0.0, 1.0, 0.0, -1.0],
                [-ks / ms, -cs / ms, 0.0, cs / ms],
                [0.0, 0.0, 0.0, 1.0],
                [ks / mu, cs / mu, -kt / mu, -(cs + ct) / mu],
            ]
        )
        b = np.array([[0.0], [1.0 / ms], [0.0], [-1.0 / mu]])
        disturbance = np.array([[0.0], [0.0], [-1.0], [ct / mu]])
        return a, b, disturbance


@dataclass(frozen=True)
class LqrWeights:
    """Cost weights: body acceleration (s^4/m^2), travel and tire deflection (1/m^2).

    Force (1/N^2).
    """

    body_acceleration: float
    suspension_travel: float
    tire_deflection: float
    force: float


@dataclass(frozen=True)
class LqrDesign:
    """Everything of one design: model, cost, Riccati solution and gain.

    Model ``A`` (4, 4), ``B`` (4, 1); cost ``Q`` (4, 4), ``N`` (4, 1), ``R`` (1, 1); Riccati
    solution ``X`` (4, 4); gain ``K`` (1, 4) in N/m, N*s/m, N/m, N*s/m.
    """

    a: np.ndarray
    b: np.ndarray
    q: np.ndarray
    n: np.ndarray
    r: np.ndarray
    x: np.ndarray
    k: np.ndarray


def design_lqr(model: QuarterCarModel, weights: LqrWeights) -> LqrDesign:
    """Solve the LQ problem of the module docstring.

    Raises
    ------
    ParameterError
        ``R = q_a / m_s^2 + r`` is not positive (both weights 0), or the Riccati equation has no
        stabilising solution for these weights.
    """
    a, b, _ = model.matrices()
    c = np.vstack([a[1], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
    d = np.array([[b[1, 0]], [0.0], [0.0]])
    w = np.diag([weights.body_acceleration, weights.suspension_travel, weights.tire_deflection])
    q = c.T @ w @ c
    n = c.T @ w @ d
    r = d.T @ w @ d + weights.force
    if not r[0, 0] > 0.0:
        raise ParameterError(
            'controller: lqr_force_weight = 0 and lqr_body_acceleration_weight = 0: the force is '
            'free; '
            'set lqr_force_weight > 0 (1/N^2)'
        )
    try:
        # Imported here: scipy.linalg costs ~0.1 s at start-up,
        # which every controller node would pay.
        from scipy.linalg import solve_continuous_are

        x = solve_continuous_are(a, b, q, r, s=n)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ParameterError(
            f'controller: LQR weights {weights}: no stabilising Riccati solution ({exc})'
        ) from exc
    k = np.linalg.solve(r, b.T @ x + n.T)
    return LqrDesign(a=a, b=b, q=q, n=n, r=r, x=x, k=k)


class LqrController(StateFeedbackLaw):
    """Full state feedback ``u = -K x`` with ``x = [z_s - z_u, v_s, z_u - z_r, v_u]``."""

    #: The tire deflection needs the road height.
    measurements: frozenset[str] = frozenset({'road'})
    reads_road_height = True

    def __init__(self, model: QuarterCarModel, weights: LqrWeights) -> None:
        self.design = design_lqr(model, weights)
        # Plain floats: four multiplications per step are cheaper in Python than a numpy product.
        k = self.design.k[0]
        self._k: tuple[float, float, float, float] = (
            float(k[0]),
            float(k[1]),
            float(k[2]),
            float(k[3]),
        )

    @property
    def gain(self) -> tuple[float, float, float, float]:
        """K: N/m (travel), N*s/m (body velocity), N/m (tire deflection).

        N*s/m (wheel velocity).
        """
        return self._k

    def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
        """Demanded force ``-K x``, N (:class:`~.base.StateFeedback`)."""
        k1, k2, k3, k4 = self._k
        return -(k1 * (zs - zu) + k2 * vs + k3 * (zu - zr) + k4 * vu)
