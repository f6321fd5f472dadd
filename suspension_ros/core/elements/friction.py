"""Coulomb (dry) friction of the suspension (damper seals, bushings, strut guides), smoothed.

Ideal Coulomb friction ``F = -F_c sign(v)`` is discontinuous at ``v = 0`` (and set-valued while
stuck). A fixed-step explicit integrator fed that switch chatters around zero velocity and
loses accuracy at every reversal, so the force is smoothed::

    F = -F_c tanh(v / v_eps)          v = v_s - v_u, force on the body (the wheel gets -F)

For ``|v| >> v_eps`` it is ``-F_c sign(v)`` (within 0.1 % above 3.8 v_eps); near zero it is a steep
viscous damper of ``F_c / v_eps`` N*s/m. That slope is what limits v_eps from below: with the two
masses it gives a real eigenvalue of about ``-(F_c / v_eps) (1 / m_s + 1 / m_u)``, and RK4 stays
accurate while that times dt is well below 1 (it is unstable above 2.8). Seed 002 (Table 3.1:
6 N, 240 kg, 36 kg) with the default v_eps = 0.01 m/s gives 0.02 at dt = 1 ms. The smoothing
cannot hold the suspension stuck (no stiction: below the breakaway force it creeps at a velocity
~ v_eps F / F_c instead), which is the price of a smooth right-hand side.
"""

from __future__ import annotations

import math


class CoulombFriction:
    """``F = -F_c tanh(v / v_eps)``.

    Parameters
    ----------
    friction_n : float
        Coulomb friction force F_c, N (> 0).
    velocity_scale_m_s : float
        Smoothing velocity v_eps, m/s (> 0).
    """

    def __init__(self, friction_n: float, velocity_scale_m_s: float) -> None:
        self.friction_n = friction_n
        self.velocity_scale_m_s = velocity_scale_m_s
        self._neg_fc = -friction_n
        self._inv_v = 1.0 / velocity_scale_m_s

    def force_n(self, deflection_m: float, deflection_rate_m_s: float) -> float:
        """Force on the body, N (``deflection_m`` unused: same signature as the bump stops)."""
        return self._neg_fc * math.tanh(deflection_rate_m_s * self._inv_v)
