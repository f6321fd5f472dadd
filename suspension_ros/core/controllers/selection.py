"""Controller parameters (the ``controller`` node section) and the factory that selects a law."""

from __future__ import annotations

from dataclasses import dataclass

from suspension_ros.core.controllers.base import Controller
from suspension_ros.core.controllers.passive import PassiveController
from suspension_ros.core.controllers.skyhook import SkyhookController
from suspension_ros.core.errors import ParameterError
from suspension_ros.core.parameters import param

CONTROLLER_TYPES = ('passive', 'skyhook')


@dataclass(frozen=True)
class ControllerParams:
    """Controller parameters."""

    type: str = param('passive', '-', 'control law', choices=CONTROLLER_TYPES)
    skyhook_gain_n_s_per_m: float = param(
        3000.0, 'N*s/m', 'continuous skyhook gain c_sky (F = -c_sky * body velocity)', min=0.0, max=1e7
    )


def make_controller(p: ControllerParams) -> Controller:
    """Build the control law that ``p.type`` selects."""
    if p.type == 'passive':
        return PassiveController()
    if p.type == 'skyhook':
        return SkyhookController(p.skyhook_gain_n_s_per_m)
    raise ParameterError(f'controller: type = {p.type!r}: allowed: {", ".join(CONTROLLER_TYPES)}')
