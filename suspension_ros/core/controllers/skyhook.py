"""Continuous skyhook: a damper between the body and an inertial reference ("the sky").

``F_a = -c_sky * v_s`` (N), with ``v_s`` the absolute body velocity (m/s) and ``c_sky`` the
skyhook gain (N*s/m). It needs an actuator that can add energy (an active actuator); the
semi-active variant (clipped to what a damper can do) belongs to the semi-active controllers.
"""

from __future__ import annotations

from suspension_ros.core.controllers.base import StateFeedbackLaw


class SkyhookController(StateFeedbackLaw):
    """Continuous skyhook with gain ``gain_n_s_per_m``."""

    #: Reads only the plant state.
    measurements: frozenset[str] = frozenset()

    def __init__(self, gain_n_s_per_m: float) -> None:
        self.gain_n_s_per_m = gain_n_s_per_m

    def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
        """Demanded force ``-c_sky v_s``, N (:class:`~.base.StateFeedback`)."""
        return -self.gain_n_s_per_m * vs
