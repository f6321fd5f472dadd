"""Fault injection with real node processes: what a stage does when a peer is missing or leaves.

Each test is bounded (start timeouts of a few seconds, process-group timeouts) and asserts the
exit code and the line that names the fault; none asserts a rate or a latency.
"""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest
from graph_fixtures import (
    header_stamp_ns,
    node_argv,
    node_group,
    read_raw,
    short_scenario,
    start_graph,
    wait_all,
)

from suspension_ros.launching.graph_run import STATE_SUBSCRIBERS
from suspension_ros.nodes.entry import EXIT_FAILURE

pytestmark = pytest.mark.integration

BOUND_S = 60.0
#: The plant starts once road generator, controller and actuator all subscribe to its state (with
#: fewer, a slow-starting controller could still be discovering the plant when a test acts).
PLANT_WAITS_FOR_ALL = ['-p', f'min_state_subscribers:={len(STATE_SUBSCRIBERS)}']
#: A long real-time skyhook run on a 1.2 Hz, 2 cm sine road: the actuator always has force to give.
SKYHOOK_ON_A_SINE = {
    '/**': {'loop_mode': 'real_time', 'duration_s': 60.0, 'start_timeout_s': 15.0},
    '/**/road_generator': {'profile': 'sine', 'sine_amplitude_m': 0.02, 'sine_frequency_hz': 1.2},
    '/**/controller': {'type': 'skyhook'},
}


@pytest.mark.parametrize('node', ['controller', 'actuator', 'road_generator'])
@pytest.mark.parametrize('mode', ['lock_step', 'real_time'])
def test_a_stage_started_alone_names_what_it_waited_for_and_exits_non_zero(
    node: str, mode: str, tmp_path: Path
) -> None:
    scenario = short_scenario(
        tmp_path / 'alone.yaml', {'/**': {'loop_mode': mode, 'start_timeout_s': 2.5}}
    )
    with node_group(tmp_path / 'logs') as group:
        proc = group.start(node, node_argv(node, scenario))
        codes = wait_all(group, BOUND_S, fail_fast=False)
    assert codes[node] == EXIT_FAILURE
    log = proc.output_text()
    assert 'waiting for:' in log  # said once, while waiting
    assert 'no step started within start_timeout_s = 2.5 s' in log
    topic = '/controller/command' if node == 'actuator' else '/plant/state'
    assert topic in log.split('no step started', 1)[1]
    assert 'Traceback' not in log


def test_real_time_plant_that_leaves_early_ends_its_answerers_with_an_error(
    tmp_path: Path,
) -> None:
    """A bounded 20 s real-time run whose plant is stopped after ~2 s of its loop.

    Road generator and controller see plant/state's publisher leave long before the run's end and
    exit non-zero naming it; the actuator does the same for the controller's command.
    """
    scenario = short_scenario(
        tmp_path / 'rt.yaml',
        {'/**': {'loop_mode': 'real_time', 'duration_s': 20.0, 'start_timeout_s': 15.0}},
    )
    with node_group(tmp_path / 'logs') as group:
        answerers = {
            n: group.start(n, node_argv(n, scenario))
            for n in ('road_generator', 'controller', 'actuator')
        }
        plant = group.start(
            'quarter_car_plant',
            node_argv('quarter_car_plant', scenario, args=PLANT_WAITS_FOR_ALL),
        )
        assert plant.wait_for_line('peers matched', 30.0), group.report('the plant never started')
        time.sleep(2.0)
        plant.popen.send_signal(signal.SIGTERM)
        codes = wait_all(group, BOUND_S, fail_fast=False)
    for name in ('road_generator', 'controller'):
        assert codes[name] == EXIT_FAILURE, group.report(f'{name} exit code', codes)
        log = answerers[name].output_text()
        assert '/plant/state: its publisher left after' in log and 'of 19999 steps' in log
    assert codes['actuator'] == EXIT_FAILURE, group.report('actuator exit code', codes)
    assert '/controller/command: its publisher left after' in answerers['actuator'].output_text()


