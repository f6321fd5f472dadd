"""Objective and constraint values from the outcomes: weighted sums, aggregates, failed runs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from suspension_ros.tuning.evaluate import Outcome
from suspension_ros.tuning.objective import (
    FAILED_VIOLATION,
    aggregate,
    constraint_bounds,
    constraint_values,
    objective_values,
    per_road_objective,
)
from suspension_ros.tuning.optimise import is_feasible, total_violation
from suspension_ros.tuning.problem import TuningProblem
from suspension_ros.tuning.specs import parse_constraint, parse_objective_term, parse_tuned_param


def _problem(how: str = 'mean', constraints: tuple[str, ...] = ()) -> TuningProblem:
    return TuningProblem(
        roads=(Path('a.yaml'), Path('b.yaml')),
        params=(parse_tuned_param('controller:skyhook_gain_n_s_per_m=0:6000'),),
        objective=(
            parse_objective_term('wk_rms_m_s2'),
            parse_objective_term('2*dynamic_tire_load_ratio'),
        ),
        aggregate=how,
        constraints=tuple(parse_constraint(c) for c in constraints),
    )


def _run(a_w: float, ratio: float, travel: float = 0.05) -> Outcome:
    return Outcome(
        {'wk_rms_m_s2': a_w, 'dynamic_tire_load_ratio': ratio, 'max_suspension_travel_m': travel}
    )


FAILED = Outcome(None, 'diverged')


def test_the_objective_is_the_aggregate_of_the_per_road_weighted_sums() -> None:
    outcomes = [(_run(1.0, 0.2), _run(2.0, 0.1)), (_run(1.5, 0.3), _run(1.0, 0.4))]
    per_road = per_road_objective(_problem(), outcomes)
    assert per_road == pytest.approx(np.array([[1.4, 2.2], [2.1, 1.8]]))
    assert objective_values(_problem('mean'), outcomes) == pytest.approx([1.8, 1.95])
    # max: the worst road of each vector's own sum, not the sum of each metric's worst.
    assert objective_values(_problem('max'), outcomes) == pytest.approx([2.2, 2.1])


def test_a_failed_run_has_an_infinite_objective() -> None:
    values = objective_values(_problem(), [(_run(1.0, 0.2), FAILED)])
    assert values[0] == math.inf


def test_aggregate_refuses_an_unknown_rule() -> None:
    with pytest.raises(ValueError, match='mean or max'):
        aggregate(np.ones((1, 2)), 'median')


def test_constraints_are_scaled_per_road_and_failed_runs_violate_them() -> None:
    problem = _problem(
        constraints=('max_suspension_travel_m<=0.08', 'dynamic_tire_load_ratio>=0.1')
    )
    lb, ub = constraint_bounds(problem)
    # Constraint-major, road-minor; each divided by its bound.
    assert ub[:2] == pytest.approx([1.0, 1.0]) and np.all(np.isinf(lb[:2]))
    assert lb[2:] == pytest.approx([1.0, 1.0]) and np.all(np.isinf(ub[2:]))
    outcomes = [(_run(1.0, 0.2, 0.04), _run(1.0, 0.05, 0.1)), (_run(1.0, 0.2), FAILED)]
    g = constraint_values(problem, outcomes)
    assert g[0] == pytest.approx([0.5, 1.25, 2.0, 0.5])
    assert g[1, 1] == pytest.approx(1.0 + FAILED_VIOLATION)
    assert g[1, 3] == pytest.approx(1.0 - FAILED_VIOLATION)
    # Violations: road b's travel by 25 %, its ratio by 50 %.
    assert total_violation(problem, outcomes[0]) == pytest.approx(0.75)
    assert not is_feasible(problem, outcomes[0])
    assert is_feasible(problem, (_run(1.0, 0.2, 0.08), _run(1.0, 0.1, 0.0)))
    assert not is_feasible(problem, outcomes[1])


def test_feasibility_allows_the_polish_its_tolerance_on_an_active_bound() -> None:
    problem = _problem(constraints=('max_suspension_travel_m<=0.08',))
    at_bound = (_run(1.0, 0.2, 0.08 * (1 + 1e-8)), _run(1.0, 0.2, 0.05))
    beyond = (_run(1.0, 0.2, 0.08 * (1 + 1e-4)), _run(1.0, 0.2, 0.05))
    assert is_feasible(problem, at_bound) and not is_feasible(problem, beyond)
