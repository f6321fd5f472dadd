"""suspension-sim: JSON metrics, a bag plain rosbags reads, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from suspension_ros.cli.sim import main
from suspension_ros.contract import LOOP_TOPICS

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml'


def test_json_metrics_and_skyhook_override(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(CONFIG), '--json', '--duration', '3.0']) == 0
    passive = json.loads(capsys.readouterr().out)
    assert passive['controller'] == 'passive' and passive['steps'] == 3000
    assert main([str(CONFIG), '--json', '--duration', '3.0', '-p', 'controller:type:=skyhook']) == 0
    skyhook = json.loads(capsys.readouterr().out)
    assert skyhook['controller'] == 'skyhook'
    # Skyhook damps the body against the sky: less body acceleration over the bump.
    assert skyhook['metrics']['rms_body_acceleration_m_s2'] < passive['metrics']['rms_body_acceleration_m_s2']
    assert passive['metrics']['rms_actuator_force_n'] == 0.0


def test_bag_is_read_by_plain_rosbags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / 'run'
    assert main([str(CONFIG), '--duration', '0.5', '--bag', str(bag)]) == 0
    assert f'bag: {bag}' in capsys.readouterr().out
    with AnyReader([bag]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        counts = {c.topic: c.msgcount for c in reader.connections}
        stamps = [reader.deserialize(raw, c.msgtype).header.stamp for c, _, raw in reader.messages()
                  if c.topic == '/plant/state']
    assert topics == {'/' + t.name: t.msgtype for t in LOOP_TOPICS}
    assert set(counts.values()) == {500}
    assert [s.sec * 10**9 + s.nanosec for s in stamps] == [k * 1_000_000 for k in range(500)]


def test_bad_parameter_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(CONFIG), '-p', 'quarter_car_plant:sprung_mass_kg:=-1.0']) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert 'sprung_mass_kg' in err and '-1.0' in err and 'kg' in err


def test_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(tmp_path / 'nope.yaml')]) == 2
    assert 'nope.yaml' in capsys.readouterr().err
