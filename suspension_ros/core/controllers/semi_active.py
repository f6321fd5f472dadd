"""Semi-active skyhook laws: what a damper can do of the skyhook force.

A damper between body and wheel can only push against the relative velocity
``v_rel = v_s - v_u``: its force is ``F = -c * v_rel`` with ``c >= 0``, so ``F * v_rel <= 0``.
The skyhook force ``-c_sky * v_s`` has that sign only when ``v_s * v_rel > 0``. Both laws below
demand a *force* (the ``controller/command`` contract); the ``semi_active`` actuator
(:mod:`suspension_ros.core.actuators.semi_active`) turns it into the nearest damping coefficient
it can set, ``c_target = clip(-F / v_rel, c_min, c_max)``, and a demand of 0 into ``c_min``.

Clipped continuous skyhook (Karnopp's semi-active skyhook)::

    F = -c_sky * v_s      if v_s * v_rel > 0
    F = 0                 otherwise (the damper goes to c_min)

On-off skyhook (two-state damper)::

    F = -c_on  * v_rel    if v_s * v_rel > 0
    F = -c_off * v_rel    otherwise

With ``c_on >= c_max`` and ``c_off <= c_min`` of the damper, the damper switches between c_max and
c_min. Expressing the on-off law as a force keeps one command contract for every law and lets the
law drive an ideal force actuator too (an ideal two-state damper); the damper's range belongs to
the actuator, the controller does not need to know it. The clip in the controller is redundant
with the damper's own (both give c_min there) but makes the law semi-active on any actuator.
"""

from __future__ import annotations

from suspension_ros.core.controllers.base import StateFeedbackLaw


class ClippedSkyhookController(StateFeedbackLaw):
    """Clipped continuous skyhook with gain ``gain_n_s_per_m`` (N*s/m)."""

    #: Reads only the plant state.
    measurements: frozenset[str] = frozenset()

    def __init__(self, gain_n_s_per_m: float) -> None:
        self.gain_n_s_per_m = gain_n_s_per_m

    def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
        """Demanded force, N (:class:`~.base.StateFeedback`)."""
        if vs * (vs - vu) > 0.0:
            return -self.gain_n_s_per_m * vs
        return 0.0


class OnOffSkyhookController(StateFeedbackLaw):
    """On-off skyhook: damping ``on_n_s_per_m`` when skyhook asks for damping.

    Else ``off_n_s_per_m``.
    """

    #: Reads only the plant state.
    measurements: frozenset[str] = frozenset()

    def __init__(self, on_n_s_per_m: float, off_n_s_per_m: float) -> None:
        self.on_n_s_per_m = on_n_s_per_m
        self.off_n_s_per_m = off_n_s_per_m

    def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
        """Demanded force ``-c v_rel``, N (:class:`~.base.StateFeedback`)."""
        v_rel = vs - vu
        c = self.on_n_s_per_m if vs * v_rel > 0.0 else self.off_n_s_per_m
        return -c * v_rel
