"""Passive suspension: no active force; the spring and damper of the plant do all the work."""

from __future__ import annotations

from suspension_ros.core.controllers.base import ControllerInput


class PassiveController:
    """Always demands 0 N."""

    #: Reads only the plant state.
    measurements: frozenset[str] = frozenset()

    def command(self, dt_s: float, measured: ControllerInput) -> float:
        return 0.0

    def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
        """0 N (:class:`~suspension_ros.core.controllers.base.StateFeedback`)."""
        return 0.0
