"""suspension-sim: JSON metrics, a bag plain rosbags reads, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from suspension_ros.cli.sim import main
from suspension_ros.core.names import LOOP_TOPICS
from suspension_ros.core.run_record import CHANNELS

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml'


def test_json_metrics_and_skyhook_override(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(CONFIG), '--json', '--duration', '3.0']) == 0
    passive = json.loads(capsys.readouterr().out)
    assert passive['controller'] == 'passive' and passive['steps'] == 3000
    assert (
        main([str(CONFIG), '--json', '--duration', '3.0', '-p', 'controller:type:=skyhook']) == 0
    )
    skyhook = json.loads(capsys.readouterr().out)
    assert skyhook['controller'] == 'skyhook'
    # Skyhook damps the body against the sky: less body acceleration over the bump.
    assert (
        skyhook['metrics']['rms_body_acceleration_m_s2']
        < passive['metrics']['rms_body_acceleration_m_s2']
    )
    assert passive['metrics']['rms_actuator_force_n'] == 0.0


def test_bag_is_read_by_plain_rosbags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / 'run'
    assert main([str(CONFIG), '--duration', '0.5', '--bag', str(bag)]) == 0
    assert f'bag: {bag}' in capsys.readouterr().out
    with AnyReader([bag]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        counts = {c.topic: c.msgcount for c in reader.connections}
        stamps = [
            reader.deserialize(raw, c.msgtype).header.stamp
            for c, _, raw in reader.messages()
            if c.topic == '/plant/state'
        ]
    assert topics == {'/' + t.name: t.msgtype for t in LOOP_TOPICS}
    assert set(counts.values()) == {500}
    assert [s.sec * 10**9 + s.nanosec for s in stamps] == [k * 1_000_000 for k in range(500)]


@pytest.mark.parametrize('frame', [None, 'imu_link'])
def test_bag_imu_frame_follows_the_plant_parameter(tmp_path: Path, frame: str | None) -> None:
    bag = tmp_path / 'run'
    override = [] if frame is None else ['-p', f'quarter_car_plant:imu_frame_id:={frame}']
    assert main([str(CONFIG), '--duration', '0.01', '--bag', str(bag), *override]) == 0
    with AnyReader([bag]) as reader:
        frames = {
            reader.deserialize(raw, c.msgtype).header.frame_id
            for c, _, raw in reader.messages()
            if c.topic == '/plant/body_imu'
        }
    assert frames == {frame or 'base_link'}


def test_bad_parameter_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(CONFIG), '-p', 'quarter_car_plant:sprung_mass_kg:=-1.0']) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert 'sprung_mass_kg' in err and '-1.0' in err and 'kg' in err


def test_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(tmp_path / 'nope.yaml')]) == 2
    assert 'nope.yaml' in capsys.readouterr().err


def test_empty_scenario_runs_only_with_defaults(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    empty = tmp_path / 'empty.yaml'
    empty.write_text('# nothing set yet\n')
    assert main([str(empty), '--duration', '0.1']) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and 'empty scenario' in err and '--defaults' in err
    assert main([str(empty), '--duration', '0.1', '--defaults', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['steps'] == 100
    assert main(['--defaults', '--duration', '0.1', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['scenario'] == []
    assert main([]) == 2
    assert '--defaults' in capsys.readouterr().err


def test_diverging_run_names_step_time_and_variable(capsys: pytest.CaptureFixture[str]) -> None:
    # dt = 0.1 s is beyond RK4's limit for the 8 Hz wheel hop (omega dt ~ 5 > 2.785): it blows up.
    argv = [
        str(CONFIG),
        '-p',
        'time_step_s:=0.1',
        '-p',
        'quarter_car_plant:tire_lift_off:=false',
        '--duration',
        '100',
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert 'Traceback' not in err
    warning, error = err.strip().splitlines()
    assert warning.startswith('warning:') and 'stability limit' in warning
    assert 'diverged at step' in error and '(t = ' in error and 'not finite' in error
    assert any(
        name in error
        for name in (
            'sprung_position_m',
            'sprung_velocity_m_s',
            'unsprung_position_m',
            'unsprung_velocity_m_s',
        )
    )
    assert 'reduce time_step_s' in error


def test_divergence_error_from_a_nan_state_and_from_a_nan_output(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from suspension_ros.core import closed_loop
    from suspension_ros.core.plant.state import PlantState
    from suspension_ros.core.scenario import load_scenario

    scenario = load_scenario(CONFIG)
    original = closed_loop.ClosedLoop.step

    def nan_state_at_7(self: closed_loop.ClosedLoop) -> closed_loop.StepResult:
        r = original(self)
        if self.k - 1 == 7:
            s = r.state
            r = closed_loop.StepResult(
                r.stamp_ns,
                PlantState(
                    s.sprung_position_m,
                    float('nan'),
                    s.unsprung_position_m,
                    s.unsprung_velocity_m_s,
                ),
                r.outputs,
                r.road,
                r.command_n,
                r.actuator,
            )
        return r

    # ClosedLoop.step is the general path's (fast=False); the fast path's errors are compared with
    # it in test/core/offline/test_fast_loop.py.
    monkeypatch.setattr(closed_loop.ClosedLoop, 'step', nan_state_at_7)
    with pytest.raises(
        closed_loop.DivergenceError, match=r'step 7 \(t = 0.007 s\): sprung_velocity_m_s = nan'
    ) as info:
        closed_loop.simulate(scenario, 0.02, fast=False)
    assert (info.value.step, info.value.variables) == (7, ('sprung_velocity_m_s',))
    assert info.value.time_s == pytest.approx(0.007)

    def nan_command_last(self: closed_loop.ClosedLoop) -> closed_loop.StepResult:
        r = original(self)
        if self.k == 20:  # the last row of a 0.02 s run: no later state would show it
            r = closed_loop.StepResult(
                r.stamp_ns, r.state, r.outputs, r.road, float('inf'), r.actuator
            )
        return r

    monkeypatch.setattr(closed_loop.ClosedLoop, 'step', nan_command_last)
    with pytest.raises(closed_loop.DivergenceError, match=r'step 19 .*command_n = inf') as info:
        closed_loop.simulate(scenario, 0.02, fast=False)
    assert info.value.variables == ('command_n',)


def test_finite_run_is_unchanged_by_the_check() -> None:
    from suspension_ros.core.closed_loop import simulate
    from suspension_ros.core.scenario import load_scenario

    record = simulate(load_scenario(CONFIG), 2.0)
    assert len(record) == 2000
    assert all(np.all(np.isfinite(getattr(record, name))) for name in CHANNELS)
