"""Evaluating a population: each variant on each road, as simulate runs it, remembered."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.run_record import CHANNELS
from suspension_ros.core.scenario import load_scenario
from suspension_ros.metrics.ride import full_metrics
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.tuning import evaluate
from suspension_ros.tuning.evaluate import Evaluator, run_outcomes, tail_record
from suspension_ros.tuning.problem import TuningProblem
from suspension_ros.tuning.specs import parse_tuned_param

#: The batch simulator's records equal simulate's to round-off, not bit for bit (docs/batch.md).
ROUND_OFF = 1e-10

CONFIG = Path(__file__).resolve().parents[2] / 'config'
BUMP = CONFIG / 'quarter_car_bump.yaml'
SKYHOOK = ('controller:type:=skyhook', 'duration_s:=1.5')


def _problem(*params: str, roads: tuple[Path, ...] = (BUMP,), **kw: object) -> TuningProblem:
    return TuningProblem(
        roads=roads,
        params=tuple(parse_tuned_param(p) for p in params),
        overrides=SKYHOOK,
        **kw,  # type: ignore[arg-type]
    )


def test_a_population_gives_the_metrics_of_each_variant_on_each_road(tmp_path: Path) -> None:
    second = tmp_path / 'taller_bump.yaml'
    second.write_text(BUMP.read_text().replace('bump_height_m: 0.08', 'bump_height_m: 0.1'))
    problem = _problem(
        'controller:skyhook_gain_n_s_per_m=0:6000',
        'quarter_car_plant:damping_n_s_per_m=200:3000',
        roads=(BUMP, second),
    )
    population = np.array([[1000.0, 500.0], [4000.0, 1500.0], [2500.0, 2500.0]])
    with Evaluator(problem) as evaluator:
        outcomes = evaluator.evaluate(population)
    assert len(outcomes) == 3 and all(len(row) == 2 for row in outcomes)
    for x, row in zip(population, outcomes):
        for road, outcome in zip((BUMP, second), row):
            # The variant is what load_scenario builds with the overrides, run by simulate.
            scenario = load_scenario(
                road,
                overrides=[
                    *SKYHOOK,
                    f'controller:skyhook_gain_n_s_per_m:={float(x[0])!r}',
                    f'quarter_car_plant:damping_n_s_per_m:={float(x[1])!r}',
                ],
                node_params=NODE_PARAMS,
            )
            want = full_metrics(simulate(scenario))
            assert outcome.error is None and outcome.metrics is not None
            assert outcome.metrics['wk_rms_m_s2'] == pytest.approx(
                want['wk_rms_m_s2'], rel=ROUND_OFF
            )
            assert outcome.metrics['max_suspension_travel_m'] == pytest.approx(
                want['max_suspension_travel_m'], rel=ROUND_OFF
            )
            assert 'comfort_category' not in outcome.metrics  # text, not a number
    # Different variants, different runs.
    assert outcomes[0][0].value('wk_rms_m_s2') != outcomes[1][0].value('wk_rms_m_s2')


def test_vectors_seen_before_are_not_run_again(monkeypatch: pytest.MonkeyPatch) -> None:
    problem = _problem('controller:skyhook_gain_n_s_per_m=0:6000')
    batches: list[int] = []
    real = evaluate.run_records

    def counting(scenarios, duration_s):  # type: ignore[no-untyped-def]
        batches.append(len(scenarios))
        return real(scenarios, duration_s)

    monkeypatch.setattr(evaluate, 'run_records', counting)
    with Evaluator(problem) as evaluator:
        first = evaluator.evaluate(np.array([[1000.0], [2000.0], [1000.0]]))
        again = evaluator.evaluate(np.array([[2000.0], [3000.0]]))
    # One batch per road per call, the duplicate and the known vector left out.
    assert batches == [2, 1]
    assert again[0] is first[1]
    assert [p.x.tolist() for p in evaluator.history] == [[1000.0], [2000.0], [3000.0]]
    assert evaluator.simulations == 3


def test_workers_give_the_same_outcomes() -> None:
    problem = _problem('controller:skyhook_gain_n_s_per_m=0:6000')
    population = np.array([[500.0], [1500.0], [2500.0], [3500.0], [4500.0]])
    with Evaluator(problem) as one:
        serial = one.evaluate(population)
    with Evaluator(problem, workers=2) as two:
        parallel = two.evaluate(population)
    # Bit for bit (NaN where both are NaN: the spectral entries of a short run).
    np.testing.assert_equal([r[0].metrics for r in parallel], [r[0].metrics for r in serial])


def test_a_refused_or_diverging_variant_fails_alone() -> None:
    # Tire stiffness 1e10 N/m puts the wheel hop far beyond RK4's limit at 1 ms: the linear
    # tire's run diverges. The other variants of the same batch still run.
    problem = TuningProblem(
        roads=(BUMP,),
        params=(parse_tuned_param('quarter_car_plant:tire_stiffness_n_per_m=1e5:1e10'),),
        overrides=(*SKYHOOK, 'quarter_car_plant:tire_lift_off:=false'),
    )
    with Evaluator(problem) as evaluator:
        outcomes = evaluator.evaluate(np.array([[2e5], [1e10], [3e5]]))
    good, bad, other = (row[0] for row in outcomes)
    assert good.metrics is not None and other.metrics is not None
    assert bad.metrics is None and 'diverged' in (bad.error or '')
    assert np.isnan(bad.value('wk_rms_m_s2'))
    # A value the models refuse (a semi-active damper with c_min above c_max) is not run.
    refused = TuningProblem(
        roads=(BUMP,),
        params=(parse_tuned_param('actuator:c_min_n_s_per_m=0:10000'),),
        overrides=('actuator:type:=semi_active', 'actuator:c_max_n_s_per_m:=3000.0'),
        duration_s=0.5,
    )
    with Evaluator(refused) as evaluator:
        (row,) = evaluator.evaluate(np.array([[5000.0]]))
    assert row[0].metrics is None and 'c_min' in (row[0].error or '')


def test_a_batch_that_raises_is_run_one_by_one(monkeypatch: pytest.MonkeyPatch) -> None:
    # A batch simulator may raise for the whole batch when one variant diverges.
    real = evaluate.run_records

    def all_or_nothing(scenarios, duration_s):  # type: ignore[no-untyped-def]
        if len(scenarios) > 1:
            raise SuspensionError('one of the batch diverged')
        return real(scenarios, duration_s)

    monkeypatch.setattr(evaluate, 'run_records', all_or_nothing)
    scenarios = [
        load_scenario(BUMP, overrides=[*SKYHOOK, f'controller:skyhook_gain_n_s_per_m:={g}'])
        for g in (1000.0, 2000.0)
    ]
    outcomes = run_outcomes(scenarios, None, 0.0)
    assert [o.error for o in outcomes] == [None, None]
    for outcome, scenario in zip(outcomes, scenarios):
        want = full_metrics(simulate(scenario))['wk_rms_m_s2']
        assert outcome.value('wk_rms_m_s2') == pytest.approx(want, rel=ROUND_OFF)


def test_tail_record_leaves_the_start_out() -> None:
    scenario = load_scenario(BUMP, overrides=list(SKYHOOK))
    record = simulate(scenario)
    record.actuator_channels['flow'] = np.arange(len(record), dtype=float)
    tail = tail_record(record, 0.5)
    k = int(round(0.5 / scenario.shared.time_step_s))
    assert len(tail) == len(record) - k and tail.time_s[0] == pytest.approx(0.5)
    for name in CHANNELS:
        assert np.array_equal(getattr(tail, name), getattr(record, name)[k:])
    assert np.array_equal(tail.actuator_channels['flow'], np.arange(k, len(record)))
    assert tail.static_tire_load_n == record.static_tire_load_n
    assert tail_record(record, 0.0) is record


def test_settle_changes_the_metrics_as_the_tail_does() -> None:
    problem = _problem('controller:skyhook_gain_n_s_per_m=0:6000', settle_s=1.2)
    with Evaluator(problem) as evaluator:
        (row,) = evaluator.evaluate(np.array([[3000.0]]))
    scenario = load_scenario(
        BUMP, overrides=[*SKYHOOK, 'controller:skyhook_gain_n_s_per_m:=3000.0']
    )
    want = full_metrics(tail_record(simulate(scenario), 1.2))
    assert row[0].metrics is not None
    assert row[0].metrics['peak_body_acceleration_m_s2'] == pytest.approx(
        want['peak_body_acceleration_m_s2'], rel=ROUND_OFF
    )
