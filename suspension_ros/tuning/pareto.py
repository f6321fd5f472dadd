"""The comfort / road-holding Pareto front: the non-dominated set of every point evaluated.

The two axes are the tuning's objective (comfort by default: the Wk-weighted a_w) and a
road-holding metric (``dynamic_tire_load_ratio`` by default), both aggregated over the roads as
the objective is, both minimised. The front is the **non-dominated set of all evaluated feasible
points**: the global search's generations, the polish's points, and a space-filling sample of
the bounds (:func:`sample_bounds`, a seeded Latin hypercube run as one population) so that the
front spans the whole trade-off and not only the neighbourhood of the optimum the search
converged to. It costs no optimisation per point of the front (a weighted-sum or
epsilon-constraint sweep costs one each) and, unlike a weighted sum, it finds non-convex parts
of the front too; its resolution is that of the points evaluated.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.stats import qmc

from suspension_ros.metrics.registry import LOWER, METRICS
from suspension_ros.tuning.evaluate import EvaluatedPoint, Evaluator
from suspension_ros.tuning.objective import aggregate, metric_matrix, objective_values
from suspension_ros.tuning.optimise import is_feasible
from suspension_ros.tuning.problem import TuningProblem
from suspension_ros.tuning.specs import TuningError

__all__ = [
    'DEFAULT_ROAD_HOLDING',
    'ParetoPoint',
    'check_road_holding_key',
    'non_dominated',
    'pareto_points',
    'sample_bounds',
    'write_pareto_csv',
]

#: The default road-holding axis: RMS dynamic tire load over the static load.
DEFAULT_ROAD_HOLDING = 'dynamic_tire_load_ratio'


@dataclass(frozen=True)
class ParetoPoint:
    """One evaluated point on the two axes.

    Attributes
    ----------
    x : ndarray, shape (N,)
        Its parameter values.
    objective : float
        The objective (comfort axis).
    road_holding : float
        The road-holding metric, aggregated over the roads.
    feasible : bool
        Whether it meets every constraint on every road.
    on_front : bool
        Whether it is on the front (feasible and no feasible point is at least as good on both
        axes and better on one).
    """

    x: np.ndarray
    objective: float
    road_holding: float
    feasible: bool
    on_front: bool


def check_road_holding_key(key: str) -> str:
    """The road-holding axis' metric key, checked: a numeric registry key where lower is better.

    Raises
    ------
    TuningError
        Unknown key, or one where lower is not better.
    """
    entry = METRICS.get(key)
    if entry is None or entry.direction != LOWER:
        raise TuningError(
            f'--pareto-road-holding {key!r}: need a metric where lower is better, such as '
            'dynamic_tire_load_ratio or rms_dynamic_tire_load_n (suspension_ros/metrics/'
            'registry.py)'
        )
    return key


def non_dominated(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Mask (K,) of the points (a_i, b_i) no other point dominates, both axes minimised.

    q dominates p when q is no worse on both axes and better on one; equal points do not
    dominate each other. Non-finite points are never on the front.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    mask = np.zeros(a.shape, dtype=bool)
    ok = np.flatnonzero(np.isfinite(a) & np.isfinite(b))
    order = ok[np.lexsort((b[ok], a[ok]))]  # by a, then b
    best_b = math.inf
    i = 0
    while i < order.size:
        j = i
        while j < order.size and a[order[j]] == a[order[i]]:
            j += 1
        group = order[i:j]
        low = b[group[0]]  # the group's smallest b (sorted)
        if low < best_b:
            mask[group[b[group] == low]] = True
            best_b = low
        i = j
    return mask


def sample_bounds(problem: TuningProblem, evaluator: Evaluator, count: int, seed: int) -> None:
    """Evaluate ``count`` points of a seeded Latin hypercube over the bounds, as one population."""
    if count <= 0:
        return
    unit = qmc.LatinHypercube(d=len(problem.params), rng=np.random.default_rng(seed)).random(count)
    evaluator.evaluate(qmc.scale(unit, problem.lower, problem.upper))


def pareto_points(
    problem: TuningProblem, history: Sequence[EvaluatedPoint], road_holding_key: str
) -> list[ParetoPoint]:
    """Every evaluated point on the two axes, the front marked, sorted by objective."""
    if not history:
        return []
    outcomes = [p.outcomes for p in history]
    objective = objective_values(problem, outcomes)
    road = aggregate(metric_matrix(outcomes, road_holding_key), problem.aggregate)
    ok = np.array([is_feasible(problem, o) for o in outcomes], dtype=bool)
    front = np.zeros(len(history), dtype=bool)
    idx = np.flatnonzero(ok)
    front[idx] = non_dominated(objective[idx], road[idx])
    points = [
        ParetoPoint(p.x, float(f), float(r), bool(k), bool(on))
        for p, f, r, k, on in zip(history, objective, road, ok, front)
    ]
    return sorted(points, key=lambda p: (p.objective, p.road_holding))


def write_pareto_csv(
    path: Path, problem: TuningProblem, points: Sequence[ParetoPoint], road_holding_key: str
) -> None:
    """One row per evaluated point: the parameters, both axes, feasible and on_front (true/false).

    Columns: ``node:name`` of each parameter, ``objective``, the road-holding key, ``feasible``,
    ``on_front``; sorted by objective.
    """
    with path.open('w', newline='') as fh:
        writer = csv.writer(fh)
        writer.writerow(
            [p.label for p in problem.params]
            + ['objective', road_holding_key, 'feasible', 'on_front']
        )
        for pt in points:
            writer.writerow(
                [repr(float(v)) for v in pt.x]
                + [repr(pt.objective), repr(pt.road_holding)]
                + [str(pt.feasible).lower(), str(pt.on_front).lower()]
            )
