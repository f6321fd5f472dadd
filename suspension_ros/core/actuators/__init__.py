"""Actuator models: each turns a demanded force into the force applied between body and wheel."""

from suspension_ros.core.actuators.base import Actuator, ActuatorOutput
from suspension_ros.core.actuators.ideal import IdealActuator
from suspension_ros.core.actuators.semi_active import SemiActiveDamper
from suspension_ros.core.actuators.selection import ACTUATOR_TYPES, ActuatorParams, make_actuator

__all__ = [
    'ACTUATOR_TYPES', 'Actuator', 'ActuatorOutput', 'ActuatorParams', 'IdealActuator', 'SemiActiveDamper', 'make_actuator',
]
