"""suspension-tune: the report, the overlay, the Pareto files, the exit codes, one-line errors."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from suspension_ros.cli import sim
from suspension_ros.cli.tune import CSV_NAME, PNG_NAME, main
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.scenario import load_scenario
from suspension_ros.metrics.ride import full_metrics
from suspension_ros.node_params import NODE_PARAMS

#: The batch simulator's records equal simulate's to round-off, not bit for bit (docs/batch.md).
ROUND_OFF = 1e-10

ROOT = Path(__file__).resolve().parents[2]
BUMP = ROOT / 'config' / 'quarter_car_bump.yaml'
GAIN = '--param=controller:skyhook_gain_n_s_per_m=0:6000'
#: A short skyhook run and a small search: the command's plumbing, not the optimum (that is
#: test/tuning/test_known_optimum.py).
SMALL = [
    str(BUMP),
    '--set',
    'controller:type:=skyhook',
    '--set',
    'duration_s:=1.5',
    GAIN,
    '--popsize',
    '3',
    '--maxiter',
    '2',
    '--quiet',
]


def test_tunes_prints_writes_the_overlay_and_the_front(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    overlay, front = tmp_path / 'tuned.yaml', tmp_path / 'front'
    code = main(
        [
            *SMALL,
            '--constraint=max_suspension_travel_m<=0.1',
            '--out',
            str(overlay),
            '--pareto',
            str(front),
            '--pareto-samples',
            '4',
        ]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    text = captured.out
    for words in (
        'objective: wk_rms_m_s2',
        'controller:skyhook_gain_n_s_per_m  [0, 6000] N*s/m',
        'max_suspension_travel_m<=0.1 (quarter_car_bump.yaml)',
        'every constraint on every road: passive meets, start meets, tuned meets',
        'passive (baseline)',
        f'overlay: {overlay}',
    ):
        assert words in text, words
    # The start is the scenario's gain with the --set type; passive is the same car passive.
    assert '3000' in text
    # The --set overrides are not in the overlay, and the user is told.
    assert 'give those too' in captured.err
    scenario = load_scenario(
        [BUMP, overlay],
        overrides=['controller:type:=skyhook', 'duration_s:=1.5'],
        node_params=NODE_PARAMS,
    )
    gain = scenario.controller.skyhook_gain_n_s_per_m
    assert 0.0 <= gain <= 6000.0 and gain != 3000.0
    # The printed tuned a_w is that of the overlay's run.
    a_w = full_metrics(simulate(scenario))['wk_rms_m_s2']
    assert f'{a_w:.4g}' in text
    with (front / CSV_NAME).open(newline='') as fh:
        rows = list(csv.DictReader(fh))
    assert any(r['on_front'] == 'true' for r in rows) and len(rows) >= 4
    assert (front / PNG_NAME).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_json_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    overlay = tmp_path / 'tuned.yaml'
    assert main([*SMALL, '--json', '--out', str(overlay), '--no-polish']) == 0
    doc = json.loads(capsys.readouterr().out)
    (param,) = doc['parameters']
    assert (param['node'], param['name'], param['start']) == (
        'controller',
        'skyhook_gain_n_s_per_m',
        3000.0,
    )
    tuned = load_scenario([BUMP, overlay], node_params=NODE_PARAMS)
    assert tuned.controller.skyhook_gain_n_s_per_m == param['tuned']
    assert doc['search']['polish']['ran'] is False
    runs = doc['runs']
    assert runs['tuned']['objective'] <= runs['start']['objective']
    assert (
        runs['tuned']['objective']
        == runs['tuned']['per_road']['quarter_car_bump.yaml']['wk_rms_m_s2']
    )
    # Spectral metrics of a 1.5 s run are NaN: null in the JSON.
    assert (
        runs['passive']['per_road']['quarter_car_bump.yaml']['body_transmissibility_peak'] is None
    )
    assert doc['overlay'] == str(overlay)


def test_no_feasible_point_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    args = [*SMALL, '--constraint', 'max_suspension_travel_m<=0.0001', '--no-polish']
    assert main(args) == 1
    out = capsys.readouterr().out
    assert 'VIOLATED' in out and 'no point met every constraint' in out
    assert 'constraints (NOT met by any point evaluated)' in out


@pytest.mark.parametrize(
    ('args', 'words'),
    [
        ([str(BUMP), '--param', 'controller:skyhook_gain'], 'expected NODE:NAME=LOWER:UPPER'),
        ([str(BUMP), '--param', 'controller:sky_damping_n_s_per_m=0:6000'], 'did you mean'),
        ([str(BUMP)], 'no parameter to tune'),
        ([str(ROOT / 'config' / 'full_car_bump.yaml'), GAIN], 'a whole vehicle'),
        ([str(ROOT / 'config' / 'nothing.yaml'), GAIN], 'no such file'),
        ([str(BUMP), GAIN, '--constraint', 'rms_dynamic_tire_load_ratio<=0.3'], 'did you mean'),
        ([str(BUMP), GAIN, '--objective', 'min_tire_load_n'], 'negative weight'),
        ([str(BUMP), GAIN, '--settle', '5.0'], 'lengthen --duration or shorten --settle'),
        ([str(BUMP), GAIN, '--workers', '0'], '--workers 0: must be at least 1'),
        ([str(BUMP), GAIN, '--pareto', 'x', '--pareto-road-holding', 'min_tire_load_n'], 'lower'),
        (
            [
                str(BUMP),
                '--set',
                'actuator:type:=semi_active',
                '--param',
                'actuator:c_min_n_s_per_m=0:10000',
            ],
            'the upper bounds (actuator:c_min_n_s_per_m = 10000) are refused',
        ),
        (
            [*SMALL, '--constraint', 'body_transmissibility_peak<=2'],
            'body_transmissibility_peak has no value for this run',
        ),
    ],
)
def test_a_bad_request_is_one_line_and_exit_2(
    args: list[str], words: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith('suspension-tune: ') and '\n' not in err
    assert words in err


def test_the_command_is_installed_by_setup_py() -> None:
    assert "'suspension-tune = suspension_ros.cli.tune:main'" in (ROOT / 'setup.py').read_text()


def test_the_passive_reference_takes_its_own_overrides(capsys: pytest.CaptureFixture[str]) -> None:
    change = 'quarter_car_plant:damping_n_s_per_m:=2000.0'
    assert main([*SMALL, '--json', '--no-polish', '--maxiter', '0', '--passive-set', change]) == 0
    doc = json.loads(capsys.readouterr().out)
    passive = load_scenario(
        BUMP,
        overrides=[
            'controller:type:=skyhook',
            'duration_s:=1.5',
            'controller:type:=passive',
            change,
        ],
    )
    want = full_metrics(simulate(passive))['wk_rms_m_s2']
    assert doc['runs']['passive']['per_road']['quarter_car_bump.yaml'][
        'wk_rms_m_s2'
    ] == pytest.approx(want, rel=ROUND_OFF)
    # The start keeps the scenario's damper.
    start = doc['runs']['start']['per_road']['quarter_car_bump.yaml']['wk_rms_m_s2']
    assert start != want


def test_a_result_on_a_bound_and_a_start_outside_are_reported(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # More skyhook gain always helps over the bump in [0, 100] N*s/m: the optimum is the bound.
    # The scenario's 3000 N*s/m lies outside the bounds: reported, not searched from.
    args = [a if a != GAIN else '--param=controller:skyhook_gain_n_s_per_m=0:100' for a in SMALL]
    assert main(args) == 0
    captured = capsys.readouterr()
    assert 'skyhook_gain_n_s_per_m = 100 is on its upper bound' in captured.out
    assert 'the starting point is outside the bounds' in captured.err
    assert 'suspension-sim' in captured.out and '-p controller:type:=skyhook' in captured.out


def test_a_parameter_the_controller_does_not_use_is_noted(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # The scenario's controller is passive: its skyhook gain changes nothing.
    args = [str(BUMP), '--set', 'duration_s:=1.0', GAIN, '--popsize', '3', '--maxiter', '1']
    assert main([*args, '--no-polish', '--quiet']) == 0
    assert 'the tuned parameters change nothing here' in capsys.readouterr().out


@pytest.mark.parametrize('tool', ['suspension-tune', 'suspension-sim'])
def test_a_bad_kernel_choice_is_one_line_and_exit_2(
    tool: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv('SUSPENSION_ROS_NUMBA', 'sometimes')
    run = main if tool == 'suspension-tune' else sim.main
    assert run(SMALL if tool == 'suspension-tune' else [SMALL[0]]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f'{tool}: ') and '\n' not in err
    assert "SUSPENSION_ROS_NUMBA='sometimes': expected one of auto, 1, 0" in err
