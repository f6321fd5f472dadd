"""Continuous skyhook: a damper between the body and an inertial reference ("the sky").

``F_a = -c_sky * v_s`` (N), with ``v_s`` the absolute body velocity (m/s) and ``c_sky`` the
skyhook gain (N*s/m). It needs an actuator that can add energy (an active actuator); the
semi-active variant (clipped to what a damper can do) belongs to the semi-active controllers.
"""

from __future__ import annotations

from suspension_ros.core.controllers.base import ControllerInput


class SkyhookController:
    """Continuous skyhook with gain ``gain_n_s_per_m``."""

    #: Reads only the plant state.
    measurements: frozenset[str] = frozenset()

    def __init__(self, gain_n_s_per_m: float) -> None:
        self.gain_n_s_per_m = gain_n_s_per_m

    def command(self, dt_s: float, measured: ControllerInput) -> float:
        s = measured.state
        return self.state_feedback(
            s.sprung_position_m,
            s.sprung_velocity_m_s,
            s.unsprung_position_m,
            s.unsprung_velocity_m_s,
            0.0,  # the road height, which this law does not read
        )

    def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
        """Demanded force ``-c_sky v_s``, N (:class:`~.base.StateFeedback`)."""
        return -self.gain_n_s_per_m * vs