def test_two_plants_with_one_name_in_lock_step_stop_the_run(tmp_path: Path) -> None:
    """A second plant in the same namespace: detected as a duplicate publisher of plant/state.

    The two are told apart by endpoint GID; the duplicate is found at the start gate or by the
    1 Hz check, and a plant that sees it ends with exit 3 naming the topic, so two plants never
    interleave their steps.
    """
    scenario = short_scenario(
        tmp_path / 'dup.yaml', {'/**': {'duration_s': 5.0, 'start_timeout_s': 15.0}}
    )
    with node_group(tmp_path / 'logs') as group:
        for n in ('road_generator', 'controller', 'actuator'):
            group.start(n, node_argv(n, scenario))
        plants = [
            group.start(
                f'plant{i}',
                node_argv('quarter_car_plant', scenario, args=PLANT_WAITS_FOR_ALL),
            )
            for i in (1, 2)
        ]
        deadline = time.monotonic() + BOUND_S
        while any(p.returncode is None for p in plants) and time.monotonic() < deadline:
            time.sleep(0.1)
        codes = group.exit_codes()
        group.stop()
    refused = [p for p in plants if p.returncode == EXIT_FAILURE]
    assert refused, group.report('no plant saw the duplicate', codes)
    for p in refused:
        text = p.output_text()
        assert 'duplicate publishers' in text and (
            '/plant/state: 2 publishers' in text or '/plant/body_imu: 2 publishers' in text
        )
    # The other one either saw it too, or ran alone after the first had left (before its step 0).
    for p in plants:
        assert p.returncode in (0, EXIT_FAILURE), group.report('plant exit codes', codes)


def test_every_loop_node_reports_on_diagnostics(tmp_path: Path) -> None:
    """A real-time run of the four loop nodes: each publishes a DiagnosticArray on /diagnostics.

    It carries the node's status (name, level, the run_state and rate keys) while it runs.
    """
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.context import Context

    from suspension_ros.nodes.diagnostics import DIAGNOSTICS_QOS, DIAGNOSTICS_TOPIC
    from suspension_ros.nodes.executor import LeanExecutor

    scenario = short_scenario(
        tmp_path / 'rt.yaml',
        {'/**': {'loop_mode': 'real_time', 'duration_s': 4.0, 'start_timeout_s': 15.0}},
    )
    seen: dict[str, dict[str, str]] = {}
    ctx = Context()
    rclpy.init(args=[], context=ctx)
    try:
        listener = rclpy.create_node('diagnostics_listener', context=ctx)
        listener.create_subscription(
            DiagnosticArray,
            DIAGNOSTICS_TOPIC,
            lambda msg: seen.update(
                {
                    s.name: {kv.key: kv.value for kv in s.values} | {'_level': str(s.level)}
                    for s in msg.status
                }
            ),
            DIAGNOSTICS_QOS,
        )
        executor = LeanExecutor(context=ctx)
        executor.add_node(listener)
        with node_group(tmp_path / 'logs') as group:
            for n in ('road_generator', 'controller', 'actuator'):
                group.start(n, node_argv(n, scenario))
            group.start(
                'quarter_car_plant',
                node_argv('quarter_car_plant', scenario, args=PLANT_WAITS_FOR_ALL),
            )
            deadline = time.monotonic() + BOUND_S
            while group.running() and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
            codes = wait_all(group, BOUND_S, fail_fast=False)
        executor.shutdown()
        listener.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
    assert all(c == 0 for c in codes.values()), codes
    for node in ('quarter_car_plant', 'road_generator', 'controller', 'actuator'):
        status = seen.get(f'{node}: loop')
        assert status is not None, f'no /diagnostics status from {node}; seen: {sorted(seen)}'
        assert 'rate_hz' in status and 'run_state' in status, status
    assert 'input_age_s.force' in seen['quarter_car_plant: loop']
    assert 'saturation_fraction' in seen['actuator: loop']


def _force_series(bag: Path) -> tuple[list[int], list[int], list[float]]:
    """(command stamps, actuator/state stamps, achieved forces) of a real-time bag, ns.

    Header stamps, not the recorder's log times: a command carries the stamp of the plant state
    it answers, an actuator output that of its command, or its own clock while the command is
    stale; all are this machine's system clock. The recorder's log time adds the recorder's own
    delay: in 6 of 94 runs on a loaded machine it stalled at the kill and logged what came after
    it 0.85-1.0 s late, when the test stopped it (and dropped most of it), so the test read
    "passive after 1.0 s" where the stamps said 12-44 ms.
    """
    raw = read_raw(bag)
    commands = [header_stamp_ns(m) for _, _, m in raw['/controller/command']]
    outputs = sorted(
        (header_stamp_ns(m), m.position[list(m.name).index('force')])
        for _, _, m in raw['/actuator/state']
    )
    return commands, [t for t, _ in outputs], [f for _, f in outputs]


