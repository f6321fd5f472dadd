"""How the node processes fail and stop: bad parameters, missing peers, signals to the recorder.

A bad value gives a clear one-line message and a non-zero exit, not a
traceback. SIGINT / SIGTERM close the bag cleanly (the rosbags writer is not
crash-safe, so a clean close is the only way to get a complete bag).
"""

from __future__ import annotations

import signal
import subprocess
from pathlib import Path

import pytest
import yaml
from graph_fixtures import (
    assert_records_match,
    header_stamp_ns,
    node_argv,
    node_group,
    offline_run,
    read_raw,
    short_scenario,
    start_graph,
    wait_all,
    write_scenario,
)
from rosbags.highlevel import AnyReader

from suspension_ros.bags import read_run_bag
from suspension_ros.core.controllers.params import ControllerParams
from suspension_ros.core.names import LOOP_TOPICS
from suspension_ros.core.parameters import specs_of
from suspension_ros.core.plant.params import QuarterCarParams
from suspension_ros.core.scenario import load_scenario
from suspension_ros.core.units import step_ns

pytestmark = pytest.mark.integration

#: Exit codes of nodes/entry.py.
EXIT_BAD_PARAMETER = 2
EXIT_FAILURE = 3
#: A node that fails at declare time or after a 1 s start timeout is done in seconds.
SHORT_TIMEOUT_S = 60.0

PLANT_MASS = {s.name: s for s in specs_of(QuarterCarParams)}['sprung_mass_kg']
CONTROLLER_TYPE = {s.name: s for s in specs_of(ControllerParams)}['type']


def _run_alone(
    tmp_path: Path, node: str, scenario: Path | None, args: list[str]
) -> tuple[int, str]:
    with node_group(tmp_path / 'logs') as group:
        proc = group.start(node, node_argv(node, scenario, args=args))
        code = wait_all(group, SHORT_TIMEOUT_S, fail_fast=False)[node]
        return code, proc.output_text()


@pytest.mark.parametrize(
    ('node', 'section', 'name', 'value', 'expected'),
    [
        pytest.param(
            'quarter_car_plant',
            '/**/quarter_car_plant',
            'sprung_mass_kg',
            -1.0,
            ['sprung_mass_kg = -1.0', 'out of range', PLANT_MASS.range_text()],
            id='out-of-range',
        ),
        pytest.param(
            'quarter_car_plant',
            '/**/quarter_car_plant',
            'sprung_mass_kg',
            3,
            [
                'sprung_mass_kg = 3',
                'expected a double, got an integer',
                'write 3.0',
                PLANT_MASS.range_text(),
            ],
            id='integer-for-float',
        ),
        pytest.param(
            'controller',
            '/**/controller',
            'type',
            'foo',
            ["type = 'foo'", CONTROLLER_TYPE.range_text()],
            id='unknown-choice',
        ),
    ],
)
def test_bad_params_file_exits_2_with_one_clear_line(
    tmp_path: Path, node: str, section: str, name: str, value: object, expected: list[str]
) -> None:
    scenario = write_scenario(tmp_path / 'bad.yaml', {section: {name: value}})
    assert (
        f'{name}: {value}' in scenario.read_text()
    )  # the YAML type is what the test says (3 stays an int)
    code, stderr = _run_alone(tmp_path, node, scenario, [])

    assert code == EXIT_BAD_PARAMETER, stderr
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, f'expected one line on stderr, got:\n{stderr}'
    assert 'Traceback' not in stderr
    for text in expected:
        assert text in lines[0], f'{text!r} not in {lines[0]!r}'


def test_bad_command_line_override_exits_2(tmp_path: Path) -> None:
    code, stderr = _run_alone(tmp_path, 'quarter_car_plant', None, ['-p', 'sprung_mass_kg:=-1.0'])
    assert code == EXIT_BAD_PARAMETER, stderr
    assert 'sprung_mass_kg = -1.0' in stderr and PLANT_MASS.range_text() in stderr
    assert 'Traceback' not in stderr


