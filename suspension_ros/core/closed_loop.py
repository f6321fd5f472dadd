"""The offline closed loop: road, controller, actuator and plant, stepped as the node graph steps.

Per step k (t_k = k * dt, the lock-step protocol of the node graph):

1. the plant reports its state and outputs at t_k;
2. the road is sampled at t_k; the controller computes its demand from the measurements of
   step k; the actuator advances over [t_k, t_k+1] on that demand and returns its force;
3. the plant integrates to t_k+1 with the road sample and the actuator force of step k.

The node shells call these same objects in this same order, so a lock-step run of the graph and
:func:`simulate` give the same numbers. The common configurations (the linear plant, the ideal
actuator, a state-feedback law; :mod:`~suspension_ros.core.offline.fast_loop`) take a fast path
that calls the float-level methods these objects are built on, without an object per step: the
same floats, several times faster. The others step :class:`ClosedLoop` (the general path).

A run that diverges (an unstable time step, absurd stiffness, a road that throws the state away)
stops with :class:`DivergenceError` at the first step whose state is NaN or infinite (or whose
models raise an arithmetic error or refuse a non-finite value), naming the step, its time and the
variable; the check is one ``math.isfinite`` on the sum of the four state values per step (about
1 % of a step here; on the fast path the plant's step makes it, NonFiniteResult), the other
recorded channels are checked once at the end, on whole arrays.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NoReturn

import numpy as np

from suspension_ros.core.actuators.base import Actuator, ActuatorOutput
from suspension_ros.core.actuators.factory import make_actuator
from suspension_ros.core.controllers.base import Controller, ControllerInput
from suspension_ros.core.controllers.factory import make_controller
from suspension_ros.core.errors import ParameterError, SuspensionError
from suspension_ros.core.offline.fast_loop import general_path_reason, run_fast
from suspension_ros.core.plant.linear import modes
from suspension_ros.core.plant.quarter_car import QuarterCar
from suspension_ros.core.plant.state import PlantOutputs, PlantState
from suspension_ros.core.roads.sample import RoadProfile, RoadSample
from suspension_ros.core.roads.wheel import make_wheel_road
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import Scenario
from suspension_ros.core.units import NS_PER_S, step_ns

#: RK4's stability limit on the real axis, |lambda| dt (the loop's fastest mode stays below it).
RK4_STABILITY_LIMIT = 2.785


class DivergenceError(SuspensionError):
    """The offline run left the finite numbers: a state value (or a model output) is NaN or inf.

    Attributes
    ----------
    step : int
        Index k of the first step with a non-finite value.
    time_s : float
        Its time t_k, s.
    variables : tuple of str
        The record channels (``sprung_velocity_m_s`` ...) that are not finite at that step.
    """

    def __init__(self, message: str, step: int, time_s: float, variables: tuple[str, ...]) -> None:
        super().__init__(message)
        self.step = step
        self.time_s = time_s
        self.variables = variables


@dataclass(frozen=True)
class StepResult:
    """Everything that happened in one step, stamped t_k."""

    stamp_ns: int
    state: PlantState
    outputs: PlantOutputs
    road: RoadSample
    command_n: float
    actuator: ActuatorOutput


class ClosedLoop:
    """The four models of a scenario wired together; :meth:`step` advances one loop step."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.dt_ns = step_ns(scenario.shared.time_step_s)
        self.dt_s = self.dt_ns / NS_PER_S
        self.road: RoadProfile = make_wheel_road(scenario.road, scenario.wheel)
        self.controller: Controller = make_controller(scenario.controller)
        self.actuator: Actuator = make_actuator(scenario.actuator)
        self.plant = QuarterCar(scenario.plant, time_step_s=self.dt_s)
        self.k = 0

    @property
    def general_path_reason(self) -> str | None:
        """Why :func:`simulate` runs these models on the general path; None: the fast path."""
        return general_path_reason(self.plant, self.controller, self.actuator)

    def step(self) -> StepResult:
        """Run step k and advance the plant to t_k+1."""
        stamp_ns = self.k * self.dt_ns
        t_s = stamp_ns / NS_PER_S
        state = self.plant.state
        outputs = self.plant.outputs()
        road = self.road.sample(t_s)
        command = self.controller.command(
            self.dt_s, ControllerInput(t_s, state, road, outputs.body_acceleration_m_s2)
        )
        actuator = self.actuator.step(self.dt_s, command, state)
        self.plant.step(self.dt_s, road.height_m, road.rate_m_s, actuator.force_n)
        self.k += 1
        return StepResult(stamp_ns, state, outputs, road, command, actuator)