def _log_times(log: str, text: str) -> list[float]:
    """The wall-clock stamps (s since the epoch) of the log lines that contain ``text``."""
    return [
        float(line.split('] [', 2)[1])
        for line in log.splitlines()
        if text in line and line.startswith('[')
    ]


def test_killed_controller_real_time_actuator_goes_passive_within_the_fault_tolerant_time(
    tmp_path: Path,
) -> None:
    """Skyhook on a 1.2 Hz, 2 cm sine road, real time; the controller is SIGKILLed.

    The actuator logs the stale command once, ramps its demand to 0 N and its force follows: from
    the last command (the stamp of the plant state it answered) to the first output with
    |F| < 1 % of max_force_n (its stamp, the actuator's clock) takes at most input_deadline_s +
    the full-scale ramp (max_force_n / passive_ramp_rate_n_per_s) + the actuator's lag (5 time
    constants) + a margin for this loaded machine. Nothing is asserted about rates.
    """
    fs_deadline_s, ramp_rate, max_force, tau = 0.010, 5.0e4, 3000.0, 0.005
    margin_s = 0.5
    scenario = short_scenario(tmp_path / 'rt.yaml', SKYHOOK_ON_A_SINE)
    bag = tmp_path / 'bag'
    with node_group(tmp_path / 'logs') as group:
        run = start_graph(group, scenario, bag)
        plant, controller, actuator = (
            run.processes[n] for n in ('quarter_car_plant', 'controller', 'actuator')
        )
        plant.wait_for_line('peers matched', 30.0)
        time.sleep(2.5)
        killed_at_s = time.time()
        controller.popen.send_signal(signal.SIGKILL)
        actuator.wait_for_line('passive', 20.0)
        time.sleep(1.0)
        group.stop()  # SIGINT: the recorder closes the bag
    log = actuator.output_text()
    # Logged per transition, not per period: every stale line is answered by a fresh one until
    # the kill, after which the command stays stale with a single line. (Latency spikes on a
    # loaded machine may add stale/fresh pairs before it.) The last line is normally just after
    # the kill; when a stall of the controller was already under way at the kill, the actuator
    # saw the command stale a little before it (measured: up to tens of ms on a loaded machine).
    stale_times = _log_times(log, '/controller/command: stale')
    fresh_times = _log_times(log, '/controller/command: fresh again')
    assert len(stale_times) == len(fresh_times) + 1, log
    assert all(t < stale_times[-1] for t in fresh_times), log
    assert stale_times[-1] >= killed_at_s - margin_s, log
    assert '-> passive' in log.rsplit('/controller/command: stale', 1)[1], log
    commands, times, forces = _force_series(bag)
    last_command = max(commands)
    before = [abs(f) for t, f in zip(times, forces) if t <= last_command]
    assert max(before) > 0.05 * max_force, 'the skyhook never pushed: nothing to ramp from'
    after = [(t, f) for t, f in zip(times, forces) if t > last_command]
    assert after, 'no actuator output after the controller died'
    settled = next((t for t, f in after if abs(f) < 0.01 * max_force), None)
    assert settled is not None, f'force never reached passive; last {after[-1]}'
    assert all(abs(f) < 0.01 * max_force for t, f in after if t >= settled), (
        'force left passive again'
    )
    promised_s = fs_deadline_s + max_force / ramp_rate + 5.0 * tau
    took_s = (settled - last_command) / 1e9
    assert took_s <= promised_s + margin_s, (
        f'passive after {took_s:.3f} s; promised {promised_s:.3f} s + margin'
    )


def test_killed_controller_lock_step_ends_the_run_naming_the_missing_topic(tmp_path: Path) -> None:
    """Lock-step, controller SIGKILLed: the actuator's step and then the plant's time out.

    Both wait past step_timeout_s and exit 3 naming what they waited for, instead of hanging.
    """
    scenario = short_scenario(
        tmp_path / 'ls.yaml',
        {'/**': {'duration_s': 600.0, 'start_timeout_s': 15.0, 'step_timeout_s': 2.0}},
    )
    with node_group(tmp_path / 'logs') as group:
        procs = {
            n: group.start(n, node_argv(n, scenario))
            for n in ('road_generator', 'controller', 'actuator')
        }
        procs['quarter_car_plant'] = group.start(
            'quarter_car_plant',
            node_argv('quarter_car_plant', scenario, args=PLANT_WAITS_FOR_ALL),
        )
        procs['quarter_car_plant'].wait_for_line('peers matched', 30.0)
        time.sleep(1.0)
        procs['controller'].popen.send_signal(signal.SIGKILL)
        deadline = time.monotonic() + BOUND_S
        while (
            any(
                procs[n].returncode is None
                for n in ('actuator', 'quarter_car_plant', 'road_generator')
            )
            and time.monotonic() < deadline
        ):
            time.sleep(0.1)
        codes = group.exit_codes()
        group.stop()
    for name, topic in (
        ('actuator', '/controller/command'),
        ('quarter_car_plant', '/actuator/state'),
    ):
        assert codes[name] == EXIT_FAILURE, group.report(f'{name} exit code', codes)
        log = procs[name].output_text()
        assert 'step_timeout_s = 2.0 s' in log and topic in log.split('step_timeout_s', 1)[1], log


