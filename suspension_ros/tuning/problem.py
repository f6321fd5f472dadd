"""A tuning problem: the roads, the tuned parameters, the objective, the constraints.

Every scenario a tuning runs is a variant of a road's scenario file, built by
:func:`~suspension_ros.core.scenario.load_scenario` with overrides, in this order: the fixed
overrides of every run (``-p``), then what the variant changes (``controller:type:=passive`` for
the passive reference), then the tuned values (``controller:skyhook_gain_n_s_per_m:=2400.0``).
So a variant is exactly what ``suspension-sim ROAD -p ...`` would run, and the node graph too.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.names import CONTROLLER_NODE
from suspension_ros.core.scenario import Scenario, load_scenario
from suspension_ros.core.vehicle_scenario import is_vehicle_scenario
from suspension_ros.metrics.ride import MIN_SAMPLES
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.tuning.specs import (
    AGGREGATES,
    DEFAULT_OBJECTIVE,
    Constraint,
    ObjectiveTerm,
    TunedParam,
    TuningError,
)

__all__ = ['PASSIVE_OVERRIDE', 'TuningProblem', 'check_problem']

#: What makes a road's scenario the passive reference: the controller demands nothing.
PASSIVE_OVERRIDE = f'{CONTROLLER_NODE}:type:=passive'


@dataclass(frozen=True)
class TuningProblem:
    """What to tune, over which roads, for which objective, under which constraints.

    Attributes
    ----------
    roads : tuple of Path
        One scenario file per road (a quarter car each); every variant is run on each.
    params : tuple of TunedParam
        The tuned parameters, in the order of the parameter vectors x (shape (N,)).
    objective : tuple of ObjectiveTerm
        The per-road objective is the weighted sum of these metrics; minimised.
    aggregate : str
        ``'mean'`` or ``'max'`` of the per-road objectives (:data:`~.specs.AGGREGATES`).
    constraints : tuple of Constraint
        Each must hold on every road.
    overrides : tuple of str
        ``[node:]name:=value`` applied to every run before the tuned values (``-p``).
    duration_s : float or None
        Simulated time of each run, s; None: each road's own ``duration_s``.
    settle_s : float
        The first ``settle_s`` seconds of each run are left out of its metrics (the start-up
        transient of a random road), s.
    passive_overrides : tuple of str
        What the passive reference changes besides ``controller:type:=passive`` (seed 003's
        passive car has no cylinder: ``actuator:type:=ideal``).
    """

    roads: tuple[Path, ...]
    params: tuple[TunedParam, ...]
    objective: tuple[ObjectiveTerm, ...] = (ObjectiveTerm(DEFAULT_OBJECTIVE),)
    aggregate: str = 'mean'
    constraints: tuple[Constraint, ...] = ()
    overrides: tuple[str, ...] = ()
    duration_s: float | None = None
    settle_s: float = 0.0
    passive_overrides: tuple[str, ...] = ()
    #: Each road's label (its file name, or its path where names clash).
    labels: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        if not self.labels:
            names = [p.name for p in self.roads]
            labels = [str(p) if names.count(p.name) > 1 else p.name for p in self.roads]
            object.__setattr__(self, 'labels', tuple(labels))

    @property
    def lower(self) -> np.ndarray:
        """Lower bounds, shape (N,)."""
        return np.array([p.lower for p in self.params])

    @property
    def upper(self) -> np.ndarray:
        """Upper bounds, shape (N,)."""
        return np.array([p.upper for p in self.params])

    @property
    def objective_text(self) -> str:
        """The objective as written: ``mean over roads of wk_rms_m_s2 + 0.5*...``."""
        terms = ' + '.join(t.text for t in self.objective)
        return f'{self.aggregate} over roads of {terms}' if len(self.roads) > 1 else terms

    def tuned_overrides(self, x: Sequence[float]) -> list[str]:
        """The overrides that set the tuned parameters to ``x`` (shape (N,))."""
        return [p.override(v) for p, v in zip(self.params, x)]

    def scenario(
        self, road: int, x: Sequence[float] | None = None, extra: Sequence[str] = ()
    ) -> Scenario:
        """Road ``road``'s scenario with the fixed overrides, ``extra``, then ``x`` (or none).

        Raises
        ------
        ScenarioError, ParameterError
            As :func:`~suspension_ros.core.scenario.load_scenario` (a value a cross-check of the
            models refuses, for one; a file without any node section).
        """
        overrides = [*self.overrides, *extra, *(self.tuned_overrides(x) if x is not None else ())]
        # An empty road file would run the defaults without a word: refused (EmptyScenarioError).
        return load_scenario(
            self.roads[road], overrides=overrides, node_params=NODE_PARAMS, allow_empty=False
        )

    def passive(self, road: int) -> Scenario:
        """The passive reference of road ``road``: controller passive, then passive_overrides."""
        return self.scenario(road, extra=(PASSIVE_OVERRIDE, *self.passive_overrides))

    def start_values(self, road: int) -> np.ndarray:
        """The tuned parameters' values in road ``road``'s scenario (the starting point), (N,)."""
        values = self.scenario(road).values
        return np.array([float(values[p.node][p.name]) for p in self.params])


def check_problem(problem: TuningProblem) -> list[str]:
    """Check a problem before any simulation; return notes for the user (may be empty).

    Raises
    ------
    TuningError
        No road or no parameter; a road that is a whole vehicle; an aggregate that is not one of
        :data:`~.specs.AGGREGATES`; a parameter given twice; ``settle_s`` that leaves fewer than
        the samples the metrics need; a bound the models refuse on some road (a cross-check).
    ScenarioError, ParameterError
        A road file that cannot be read, or whose values (with the overrides) are invalid.
    """
    if not problem.roads:
        raise TuningError('no road: give at least one scenario file')
    if not problem.params:
        raise TuningError(
            'no parameter to tune: give --param NODE:NAME=LOWER:UPPER, e.g. '
            'controller:skyhook_gain_n_s_per_m=0:6000'
        )
    if problem.aggregate not in AGGREGATES:
        raise TuningError(
            f'aggregate {problem.aggregate!r}: expected one of {", ".join(AGGREGATES)}'
        )
    labels = [p.label for p in problem.params]
    twice = sorted({label for label in labels if labels.count(label) > 1})
    if twice:
        raise TuningError(f'--param {", ".join(twice)} given twice; give each parameter once')
    if problem.settle_s < 0.0:
        raise TuningError(f'--settle {problem.settle_s!r}: must be >= 0 s')
    notes: list[str] = []
    for r, path in enumerate(problem.roads):
        if is_vehicle_scenario(path):
            raise TuningError(
                f'{path}: a whole vehicle (a full_car_plant section); suspension-tune tunes a '
                'quarter car (give a quarter-car scenario such as config/iso8608_class_c.yaml)'
            )
        base = problem.scenario(r)
        notes.extend(base.warnings)
        problem.passive(r)
        dt = base.shared.time_step_s
        duration = base.shared.duration_s if problem.duration_s is None else problem.duration_s
        kept = int(round(duration / dt)) - int(round(problem.settle_s / dt))
        if kept < MIN_SAMPLES:
            raise TuningError(
                f'{path}: {duration:g} s of which --settle {problem.settle_s:g} s are left out '
                f'keeps {max(kept, 0)} steps of {dt:g} s; the metrics need at least '
                f'{MIN_SAMPLES}: lengthen --duration or shorten --settle'
            )
        for corner, x in (('lower', problem.lower), ('upper', problem.upper)):
            try:
                problem.scenario(r, x)
            except SuspensionError as exc:
                raise TuningError(
                    f'{path}: the {corner} bounds ({_assignments(problem, x)}) are refused: '
                    f'{exc}; narrow the bounds'
                ) from None
        start = problem.start_values(r)
        outside = [
            f'{p.label} = {v:g}'
            for p, v in zip(problem.params, start)
            if not p.lower <= v <= p.upper
        ]
        if outside:
            notes.append(
                f'{path}: the starting point is outside the bounds ({", ".join(outside)}); it '
                'is reported, not searched from'
            )
    return notes


def _assignments(problem: TuningProblem, x: Sequence[float]) -> str:
    return ', '.join(f'{p.label} = {v:g}' for p, v in zip(problem.params, x))