def simulate(
    scenario: Scenario, duration_s: float | None = None, *, fast: bool = True
) -> RunRecord:
    """Run a scenario offline for ``duration_s`` (default: the scenario's); record every step.

    The common configurations run on the fast path
    (:mod:`~suspension_ros.core.offline.fast_loop`; :attr:`ClosedLoop.general_path_reason` says
    why a scenario does not), the others step :class:`ClosedLoop`; both give the same floats, the
    node graph's. ``fast=False`` takes the general path for every scenario (for comparisons).
    """
    loop = ClosedLoop(scenario)
    duration = scenario.shared.duration_s if duration_s is None else duration_s
    if not duration > 0.0:
        raise ParameterError(
            f'{scenario.source}: duration_s = {duration!r} s: an offline run needs a duration > 0 '
            '(0, "until stopped", is for the node graph)'
        )
    n = int(round(duration / loop.dt_s))

    def diverged(k: int, exc: Exception) -> NoReturn:
        # OverflowError in x**n, math domain errors, or a model refusing a non-finite input or
        # result (such errors name the variable as ``input_name`` and its ``value``).
        name, value = getattr(exc, 'input_name', None), getattr(exc, 'value', None)
        if isinstance(name, str) and isinstance(value, float):
            where = getattr(exc, 'where', type(exc).__name__)
            _raise_diverged(
                scenario, k, loop.dt_ns, ((name, value),), f'in {where}, integrating step {k}'
            )
        _raise_diverged(scenario, k, loop.dt_ns, (), f'{type(exc).__name__} in the models: {exc}')

    if fast and loop.general_path_reason is None:
        # The plant's own step never commits a non-finite state (NonFiniteResult), so the fast
        # path needs no state check of its own; the outputs are checked below, as here.
        rec = run_fast(
            loop.road, loop.controller, loop.actuator, loop.plant, loop.dt_ns, n, diverged
        )
    else:
        rec = _run_general(scenario, loop, n, diverged)
    # The rest of a row (outputs, road, command, actuator) is checked once, on whole arrays: a
    # non-finite value there makes the next state non-finite, except in the last row.
    _check_record(scenario, rec, loop.dt_ns)
    rec.static_tire_load_n = scenario.plant.static_tire_load_n
    rec.label = scenario.source
    return rec


def _run_general(
    scenario: Scenario, loop: ClosedLoop, n: int, diverged: Callable[[int, Exception], NoReturn]
) -> RunRecord:
    """:func:`simulate` through :meth:`ClosedLoop.step`, every model object as the nodes use it."""
    rec = RunRecord.empty(n)
    # The actuator's own channels (RunRecord.actuator_channels), as a graph's bag has them; every
    # model reports the same names at every step.
    named = rec.actuator_channels
    isfinite = math.isfinite
    for k in range(n):
        try:
            r = loop.step()
        except (ArithmeticError, ValueError) as exc:
            diverged(k, exc)
        st = r.state
        # One test per step: a sum is finite only if every term is (an overflow of finite terms is
        # told apart below).
        if not isfinite(
            st.sprung_position_m
            + st.sprung_velocity_m_s
            + st.unsprung_position_m
            + st.unsprung_velocity_m_s
        ):
            bad = tuple(
                (name, value)
                for name, value in (
                    ('sprung_position_m', st.sprung_position_m),
                    ('sprung_velocity_m_s', st.sprung_velocity_m_s),
                    ('unsprung_position_m', st.unsprung_position_m),
                    ('unsprung_velocity_m_s', st.unsprung_velocity_m_s),
                )
                if not isfinite(value)
            )
            if bad:
                _raise_diverged(
                    scenario, k, loop.dt_ns, bad, f'the plant state integrated over step {k - 1}'
                )
        for name, value in r.actuator.channels:
            if name not in named:
                named[name] = np.zeros(n)
            named[name][k] = value
        rec.time_s[k] = r.stamp_ns / NS_PER_S
        rec.road_height_m[k] = r.road.height_m
        rec.road_rate_m_s[k] = r.road.rate_m_s
        rec.sprung_position_m[k] = st.sprung_position_m
        rec.sprung_velocity_m_s[k] = st.sprung_velocity_m_s
        rec.unsprung_position_m[k] = st.unsprung_position_m
        rec.unsprung_velocity_m_s[k] = st.unsprung_velocity_m_s
        rec.suspension_force_n[k] = r.outputs.suspension_force_n
        rec.tire_force_n[k] = r.outputs.tire_force_n
        rec.body_acceleration_m_s2[k] = r.outputs.body_acceleration_m_s2
        rec.command_n[k] = r.command_n
        rec.actuator_force_n[k] = r.actuator.force_n
        rec.actuator_demand_n[k] = r.actuator.demand_n
    return rec


