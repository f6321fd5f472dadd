"""From the runs' metrics to the numbers the optimisers see: objective and constraint values.

For a population of S vectors on R roads (outcomes S x R, :mod:`~suspension_ros.tuning.evaluate`):

- the **objective** of a vector is the aggregate over the roads (mean, or max: the worst road) of
  its per-road objective, the weighted sum of the objective's metrics on that road;
- the **constraints** are one value per constraint and road (C R of them), each divided by its
  scale (:attr:`~suspension_ros.tuning.specs.Constraint.scale`, the bound's magnitude), so a
  violation is relative to the bound whatever the metric's unit: the form of
  :class:`scipy.optimize.NonlinearConstraint` (``lb <= g(x) <= ub``), per road because a
  constraint must hold on every road and the per-road values are smooth where their max is not.

A vector whose run failed on some road (refused by the models, diverged) has objective +inf and
every constraint of that road violated by :data:`FAILED_VIOLATION`, so the search ranks it last.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from suspension_ros.tuning.evaluate import Outcome
from suspension_ros.tuning.problem import TuningProblem
from suspension_ros.tuning.specs import Constraint

__all__ = [
    'FAILED_VIOLATION',
    'aggregate',
    'constraint_bounds',
    'constraint_values',
    'metric_matrix',
    'objective_values',
    'per_road_objective',
]

#: The scaled violation given to a constraint of a failed run: far beyond any real one.
FAILED_VIOLATION = 1e9


def metric_matrix(outcomes: Sequence[Sequence[Outcome]], key: str) -> np.ndarray:
    """Metric ``key`` of each vector on each road, shape (S, R); NaN where it has no value.

    No vector gives shape (0, 0).
    """
    roads = len(outcomes[0]) if len(outcomes) else 0
    values = [[o.value(key) for o in row] for row in outcomes]
    return np.array(values, dtype=float).reshape(len(outcomes), roads)


def aggregate(values: np.ndarray, how: str) -> np.ndarray:
    """Per-road values (S, R) to one per vector (S,): ``'mean'`` or ``'max'`` over the roads.

    A NaN on any road gives NaN.
    """
    if how == 'mean':
        return np.mean(values, axis=1)
    if how == 'max':
        return np.max(values, axis=1)
    raise ValueError(f'aggregate {how!r}: expected mean or max')


def per_road_objective(
    problem: TuningProblem, outcomes: Sequence[Sequence[Outcome]]
) -> np.ndarray:
    """The weighted sum of the objective's metrics per vector and road, (S, R); NaN if failed."""
    total = np.zeros((len(outcomes), len(problem.roads)))
    if not len(outcomes):  # the global search asks for none when no member is feasible
        return total
    for term in problem.objective:
        total += term.weight * metric_matrix(outcomes, term.key)
    return total


def objective_values(problem: TuningProblem, outcomes: Sequence[Sequence[Outcome]]) -> np.ndarray:
    """The objective of each vector (S,): the aggregate of :func:`per_road_objective`.

    +inf for a vector whose run failed on some road.
    """
    values = aggregate(per_road_objective(problem, outcomes), problem.aggregate)
    return np.where(np.isnan(values), math.inf, values)


def constraint_bounds(problem: TuningProblem) -> tuple[np.ndarray, np.ndarray]:
    """(lb, ub) of the scaled constraint values, each (C R,), constraint-major, road-minor."""
    lower, upper = [], []
    for c in problem.constraints:
        bound = c.bound / c.scale
        lo, hi = (-math.inf, bound) if c.op == '<=' else (bound, math.inf)
        lower += [lo] * len(problem.roads)
        upper += [hi] * len(problem.roads)
    return np.array(lower), np.array(upper)


def _scaled(c: Constraint, values: np.ndarray) -> np.ndarray:
    scaled = values / c.scale
    failed = c.bound / c.scale + (FAILED_VIOLATION if c.op == '<=' else -FAILED_VIOLATION)
    return np.where(np.isnan(scaled), failed, scaled)


def constraint_values(problem: TuningProblem, outcomes: Sequence[Sequence[Outcome]]) -> np.ndarray:
    """The scaled constraint values of each vector, shape (S, C R).

    In the order of :func:`constraint_bounds`; a failed run's are violated by
    :data:`FAILED_VIOLATION`.
    """
    columns = [_scaled(c, metric_matrix(outcomes, c.key)) for c in problem.constraints]
    if not columns or not len(outcomes):
        return np.zeros((len(outcomes), len(problem.constraints) * len(problem.roads)))
    return np.concatenate(columns, axis=1)
