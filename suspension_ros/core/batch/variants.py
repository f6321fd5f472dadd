"""Which scenarios of a batch run together, which one by one, and the models they share.

:class:`Planner` looks at each scenario once and either makes it a :class:`Variant` of a group
or a :class:`Single` that runs one by one through :func:`~suspension_ros.core.closed_loop.
simulate`. Variants of one group (:attr:`Variant.group`) share what the vectorised loop needs to
be the same for all: the time step (integer ns) and the number of steps, the kind of plant
(linear, or which nonlinear elements: :func:`~suspension_ros.core.batch.plant.plant_kind`), the
controller family (:func:`~suspension_ros.core.batch.controllers.controller_family`) and the
actuator type; every parameter value may differ.

A scenario runs one by one when its actuator has no vectorised form (``pneumatic``,
``hydraulic``), or when building its models raises (a parameter that does not validate, a road
file that cannot be read, an LQR without a stabilising solution, a duration of 0): ``simulate``
then raises the same error for it as it would in a loop.

The scalar models are built as :class:`~suspension_ros.core.closed_loop.ClosedLoop` builds them
(road under the wheel, control law, actuator, the plant's elements), which validates them the
same way; each distinct parameter group is built once (a thousand variants on one ISO 8608 road
synthesise that road once).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Hashable

from suspension_ros.core.actuators.factory import make_actuator
from suspension_ros.core.batch.actuators import batch_actuator_kind
from suspension_ros.core.batch.controllers import controller_family
from suspension_ros.core.batch.plant import plant_kind
from suspension_ros.core.controllers.base import Controller
from suspension_ros.core.controllers.factory import make_controller
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.roads.sample import RoadProfile
from suspension_ros.core.roads.wheel import make_wheel_road
from suspension_ros.core.scenario import Scenario
from suspension_ros.core.units import NS_PER_S, step_ns


@dataclass(frozen=True)
class Variant:
    """A scenario that runs in a group: its place in the batch and its models' shared parts."""

    index: int
    scenario: Scenario
    #: The loop step, integer ns, and the number of steps of the run.
    dt_ns: int
    n_steps: int
    #: (plant kind, controller family, actuator type): the structure the group shares.
    structure: tuple[Hashable, ...]
    #: The road under the wheel (built once per distinct road) and its cache key.
    road: RoadProfile
    road_key: Hashable
    #: The scalar control law of the scenario's parameters (the LQR's gains come from it).
    law: Controller

    @property
    def group(self) -> tuple[Hashable, ...]:
        """What variants of one group share: time step, steps and structure."""
        return (self.dt_ns, self.n_steps, *self.structure)


@dataclass(frozen=True)
class Single:
    """A scenario that runs one by one through ``simulate``, and why."""

    index: int
    scenario: Scenario
    reason: str


_MISSING = object()


class Planner:
    """Sorts the scenarios of a batch into :class:`Variant` and :class:`Single` (module doc)."""

    def __init__(self) -> None:
        self._cache: dict[tuple[str, Hashable], Any] = {}

    def _built(self, what: str, key: Hashable, build: Any) -> Any:
        """``build()`` once per distinct ``key``; an error is kept and raised again."""
        k = (what, key)
        # One lookup: hashing a parameter group hashes all its fields.
        value = self._cache.get(k, _MISSING)
        if value is _MISSING:
            try:
                value = build()
            except SuspensionError as exc:
                value = exc
            self._cache[k] = value
        if isinstance(value, SuspensionError):
            raise value
        return value

    def plan(self, index: int, scenario: Scenario, duration_s: float | None) -> Variant | Single:
        """The scenario as a variant of a group, or as a single run with the reason."""
        s = scenario
        try:
            road_key = (s.road, s.wheel)
            road = self._built('road', road_key, lambda: make_wheel_road(s.road, s.wheel))
            law = self._built('controller', s.controller, lambda: make_controller(s.controller))
            self._built('actuator', s.actuator, lambda: make_actuator(s.actuator))
            # make_elements validates what QuarterCar's constructor validates.
            kind = self._built('plant', s.plant, lambda: plant_kind(s.plant))
        except SuspensionError as exc:
            return Single(index, s, f'its models do not build ({type(exc).__name__})')
        actuator = batch_actuator_kind(s.actuator)
        if actuator is None:
            return Single(index, s, f'actuator type {s.actuator.type!r} has no vectorised form')
        dt_ns = step_ns(s.shared.time_step_s)
        duration = s.shared.duration_s if duration_s is None else duration_s
        if not duration > 0.0:
            return Single(index, s, f'duration_s = {duration!r} s is not > 0')
        n_steps = int(round(duration / (dt_ns / NS_PER_S)))
        if n_steps < 1:
            return Single(index, s, f'duration_s = {duration!r} s is less than one step')
        structure = (kind, controller_family(s.controller), actuator)
        return Variant(index, s, dt_ns, n_steps, structure, road, road_key, law)