_RECORDED = (
    'road_height_m',
    'road_rate_m_s',
    'suspension_force_n',
    'tire_force_n',
    'body_acceleration_m_s2',
    'command_n',
    'actuator_force_n',
    'actuator_demand_n',
)


def _check_record(scenario: Scenario, rec: RunRecord, dt_ns: int) -> None:
    """Raise :class:`DivergenceError` at the first row where a recorded output is not finite."""
    first: dict[str, int] = {}
    for name in _RECORDED:
        bad = np.flatnonzero(~np.isfinite(getattr(rec, name)))
        if bad.size:
            first[name] = int(bad[0])
    if first:
        k = min(first.values())
        bad_values = tuple(
            (name, float(getattr(rec, name)[k])) for name, i in first.items() if i == k
        )
        _raise_diverged(scenario, k, dt_ns, bad_values, 'the model outputs of that step')


def stable_step_limit_s(scenario: Scenario) -> tuple[float, float] | None:
    """(largest stable RK4 step in s, fastest mode in Hz) of the plant's linear model, or None.

    None when the linear model has no modes. RK4 is stable while ``|lambda| dt`` stays below
    :data:`RK4_STABILITY_LIMIT` for every mode ``lambda`` of the loop; the passive linear plant's
    fastest mode (usually the wheel hop) sizes it.
    Controllers and nonlinear elements can move it, so this is a guide, not a guarantee.
    """
    try:
        fastest_hz = max(m.natural_frequency_hz for m in modes(scenario.plant))
    except Exception:  # noqa: BLE001 - only a guide; a plant the linear model cannot size gives none
        return None
    if not fastest_hz > 0.0:
        return None
    return RK4_STABILITY_LIMIT / (2.0 * math.pi * fastest_hz), fastest_hz


def stability_warning(scenario: Scenario) -> str | None:
    """A warning when ``time_step_s`` is beyond RK4's limit for the linear plant, else None."""
    found = stable_step_limit_s(scenario)
    dt = scenario.shared.time_step_s
    if found is None or dt < found[0]:
        return None
    limit, fastest_hz = found
    return (
        f'{scenario.source}: time_step_s = {dt!r} s is beyond RK4\'s stability limit for the '
        f'fastest mode of the linear plant ({fastest_hz:.4g} Hz: dt < {limit:.3g} s); the results '
        'are not meaningful, reduce time_step_s'
    )


def _stability_hint(scenario: Scenario) -> str:
    """What to change after a divergence: the time step if beyond the limit, else the models."""
    found = stable_step_limit_s(scenario)
    dt = scenario.shared.time_step_s
    if found is None:
        return (
            f'check time_step_s = {dt!r} s and the stiffness, damping, road and controller values'
        )
    limit, fastest_hz = found
    if dt >= limit:
        return (
            f'time_step_s = {dt!r} s is beyond RK4\'s stability limit for the fastest mode '
            f'({fastest_hz:.4g} Hz: dt < {limit:.3g} s); reduce time_step_s or the stiffnesses'
        )
    return (
        f'time_step_s = {dt!r} s is within RK4\'s limit for the linear plant ({limit:.3g} s), so '
        'look at the nonlinear elements, the road and the controller gains (or reduce time_step_s)'
    )


def _raise_diverged(
    scenario: Scenario, k: int, dt_ns: int, bad: tuple[tuple[str, float], ...], where: str
) -> NoReturn:
    t_s = k * dt_ns / NS_PER_S
    what = ', '.join(f'{name} = {value!r}' for name, value in bad) if bad else 'no value'
    names = tuple(name for name, _ in bad)
    head = f'{scenario.source}: the run diverged at step {k} (t = {t_s:.6g} s)'
    message = (
        f'{head}: {what} not finite ({where}); {_stability_hint(scenario)}'
        if bad
        else f'{head}: {where}; {_stability_hint(scenario)}'
    )
    raise DivergenceError(message, k, t_s, names)
