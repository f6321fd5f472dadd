"""The Pareto front: the non-dominated set, against a brute-force check; CSV and PNG."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from suspension_ros.tuning.evaluate import EvaluatedPoint, Evaluator, Outcome
from suspension_ros.tuning.pareto import (
    check_road_holding_key,
    non_dominated,
    pareto_points,
    sample_bounds,
    write_pareto_csv,
)
from suspension_ros.tuning.pareto_plot import write_pareto_plot
from suspension_ros.tuning.problem import TuningProblem
from suspension_ros.tuning.specs import TuningError, parse_constraint, parse_tuned_param

CONFIG = Path(__file__).resolve().parents[2] / 'config'


def _brute_force(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    k = len(a)
    out = np.zeros(k, dtype=bool)
    for i in range(k):
        if not (np.isfinite(a[i]) and np.isfinite(b[i])):
            continue
        dominated = any(
            a[j] <= a[i] and b[j] <= b[i] and (a[j] < a[i] or b[j] < b[i])
            for j in range(k)
            if j != i and np.isfinite(a[j]) and np.isfinite(b[j])
        )
        out[i] = not dominated
    return out


@pytest.mark.parametrize('seed', range(5))
def test_non_dominated_equals_the_definition(seed: int) -> None:
    rng = np.random.default_rng(seed)
    # Coarse values, so that ties on one axis and duplicate points occur.
    a = rng.integers(0, 12, 80).astype(float)
    b = rng.integers(0, 12, 80).astype(float)
    a[:3] = np.nan
    b[5] = np.inf
    assert np.array_equal(non_dominated(a, b), _brute_force(a, b))


def test_a_convex_and_a_concave_front_are_found_whole() -> None:
    t = np.linspace(0.0, 1.0, 21)
    for b_front in (1.0 - np.sqrt(t), 1.0 - t**2):  # convex, then concave
        a = np.concatenate([t, t + 0.1])
        b = np.concatenate([b_front, b_front + 0.1])  # the second set is dominated
        mask = non_dominated(a, b)
        assert mask[:21].all() and not mask[21:].any()


def _problem(tmp_path: Path) -> TuningProblem:
    return TuningProblem(
        roads=(CONFIG / 'quarter_car_bump.yaml',),
        params=(parse_tuned_param('controller:skyhook_gain_n_s_per_m=0:6000'),),
        constraints=(parse_constraint('max_suspension_travel_m<=0.1'),),
        overrides=('controller:type:=skyhook', 'duration_s:=1.0'),
    )


def test_points_csv_and_plot(tmp_path: Path) -> None:
    problem = _problem(tmp_path)

    def point(x: float, a_w: float, ratio: float, travel: float) -> EvaluatedPoint:
        metrics = {
            'wk_rms_m_s2': a_w,
            'dynamic_tire_load_ratio': ratio,
            'max_suspension_travel_m': travel,
        }
        return EvaluatedPoint(np.array([x]), (Outcome(metrics),))

    history = [
        point(1.0, 1.0, 0.30, 0.05),
        point(2.0, 0.9, 0.35, 0.05),
        point(3.0, 0.8, 0.50, 0.20),  # best comfort but infeasible: not on the front
        point(4.0, 1.1, 0.40, 0.05),  # dominated by the first
        EvaluatedPoint(np.array([5.0]), (Outcome(None, 'diverged'),)),
    ]
    points = pareto_points(problem, history, 'dynamic_tire_load_ratio')
    by_x = {float(p.x[0]): p for p in points}
    assert [by_x[x].on_front for x in (1.0, 2.0, 3.0, 4.0, 5.0)] == [
        True,
        True,
        False,
        False,
        False,
    ]
    assert not by_x[3.0].feasible and not by_x[5.0].feasible
    assert [p.objective for p in points][:4] == [0.8, 0.9, 1.0, 1.1]
    path = tmp_path / 'pareto.csv'
    write_pareto_csv(path, problem, points, 'dynamic_tire_load_ratio')
    with path.open(newline='') as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == [
        'controller:skyhook_gain_n_s_per_m',
        'objective',
        'dynamic_tire_load_ratio',
        'feasible',
        'on_front',
    ]
    assert [(r['controller:skyhook_gain_n_s_per_m'], r['on_front']) for r in rows[:3]] == [
        ('3.0', 'false'),
        ('2.0', 'true'),
        ('1.0', 'true'),
    ]
    png = tmp_path / 'pareto.png'
    write_pareto_plot(
        png, points, 'wk rms [m/s^2]', 'dynamic_tire_load_ratio', {'tuned': (0.9, 0.35)}, 't'
    )
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_the_sample_covers_the_bounds_as_one_population(tmp_path: Path) -> None:
    problem = _problem(tmp_path)
    with Evaluator(problem) as evaluator:
        sample_bounds(problem, evaluator, 6, seed=3)
    xs = np.sort([p.x[0] for p in evaluator.history])
    # A Latin hypercube: one point in each sixth of the range.
    assert np.array_equal(np.floor(xs / 1000.0), np.arange(6))


def test_the_road_holding_axis_must_be_lower_is_better() -> None:
    assert check_road_holding_key('rms_dynamic_tire_load_n') == 'rms_dynamic_tire_load_n'
    for key in ('min_tire_load_n', 'no_such_metric'):
        with pytest.raises(TuningError, match='lower is better'):
            check_road_holding_key(key)
