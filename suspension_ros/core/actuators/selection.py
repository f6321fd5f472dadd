"""Actuator parameters (the ``actuator`` node section) and the factory that selects a model."""

from __future__ import annotations

from dataclasses import dataclass

from suspension_ros.core.actuators.base import Actuator
from suspension_ros.core.actuators.ideal import IdealActuator
from suspension_ros.core.errors import ParameterError
from suspension_ros.core.parameters import param

ACTUATOR_TYPES = ('ideal',)


@dataclass(frozen=True)
class ActuatorParams:
    """Actuator parameters; each model reads the fields it needs."""

    type: str = param('ideal', '-', 'actuator model', choices=ACTUATOR_TYPES)
    time_constant_s: float = param(0.005, 's', 'first-order lag time constant (0: no lag)', min=0.0, max=10.0)
    max_force_n: float = param(5000.0, 'N', 'force saturation, symmetric', min=0.0, max=1e7)
    max_force_rate_n_per_s: float = param(1.0e6, 'N/s', 'force rate limit', min=1e-6, max=1e12)


def make_actuator(p: ActuatorParams) -> Actuator:
    """Build the actuator model that ``p.type`` selects."""
    if p.type == 'ideal':
        return IdealActuator(p)
    raise ParameterError(f'actuator: type = {p.type!r}: allowed: {", ".join(ACTUATOR_TYPES)}')
