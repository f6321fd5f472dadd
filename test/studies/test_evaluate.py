"""evaluate_chunk: the numbers of simulate + full_metrics, a failing variant fails alone."""

from __future__ import annotations

from pathlib import Path

import pytest

from suspension_ros.core.closed_loop import DivergenceError, simulate
from suspension_ros.core.scenario import load_scenario
from suspension_ros.metrics.ride import full_metrics
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.studies.evaluate import (
    VariantTask,
    evaluate_chunk,
    measure,
    simulate_variants,
)
from suspension_ros.studies.metric_set import DEFAULT_METRICS

#: The batch simulator's records equal simulate's to round-off, not bit for bit (docs/batch.md).
ROUND_OFF = 1e-10

CONFIG = str(Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml')
#: The bump starts at 0.1 s, so that a 0.8 s run sees it; the tire never leaves the road, so a
#: stiff tire makes the loop unstable (RK4 at dt = 1 ms: the 563 Hz tire mode of 1e9 N/m).
SHORT = ('road_generator:start_time_s:=0.1', 'quarter_car_plant:tire_lift_off:=false')
DURATION_S = 0.8


def _direct(overrides: tuple[str, ...]) -> dict[str, object]:
    """The same variant computed the way suspension-sim and suspension-analyze do it."""
    scenario = load_scenario(CONFIG, overrides=overrides, node_params=NODE_PARAMS)
    return full_metrics(simulate(scenario, DURATION_S))


def test_metrics_equal_simulate_and_full_metrics_and_failures_stay_alone() -> None:
    tasks = [
        VariantTask(7, CONFIG, SHORT + ('controller:type:=skyhook',)),
        VariantTask(3, CONFIG, SHORT + ('quarter_car_plant:tire_stiffness_n_per_m:=1.0e9',)),
        VariantTask(5, CONFIG, SHORT + ('quarter_car_plant:sprung_mass_kg:=350.0',)),
        # Refused by the loader's cross-check (a run shorter than one step).
        VariantTask(9, CONFIG, SHORT + ('time_step_s:=0.01', 'duration_s:=0.005')),
    ]
    outcomes = evaluate_chunk(tasks, DEFAULT_METRICS, DURATION_S)
    assert [o.index for o in outcomes] == [7, 3, 5, 9]
    assert [o.ok for o in outcomes] == [True, False, True, False]
    for outcome, task in ((outcomes[0], tasks[0]), (outcomes[2], tasks[2])):
        want = _direct(task.overrides)
        present = [k for k in DEFAULT_METRICS if k in want]
        assert list(outcome.metrics) == present
        for key in present:
            assert outcome.metrics[key] == pytest.approx(want[key], rel=ROUND_OFF), key
            assert type(outcome.metrics[key]) is float
        assert outcome.error == ''
    # The skyhook pushes; the passive variant's actuator does not.
    assert outcomes[0].metrics['rms_actuator_force_n'] > 0.0
    assert outcomes[2].metrics['rms_actuator_force_n'] == 0.0
    assert 'diverged at step' in outcomes[1].error and outcomes[1].metrics == {}
    assert 'shorter than time_step_s' in outcomes[3].error
    assert all('\n' not in o.error for o in outcomes)


def test_air_consumption_only_where_the_actuator_has_a_flow() -> None:
    scenario = load_scenario(CONFIG, overrides=SHORT, node_params=NODE_PARAMS)
    metrics = measure(simulate(scenario, DURATION_S), ('air_consumed_kg', 'wk_rms_m_s2'))
    assert list(metrics) == ['wk_rms_m_s2']


def test_simulate_variants_returns_the_error_in_place() -> None:
    good = load_scenario(CONFIG, overrides=SHORT, node_params=NODE_PARAMS)
    bad = load_scenario(
        CONFIG,
        overrides=SHORT + ('quarter_car_plant:tire_stiffness_n_per_m:=1.0e9',),
        node_params=NODE_PARAMS,
    )
    first, second, third = simulate_variants([good, bad, good], DURATION_S)
    assert isinstance(second, DivergenceError)
    assert not isinstance(first, Exception) and not isinstance(third, Exception)
    assert len(first) == len(third) == round(DURATION_S / 0.001)
    assert list(first.body_acceleration_m_s2) == pytest.approx(
        list(third.body_acceleration_m_s2), abs=0
    )