def test_nan_and_out_of_range_commands_are_rejected_and_never_reach_the_force(
    tmp_path: Path,
) -> None:
    """The actuator rejects non-finite and out-of-range commands; the plant state stays finite.

    A stand-in controller in this process answers each plant state with a force command, every
    50th a NaN and every 50th + 25 one of 1e9 N. The actuator rejects them (one log line, the count
    on /diagnostics), holds the last good command and never publishes a non-finite or
    out-of-range force.
    """
    import math

    import rclpy
    from rclpy.context import Context
    from sensor_msgs.msg import JointState

    from suspension_ros.nodes.executor import LeanExecutor
    from suspension_ros.nodes.qos import latest_value_qos

    scenario = short_scenario(
        tmp_path / 'rt.yaml',
        {'/**': {'loop_mode': 'real_time', 'duration_s': 3.0, 'start_timeout_s': 15.0}},
    )
    bag = tmp_path / 'bag'
    ctx = Context()
    rclpy.init(args=[], context=ctx)
    sent = {'n': 0}
    try:
        node = rclpy.create_node('controller', context=ctx)
        pub = node.create_publisher(JointState, 'controller/command', 10)

        def answer(state: JointState) -> None:
            sent['n'] += 1
            k = sent['n']
            demand = (
                math.nan if k % 50 == 0 else 1e9 if k % 50 == 25 else 500.0 * math.sin(k / 100.0)
            )
            msg = JointState(
                header=state.header,
                name=['actuator'],
                position=[0.0],
                velocity=[0.0],
                effort=[demand],
            )
            pub.publish(msg)

        node.create_subscription(JointState, 'plant/state', answer, latest_value_qos())
        executor = LeanExecutor(context=ctx)
        executor.add_node(node)
        with node_group(tmp_path / 'logs') as group:
            recorder = group.start(
                'bag_recorder',
                node_argv('bag_recorder', scenario, args=['-p', f'bag_path:={bag}']),
            )
            actuator = group.start('actuator', node_argv('actuator', scenario))
            group.start('road_generator', node_argv('road_generator', scenario))
            plant = group.start(
                'quarter_car_plant',
                node_argv('quarter_car_plant', scenario, args=['-p', 'min_state_subscribers:=3']),
            )
            deadline = time.monotonic() + BOUND_S
            while plant.returncode is None and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.01)
            executor.remove_node(node)
            node.destroy_node()
            codes = wait_all(group, BOUND_S, fail_fast=False)
        executor.shutdown()
    finally:
        rclpy.try_shutdown(context=ctx)
    assert codes['quarter_car_plant'] == 0 and codes['bag_recorder'] == 0, codes
    assert sent['n'] > 100, sent
    log = actuator.output_text()
    assert '/controller/command: message rejected' in log, log
    assert log.count('message rejected') == 1  # said once; the rest are counted
    raw = read_raw(bag)
    forces = [m.position[list(m.name).index('force')] for _, _, m in raw['/actuator/state']]
    assert forces and all(math.isfinite(f) and abs(f) <= 3000.0 for f in forces)
    states = [v for _, _, m in raw['/plant/state'] for v in (*m.position, *m.velocity)]
    assert states and all(math.isfinite(v) for v in states)
    assert recorder.returncode == 0


