"""``suspension-benchmark --offline``: its references and integrators compute the right thing.

No timed assertion: the integrators are checked against each other and against the offline loop
(errors, not times), and the report for its rows and targets. Short runs with the bump moved to
0.05 s so that it is inside them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from suspension_ros.benchmarking import offline_loop
from suspension_ros.benchmarking.offline_loop import (
    COMPILED_ROW,
    PYTHON_ROW,
    bare_rk4,
    format_offline,
    load_problem,
    relative_error,
    rk4_loop,
    run_offline,
    solve_ivp_loop,
    textbook_rk4,
)
from suspension_ros.cli.benchmark import main
from suspension_ros.core.offline.compiled import compiled_kernels

CONFIG = Path(__file__).resolve().parents[2] / 'config'
BUMP = CONFIG / 'quarter_car_bump.yaml'
EARLY = ('road_generator:start_time_s:=0.05',)
DURATION = 0.6


def states(record: object) -> np.ndarray:
    return np.column_stack(
        [
            record.sprung_position_m,  # type: ignore[attr-defined]
            record.sprung_velocity_m_s,  # type: ignore[attr-defined]
            record.unsprung_position_m,  # type: ignore[attr-defined]
            record.unsprung_velocity_m_s,  # type: ignore[attr-defined]
        ]
    )


@pytest.mark.parametrize('controller', ['passive', 'skyhook'])
def test_the_reference_is_converged_and_the_loop_is_rk4_of_it(controller: str) -> None:
    overrides = (*EARLY, f'controller:type:={controller}')
    problem, record = load_problem(BUMP, DURATION, overrides)
    reference = rk4_loop(problem, 16)
    finer = rk4_loop(problem, 32)
    assert relative_error(reference, finer) < 1e-12  # converged far below the loop's error
    ours = relative_error(states(record), reference)
    # RK4 at dt: fourth order, ~1e-7 of the peak on the 8 Hz wheel hop at 1 ms; nowhere near 0.
    assert 1e-10 < ours < 1e-6
    # RK4 at dt written here (the law and the actuator at the samples of its own state) is the
    # loop's integration: the same to round-off.
    assert relative_error(rk4_loop(problem, 1), states(record)) < 1e-12
    assert np.ptp(record.sprung_position_m) > 0.01


def test_the_floors_integrate_the_plant_as_the_loop_does() -> None:
    problem, record = load_problem(BUMP, DURATION, ('controller:type:=skyhook', *EARLY))
    held = (problem.heights, problem.rates, record.actuator_force_n.tolist())
    ours = states(record)
    for floor in (bare_rk4, textbook_rk4):
        assert relative_error(np.array(floor(problem.plant, problem.dt_s, held)).T, ours) < 1e-12


def test_solve_ivp_restarted_where_the_inputs_change_solves_the_same_loop() -> None:
    problem, _ = load_problem(BUMP, DURATION, EARLY)
    reference = rk4_loop(problem, 16)
    peak = np.abs(reference).max(axis=0)
    merged = solve_ivp_loop(problem, 'RK45', 1e-10, 1e-10 * peak, merge=True)
    every = solve_ivp_loop(problem, 'RK45', 1e-10, 1e-10 * peak, merge=False)
    assert relative_error(merged, reference) < 1e-8
    assert relative_error(every, reference) < 1e-8
    # Loose tolerances: the merged run follows them, the per-step one cannot be that coarse.
    loose = solve_ivp_loop(problem, 'RK45', 1e-3, 1e-3 * peak, merge=True)
    assert relative_error(loose, reference) > 1e-5


def test_a_general_path_scenario_is_refused_with_its_reason() -> None:
    with pytest.raises(ValueError, match='not a scenario of the fast path.*nonlinear'):
        load_problem(CONFIG / 'nonlinear_elements.yaml', DURATION)


def test_run_offline_rows_errors_and_targets() -> None:
    results = run_offline(
        BUMP, DURATION, repeats=1, slow_repeats=1, overrides=EARLY, methods=('RK45',)
    )
    rows = {r['label']: r for r in results['rows']}
    fast = rows[PYTHON_ROW]
    assert fast['ours_faster'] == 1.0
    if compiled_kernels() is None:  # numba missing: no compiled row, nothing compared with it
        assert COMPILED_ROW not in rows
        assert all(r['compiled_faster'] is None for r in results['rows'])
        return
    # The compiled row gives the same floats.
    jit = rows[COMPILED_ROW]
    assert jit['compiled_faster'] == 1.0 and jit['error'] == fast['error']
    assert 'first use in this process' in jit['note']
    # The general path gives the same floats, the floors the same RK4.
    assert rows['simulate, general path (ClosedLoop.step)']['error'] == fast['error']
    for label in (
        'bare float RK4 loop, plant only (floor)',
        'textbook float RK4 loop, plant only',
    ):
        assert rows[label]['error'] == pytest.approx(fast['error'], rel=1e-3)
    # The merged solve_ivp was tuned to be no more accurate than ours (passive: it can merge).
    merged = rows['solve_ivp, restarted where the inputs change']
    assert merged['error'] >= fast['error']
    for r in results['rows']:
        assert r['seconds'] > 0.0 and r['x_real_time'] > 0.0 and r['runs'] >= 1
        assert r['ours_faster'] == pytest.approx(r['seconds'] / fast['seconds'])
        assert r['compiled_faster'] == pytest.approx(r['seconds'] / jit['seconds'])
    text = format_offline(results, markdown=True)
    assert text.count('target') == 6
    assert '| configuration | x slower than Python kernels | x slower than compiled |' in text


def test_a_feedback_law_has_no_merged_solve_ivp() -> None:
    results = run_offline(
        BUMP, 0.2, repeats=1, slow_repeats=1, overrides=(*EARLY, 'controller:type:=lqr')
    )
    labels = [r['label'] for r in results['rows']]
    assert 'solve_ivp, restarted at every step' in labels
    assert not any('where the inputs change' in label for label in labels)


def test_the_command_line_flag(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = tmp_path / 'short.yaml'
    scenario.write_text(BUMP.read_text().replace('start_time_s: 1.0 ', 'start_time_s: 0.05'))
    monkeypatch.setattr(offline_loop, 'REPEATS', 1)
    monkeypatch.setattr(offline_loop, 'SLOW_REPEATS', 1)
    monkeypatch.setattr(offline_loop, 'METHODS', ('RK45',))
    argv = ['--offline', '--duration', '0.3', '--scenario', str(scenario), '--json']
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc['steps'] == 300 and doc['header'].startswith('suspension-benchmark --offline')
    assert main(['--offline', '--scenario', str(CONFIG / 'nonlinear_elements.yaml')]) == 2
    assert 'not a scenario of the fast path' in capsys.readouterr().err
