"""``suspension_loop``: the loop's nodes in one process behave like the five node processes.

- Lock-step with ``--with-recorder``: the bag equals the offline loop on the same YAML (as the
  five-process lock-step test checks), every step recorded once, exit code 0; with
  ``--record-dir`` every loop node writes its own run record, as many messages as steps.
- Real time: a bounded run ends by itself with exit code 0 and records the plant state.
- Argument handling: an unknown ``--nodes`` entry, a bad parameter, one run record path for
  every node, a missing ``--record-dir`` exit non-zero at once.

Every run is bounded by the process group's timeout; nothing asserts a rate or a duration.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from graph_fixtures import (
    assert_records_match,
    header_stamp_ns,
    node_group,
    offline_run,
    read_raw,
    short_scenario,
    wait_all,
)

from suspension_ros.bags import read_run_bag
from suspension_ros.core.names import LOOP_TOPICS
from suspension_ros.core.scenario import load_scenario
from suspension_ros.core.units import step_ns
from suspension_ros.launching import graph_run
from suspension_ros.timing_record import RUN_SCALARS, load_loop_span, record_file

pytestmark = pytest.mark.integration

TIMEOUT_S = 120.0
EXIT_BAD_PARAMETER = 2


def loop_argv(scenario: Path, *options: str, ros_args: tuple[str, ...] = ()) -> list[str]:
    """``suspension_loop OPTIONS --ros-args --params-file SCENARIO ROS_ARGS``."""
    return graph_run.node_command(
        graph_run.LOOP_EXECUTABLE, scenario, options=options, ros_args=ros_args
    )


def run_loop(log_dir: Path, argv: list[str], timeout_s: float = TIMEOUT_S) -> int:
    """Run one suspension_loop process to its end; returns its exit code (fails on timeout)."""
    with node_group(log_dir) as group:
        group.start('suspension_loop', argv)
        return wait_all(group, timeout_s, fail_fast=False)['suspension_loop']


@pytest.mark.parametrize('controller', ['passive', 'skyhook'])
def test_one_process_lock_step_equals_offline_run(controller: str, tmp_path: Path) -> None:
    changes = {'/**': {'duration_s': 0.5}}
    if controller == 'skyhook':
        changes['/**/controller'] = {'type': 'skyhook'}
    scenario = short_scenario(tmp_path / 'scenario.yaml', changes)
    bag = tmp_path / 'bag'
    records = tmp_path / 'records'
    records.mkdir()
    argv = loop_argv(
        scenario,
        '--with-recorder',
        '--record-dir',
        str(records),
        ros_args=('-p', f'bag_path:={bag}'),
    )

    assert run_loop(tmp_path / 'logs', argv) == 0

    recorded = read_run_bag(bag)
    expected = offline_run(scenario)
    assert recorded.extra['dropped_rows'] == '0'
    assert_records_match(recorded, expected, rtol=1e-9)
    for name, values in expected.channels().items():
        if name != 'body_acceleration_m_s2':  # sent as a + g, read back as (a + g) - g
            np.testing.assert_array_equal(
                getattr(recorded, name), values, err_msg=f'channel {name}'
            )
    if controller == 'skyhook':
        assert np.max(np.abs(expected.command_n)) > 10.0

    n = load_scenario(scenario).shared.step_count
    dt_ns = step_ns(load_scenario(scenario).shared.time_step_s)
    messages = read_raw(bag)
    assert sorted(messages) == sorted('/' + t.name for t in LOOP_TOPICS)
    for topic_name, items in messages.items():
        assert [header_stamp_ns(m) for _, _, m in items] == [k * dt_ns for k in range(n)], (
            topic_name
        )
    # One record per loop node (the recorder writes none), each its own messages.
    assert sorted(p.name for p in records.iterdir()) == sorted(
        record_file(records, node).name for node in graph_run.RECORD_NODES
    )
    for node in graph_run.RECORD_NODES:
        with np.load(record_file(records, node)) as data:
            scalars = {k: int(data[k]) for k in RUN_SCALARS}
        assert scalars == {'planned_steps': n, 'steps': n, 'published': n, 'exit_code': 0}, node
    span = load_loop_span(record_file(records, graph_run.PLANT))
    assert span is not None and span.start_ns is not None and span.end_ns > span.start_ns


def test_one_process_real_time_run_ends_by_itself(tmp_path: Path) -> None:
    scenario = short_scenario(
        tmp_path / 'scenario.yaml',
        {
            '/**': {'loop_mode': 'real_time', 'duration_s': 0.5, 'start_timeout_s': 15.0},
        },
    )
    bag = tmp_path / 'bag'
    argv = loop_argv(scenario, '--with-recorder', ros_args=('-p', f'bag_path:={bag}'))

    assert run_loop(tmp_path / 'logs', argv) == 0

    n = load_scenario(scenario).shared.step_count
    state = [header_stamp_ns(m) for _, _, m in read_raw(bag)['/plant/state']]
    assert 0 < len(state) <= n
    assert all(b > a for a, b in zip(state, state[1:])), (
        'plant/state stamps not strictly increasing'
    )


def test_bad_arguments_exit_non_zero(tmp_path: Path) -> None:
    scenario = short_scenario(tmp_path / 'scenario.yaml')
    unknown_node = loop_argv(scenario, '--nodes', 'controller,no_such_node')
    assert run_loop(tmp_path / 'logs_nodes', unknown_node, timeout_s=60.0) == EXIT_BAD_PARAMETER
    bad_parameter = loop_argv(scenario, ros_args=('-p', 'time_step_s:=-1.0'))
    assert run_loop(tmp_path / 'logs_param', bad_parameter, timeout_s=60.0) == EXIT_BAD_PARAMETER
    # -p reaches every node: four records in one file would leave one; the second node refuses.
    shared = loop_argv(scenario, ros_args=('-p', f'timing_record_path:={tmp_path / "r.npz"}'))
    assert run_loop(tmp_path / 'logs_shared', shared, timeout_s=60.0) == EXIT_BAD_PARAMETER
    assert (
        'needs a file of its own' in (tmp_path / 'logs_shared' / 'suspension_loop.log').read_text()
    )
    no_dir = loop_argv(scenario, '--record-dir', str(tmp_path / 'missing'))
    assert run_loop(tmp_path / 'logs_dir', no_dir, timeout_s=60.0) == EXIT_BAD_PARAMETER


def test_node_selection_and_the_default_gate() -> None:
    """In-process checks of the option handling (no node is started)."""
    from suspension_ros.nodes.suspension_loop import parse_options, ros_argv, selected_nodes

    assert selected_nodes(parse_options(['suspension_loop'])) == [
        'road_generator',
        'controller',
        'actuator',
        'quarter_car_plant',
    ]
    options = parse_options(
        [
            'suspension_loop',
            '--nodes',
            'quarter_car_plant,controller',
            '--with-recorder',
            '--ros-args',
            '-p',
            'duration_s:=1.0',
        ]
    )
    nodes = selected_nodes(options)
    assert nodes == [
        'bag_recorder',
        'controller',
        'quarter_car_plant',
    ]  # recorder first, plant last
    argv = ['suspension_loop', '--ros-args', '-p', 'min_state_subscribers:=5']
    # This process's default goes in front, so the user's value (later) wins in rcl.
    assert ros_argv(argv, nodes) == [
        'suspension_loop',
        '--ros-args',
        '-p',
        'min_state_subscribers:=2',
        '--',
        '--ros-args',
        '-p',
        'min_state_subscribers:=5',
    ]
    assert ros_argv(argv, ['controller']) == argv
    # --record-dir: each loop node's own file by node name, the namespace in its name; before the
    # user's arguments, so a -p <node>:timing_record_path:= given there wins.
    ns_argv = ['suspension_loop', '--ros-args', '-r', '__ns:=/fl']
    records = Path('/tmp/records')
    assert ros_argv(ns_argv, ['bag_recorder', 'controller'], records) == [
        'suspension_loop',
        '--ros-args',
        '-p',
        'controller:timing_record_path:=/tmp/records/fl.controller_record.npz',
        '--',
        '--ros-args',
        '-r',
        '__ns:=/fl',
    ]
    options = parse_options(['suspension_loop', '--record-dir', 'out', '--ros-args', '-p', 'a:=1'])
    assert options.record_dir == Path('out')
