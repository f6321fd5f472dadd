"""What every controller sees and returns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from suspension_ros.core.plant.state import PlantState
from suspension_ros.core.roads.sample import RoadSample


@dataclass(frozen=True)
class ControllerInput:
    """Measurements of step k, all stamped t_k (SI).

    ``body_acceleration_m_s2`` is the body acceleration without gravity, as the plant reports it.
    """

    time_s: float
    state: PlantState
    road: RoadSample
    body_acceleration_m_s2: float


#: What a law may read besides the plant state: the road sample and the body acceleration.
MEASUREMENTS = frozenset({'road', 'body_acceleration'})


class Controller(Protocol):
    """A control law: demanded actuator force (N, positive pushes body and wheel apart).

    A law may say which of :data:`MEASUREMENTS` it reads in an attribute ``measurements``; the
    controller node then subscribes only to those (fewer messages per step, and in lock-step it
    does not wait for the road). A law without the attribute gets all of them.
    """

    def command(self, dt_s: float, measured: ControllerInput) -> float: ...


class StateFeedback(Protocol):
    """A law that is a function of the plant state and the road height alone (no memory, no time).

    ``state_feedback(z_s, v_s, z_u, v_u, z_r)`` (m, m/s, m, m/s, m) returns the demanded force in
    N, and the law's :meth:`Controller.command` returns the same float for the same measurements
    (it calls it). The offline loop's fast path calls it on plain floats, without building a
    :class:`ControllerInput` per step.
    """

    def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float: ...


class StateFeedbackLaw:
    """Base of the :class:`StateFeedback` laws: :meth:`command` is ``state_feedback`` of step k.

    A subclass defines ``state_feedback``; one that reads the road height sets
    ``reads_road_height``. The others get 0.0 for it: a node that does not subscribe to the
    road (a law's ``measurements`` without ``'road'``) has no road sample to give.
    """

    reads_road_height = False

    def command(self, dt_s: float, measured: ControllerInput) -> float:
        """Demanded force, N: ``state_feedback`` of the measured state (and road height)."""
        s = measured.state
        return self.state_feedback(  # type: ignore[attr-defined]
            s.sprung_position_m,
            s.sprung_velocity_m_s,
            s.unsprung_position_m,
            s.unsprung_velocity_m_s,
            measured.road.height_m if self.reads_road_height else 0.0,
        )


def measurements_of(law: Controller) -> frozenset[str]:
    """The measurements ``law`` reads besides the state (all of them unless it says otherwise)."""
    return frozenset(getattr(law, 'measurements', MEASUREMENTS))