def test_plant_whose_peers_never_come_exits_3_naming_them(tmp_path: Path) -> None:
    code, stderr = _run_alone(
        tmp_path,
        'quarter_car_plant',
        None,
        ['-p', 'start_timeout_s:=1.0', '-p', 'min_state_subscribers:=3'],
    )
    assert code == EXIT_FAILURE, stderr
    assert 'Traceback' not in stderr
    message = next((line for line in stderr.splitlines() if 'not matched' in line), '')
    assert 'start_timeout_s = 1.0' in message, stderr
    for missing in ('/plant/state: 0 of 3 subscribers', '/road/profile', '/actuator/state'):
        assert missing in message, f'{missing!r} not named in {message!r}'


def _assert_clean_empty_bag(bag: Path) -> None:
    assert (bag / 'metadata.yaml').exists(), (
        f'no metadata.yaml in {bag}: {sorted(p.name for p in bag.iterdir())}'
    )
    with AnyReader([bag]) as reader:
        assert sorted(reader.topics) == sorted('/' + t.name for t in LOOP_TOPICS)
        assert reader.message_count == 0


@pytest.mark.parametrize('attempt', range(3))
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_closes_the_recorders_bag(
    tmp_path: Path, signum: signal.Signals, attempt: int
) -> None:
    """Exit 0, no traceback, a complete (empty) bag.

    Repeated: where the signal lands in the executor's cycle is a race (rclpy raises RCLError
    instead of ExternalShutdownException when the context dies while the executor builds its wait
    set, ros2/rclpy#398).
    """
    scenario = short_scenario(tmp_path / 'scenario.yaml')
    bag = tmp_path / 'bag'
    with node_group(tmp_path / 'logs') as group:
        recorder = group.start(
            'bag_recorder',
            node_argv('bag_recorder', scenario, args=['-p', f'bag_path:={bag}']),
        )
        assert recorder.wait_for_line('recording', SHORT_TIMEOUT_S), group.report(
            'recorder never logged "recording"'
        )
        recorder.popen.send_signal(signum)
        code = wait_all(group, SHORT_TIMEOUT_S, fail_fast=False)['bag_recorder']

    stderr = recorder.output_text()
    assert code == 0, stderr
    assert 'Traceback' not in stderr
    assert f'closed {bag}' in stderr
    _assert_clean_empty_bag(bag)


def test_sigint_after_a_run_keeps_every_message(tmp_path: Path) -> None:
    """An unbounded run's recorder (duration_s 0) records until stopped, then closes a full bag."""
    scenario = short_scenario(tmp_path / 'scenario.yaml')
    bag = tmp_path / 'bag'
    with node_group(tmp_path / 'logs') as group:
        run = start_graph(
            group, scenario, bag, node_args={'bag_recorder': ['-p', 'duration_s:=0.0']}
        )
        recorder = run.processes['bag_recorder']
        for node, proc in run.processes.items():
            if node != 'bag_recorder':
                try:
                    proc.popen.wait(SHORT_TIMEOUT_S)
                except subprocess.TimeoutExpired:
                    pytest.fail(
                        group.report(f'{node} did not finish within {SHORT_TIMEOUT_S:g} s'),
                        pytrace=False,
                    )
                assert proc.returncode == 0, group.report(f'{node} failed')
        assert recorder.returncode is None, group.report('an unbounded recorder stopped by itself')
        recorder.popen.send_signal(signal.SIGINT)
        code = wait_all(group, SHORT_TIMEOUT_S, fail_fast=False)['bag_recorder']
    assert code == 0, recorder.output_text()

    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['custom_data'], 'the parameters fetched from the peers are missing'
    messages = read_raw(bag)
    expected = offline_run(scenario)
    dt_ns = step_ns(load_scenario(scenario).shared.time_step_s)
    for topic, items in messages.items():
        stamps = [header_stamp_ns(m) for _, _, m in items]
        # Whatever reached the recorder before the signal is a gap-free prefix of the run.
        assert stamps == [k * dt_ns for k in range(len(stamps))], topic
        assert len(stamps) == len(expected), (
            f'{topic}: {len(stamps)} of {len(expected)} messages kept'
        )
    assert_records_match(read_run_bag(bag), expected)
