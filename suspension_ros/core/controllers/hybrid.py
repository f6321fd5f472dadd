"""Hybrid skyhook/groundhook: a blend of a body-to-sky and a wheel-to-ground damper.

::

    F_a = c_hyb * (alpha * (-v_s) + (1 - alpha) * v_u)      (N)

with the total gain ``c_hyb`` (N*s/m), the blend ``alpha`` in [0, 1] (1: pure skyhook, 0: pure
groundhook; see :mod:`.skyhook` and :mod:`.groundhook` for the signs), ``v_s`` and ``v_u`` the
absolute body and wheel velocities (m/s). ``alpha`` trades ride comfort (body) against road
holding (wheel).
"""

from __future__ import annotations

from suspension_ros.core.controllers.base import StateFeedbackLaw
from suspension_ros.core.errors import ParameterError


class HybridController(StateFeedbackLaw):
    """Skyhook/groundhook blend: total gain ``gain_n_s_per_m`` (N*s/m), blend ``alpha`` (-)."""

    #: Reads only the plant state.
    measurements: frozenset[str] = frozenset()

    def __init__(self, gain_n_s_per_m: float, alpha: float) -> None:
        if not 0.0 <= alpha <= 1.0:
            raise ParameterError(
                f'controller: hybrid_alpha = {alpha!r}: allowed: [0, 1] (1: skyhook, 0: '
                'groundhook)'
            )
        # Folded once so the 1 kHz path is two multiplications and an addition.
        self._sky_n_s_per_m = gain_n_s_per_m * alpha
        self._ground_n_s_per_m = gain_n_s_per_m * (1.0 - alpha)

    @property
    def sky_n_s_per_m(self) -> float:
        """The body-to-sky part of the gain, ``c_hyb alpha``, N*s/m."""
        return self._sky_n_s_per_m

    @property
    def ground_n_s_per_m(self) -> float:
        """The wheel-to-ground part of the gain, ``c_hyb (1 - alpha)``, N*s/m."""
        return self._ground_n_s_per_m

    def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
        """Demanded force, N (:class:`~.base.StateFeedback`)."""
        return self._ground_n_s_per_m * vu - self._sky_n_s_per_m * vs
