"""What every actuator model takes and returns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from suspension_ros.core.quarter_car import PlantState


@dataclass(frozen=True)
class ActuatorOutput:
    """What the actuator reports for one step: achieved and (saturated) demanded force, N."""

    force_n: float
    demand_n: float


class Actuator(Protocol):
    """An actuator: advances over one step on a held demand and returns the force it applies.

    ``state`` is the plant state at the start of the step (stroke and stroke rate for models
    whose force depends on them: dampers, gas springs, cylinders).
    """

    def step(self, dt_s: float, demand_n: float, state: PlantState) -> ActuatorOutput: ...