def test_stalled_controller_resumes_on_the_newest_state_not_a_backlog(tmp_path: Path) -> None:
    """The controller is stopped for 2 s (SIGSTOP) and continued.

    Meanwhile the actuator goes passive (stale command); afterwards the controller answers the
    newest states (latest-value inputs: no 2 s backlog worked through), the actuator follows
    commands again after its recovery count, and no command received after the resume answers a
    state older than 0.2 s.
    """
    scenario = short_scenario(tmp_path / 'rt.yaml', SKYHOOK_ON_A_SINE)
    bag = tmp_path / 'bag'
    with node_group(tmp_path / 'logs') as group:
        run = start_graph(group, scenario, bag)
        plant, controller, actuator = (
            run.processes[n] for n in ('quarter_car_plant', 'controller', 'actuator')
        )
        plant.wait_for_line('peers matched', 30.0)
        time.sleep(2.0)
        controller.popen.send_signal(signal.SIGSTOP)
        time.sleep(2.0)
        resumed_ns = time.time_ns()
        controller.popen.send_signal(signal.SIGCONT)
        actuator.wait_for_line('-> ok', 20.0)
        time.sleep(1.0)
        group.stop()
    log = actuator.output_text()
    assert '/controller/command: stale' in log and '-> passive' in log, log
    assert '/controller/command: fresh again' in log and '-> ok' in log, log
    raw = read_raw(bag)
    late = [
        (t - m.header.stamp.sec * 1_000_000_000 - m.header.stamp.nanosec) / 1e9
        for t, _, m in raw['/controller/command']
        if t > resumed_ns + 200_000_000
    ]
    assert late, 'no command after the resume'
    assert max(late) < 0.2, f'a command after the resume answered a state {max(late):.3f} s old'


def test_killed_actuator_real_time_plant_applies_no_actuator_force(tmp_path: Path) -> None:
    """The actuator is SIGKILLed mid-run: the plant says once that its force input is stale.

    It then integrates with no actuator force (the passive suspension), not holding the last one.
    """
    scenario = short_scenario(
        tmp_path / 'rt.yaml',
        {
            '/**': {'loop_mode': 'real_time', 'duration_s': 60.0, 'start_timeout_s': 15.0},
            '/**/controller': {'type': 'skyhook'},
        },
    )
    with node_group(tmp_path / 'logs') as group:
        procs = {
            n: group.start(n, node_argv(n, scenario))
            for n in ('road_generator', 'controller', 'actuator')
        }
        plant = group.start(
            'quarter_car_plant',
            node_argv('quarter_car_plant', scenario, args=PLANT_WAITS_FOR_ALL),
        )
        plant.wait_for_line('peers matched', 30.0)
        time.sleep(1.5)
        procs['actuator'].popen.send_signal(signal.SIGKILL)
        plant.wait_for_line('/actuator/state: stale', 20.0)
        group.stop()
    log = plant.output_text()
    assert 1 <= log.count('/actuator/state: stale') <= 3, log  # per transition, not per period
    assert 'applying no actuator force' in log


@pytest.mark.parametrize(
    ('victim', 'watcher', 'expected'),
    [
        ('road_generator', 'quarter_car_plant', '/road/profile: stale'),
        ('quarter_car_plant', 'controller', '/plant/state: stale'),
        ('quarter_car_plant', 'actuator', '/controller/command: stale'),
    ],
)
def test_killed_node_real_time_its_peers_say_so_once(
    victim: str, watcher: str, expected: str, tmp_path: Path
) -> None:
    """Real time, one loop node SIGKILLed: the peer that reads it logs the stale input.

    It logs once per transition, not per period, and takes its defined state (plant: last road
    held; controller: no commands; actuator: passive).
    """
    scenario = short_scenario(
        tmp_path / 'rt.yaml',
        {
            '/**': {'loop_mode': 'real_time', 'duration_s': 60.0, 'start_timeout_s': 15.0},
            '/**/controller': {'type': 'skyhook'},
        },
    )
    with node_group(tmp_path / 'logs') as group:
        procs = {
            n: group.start(n, node_argv(n, scenario))
            for n in ('road_generator', 'controller', 'actuator')
        }
        procs['quarter_car_plant'] = group.start(
            'quarter_car_plant',
            node_argv('quarter_car_plant', scenario, args=PLANT_WAITS_FOR_ALL),
        )
        procs['quarter_car_plant'].wait_for_line('peers matched', 30.0)
        time.sleep(1.5)
        procs[victim].popen.send_signal(signal.SIGKILL)
        procs[watcher].wait_for_line(expected, 20.0)
        time.sleep(0.5)
        group.stop()
    log = procs[watcher].output_text()
    assert 1 <= log.count(expected) <= 3, log  # per transition, not per period
    if watcher == 'actuator':
        after = log.rsplit(expected, 1)[1]
        assert '-> passive' in after or '-> ramping' in after, log
