"""Control laws. Each maps the measurements of a step to a demanded actuator force."""

from suspension_ros.core.controllers.base import Controller, ControllerInput
from suspension_ros.core.controllers.selection import CONTROLLER_TYPES, ControllerParams, make_controller

__all__ = ['CONTROLLER_TYPES', 'Controller', 'ControllerInput', 'ControllerParams', 'make_controller']
