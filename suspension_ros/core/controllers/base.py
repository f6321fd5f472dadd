"""What every controller sees and returns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from suspension_ros.core.quarter_car import PlantState
from suspension_ros.core.road import RoadSample


@dataclass(frozen=True)
class ControllerInput:
    """Measurements of step k, all stamped t_k (SI).

    ``body_acceleration_m_s2`` is the body acceleration without gravity, as the plant reports it.
    """

    time_s: float
    state: PlantState
    road: RoadSample
    body_acceleration_m_s2: float


class Controller(Protocol):
    """A control law: demanded actuator force (N, positive pushes body and wheel apart)."""

    def command(self, dt_s: float, measured: ControllerInput) -> float: ...
