"""Groundhook: a damper between the wheel and an inertial reference (the ground plane).

A damper ``c_gnd`` from the unsprung mass to the inertial frame would put ``-c_gnd * v_u`` on
the wheel. The actuator acts between body and wheel, and a positive actuator force pushes them
apart, i.e. puts ``-F_a`` on the wheel (``core/plant/quarter_car.py``). Equating the two::

    F_a = +c_gnd * v_u      (N; v_u absolute wheel velocity, m/s; c_gnd in N*s/m)

The body takes the reaction ``+F_a``: groundhook trades body motion for wheel control. It damps
the wheel-hop mode (road holding); like skyhook it needs an actuator that can add energy, or a
semi-active damper that realises the dissipative part of it.
"""

from __future__ import annotations

from suspension_ros.core.controllers.base import StateFeedbackLaw


class GroundhookController(StateFeedbackLaw):
    """Continuous groundhook with gain ``gain_n_s_per_m`` (N*s/m)."""

    #: Reads only the plant state.
    measurements: frozenset[str] = frozenset()

    def __init__(self, gain_n_s_per_m: float) -> None:
        self.gain_n_s_per_m = gain_n_s_per_m

    def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
        """Demanded force ``+c_gnd v_u``, N (:class:`~.base.StateFeedback`)."""
        return self.gain_n_s_per_m * vu
