"""``suspension-benchmark``: the node graph beside a bare rclpy reference chain, in one invocation.

Everything of ours is printed as a ratio to the reference measured in the same invocation, beside
its absolute value: the machine is shared and its speed changes from one minute to the next, so an
absolute rate means little and a ratio to a chain of rclpy + Fast DDS alone, run minutes apart,
much more.

Per loop mode, in this order: the references (before), our configurations, the references again
(after); a reference's figure is the mean of its two runs, both runs are kept.

- references (:mod:`suspension_ros.benchmarking.reference`): the bare chain in 4 processes and in
  one process, with rclpy's SingleThreadedExecutor, and again with the package's lean executor
  when ``suspension_ros.nodes.executor`` provides one;
- ``real_time, 4 processes``: road, plant, controller, actuator, no observer;
- ``real_time, 5 processes``: the same with ``bag_recorder`` (its bag gives the loss count);
- ``real_time, 5 processes + monitor``: plus a monitor process (DDS sequence numbers and
  timestamps; skip it with ``--no-monitor``);
- ``real_time, 1 process`` and ``real_time, 1 process + recorder``: ``suspension_loop``, the four
  loop nodes (and the recorder) in one process;
- ``lock_step, 5 processes``, ``lock_step, 4 processes``, ``lock_step, 1 process``,
  ``lock_step, 1 process + recorder``: the deterministic chain, steps per second.

With ``--vehicle`` (or a vehicle scenario as ``--scenario``) ours are instead, per mode, the
quarter car's ``5 processes`` and the whole vehicle as ``launch/full_car.launch.yaml`` starts it
(:mod:`suspension_ros.benchmarking.vehicle`): ``full car, 14 processes`` (a controller per
corner), ``full car, vehicle controller, 11 processes`` and ``full car, 1 process + recorder``
(``one_process:=true``), every one recorded; a summary table per mode puts them side by side
(:mod:`suspension_ros.benchmarking.vehicle_report`).

With ``--batch`` it runs instead, offline and without ROS, the batch simulation beside
``simulate`` one by one (:mod:`suspension_ros.benchmarking.batch`).

Every loop node writes its run record (``timing_record_path``, a file of its own in the run's
folder; :mod:`suspension_ros.timing_record`) in every run: the messages it published (the loss
counts' "published"); the plant's also says when its loop started and ended and how many steps
it took, and in real time its tick timing (:mod:`suspension_ros.benchmarking.timing`: rate,
periods, latency from a state to the tick that applies its answer, stale steps). The reference
chains write the same records. No log line is read. Then the targets are printed, each met or
missed with its margin.

The node processes are started as the package starts its graph
(:mod:`suspension_ros.launching.graph_run`; executables found as ``ros2 run`` finds them), each
with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and ``ROS_DOMAIN_ID`` (the one in the
environment, else a random one in 1-100 per configuration,
:func:`~suspension_ros.launching.dds_env.local_dds_env`). The default scenario is the installed
package's ``config/quarter_car_bump.yaml``. See docs/benchmark.md for what each number means and
how it is measured.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

from suspension_ros.benchmarking import analysis_throughput
from suspension_ros.benchmarking import batch as batch_benchmark
from suspension_ros.benchmarking.analysis import (
    LOOP_NODES,
    analyze_lock_step,
    analyze_real_time,
    analyze_real_time_unobserved,
    analyze_reference_lock_step,
    analyze_timing,
    plant_child,
    published_counts,
    read_bag_streams,
    read_monitor_streams,
    recorder_vs_monitor,
)
from suspension_ros.benchmarking.offline_loop import main_offline
from suspension_ros.benchmarking.processes import ChildResult, MachineSamples, run_children
from suspension_ros.benchmarking.reference import NODE_NAMES as REFERENCE_NODES
from suspension_ros.benchmarking.reference import PLANT_NODE as REFERENCE_PLANT
from suspension_ros.benchmarking.report import format_report, spread_table
from suspension_ros.benchmarking.vehicle import (
    DEFAULT_VEHICLE_SCENARIO,
    FULL_CAR_LAUNCH,
    VehicleLayout,
    analyze_vehicle_real_time,
    missing_records,
    vehicle_published_counts,
    write_overlay,
)
from suspension_ros.benchmarking.vehicle import LAYOUTS as VEHICLE_LAYOUTS
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.names import FULL_CAR_PLANT_NODE
from suspension_ros.core.vehicle_scenario import is_vehicle_scenario
from suspension_ros.launching.dds_env import local_dds_env
from suspension_ros.launching.errors import LaunchError
from suspension_ros.launching.graph_run import (
    LOOP_EXECUTABLE,
    PLANT,
    NodeCommand,
    corner_commands,
    launch_commands,
    loop_command,
)
from suspension_ros.launching.share import config_path, launch_path
from suspension_ros.timing_record import (
    LoopSpan,
    load_loop_span,
    load_timing_record,
    record_file,
)

#: In the package's config/ (looked up when the benchmark starts, where the package is installed).
DEFAULT_SCENARIO = 'quarter_car_bump.yaml'
MODES = ('real_time', 'lock_step')
REFERENCE_MODULE = 'suspension_ros.benchmarking.reference'
REFERENCE_ORDERS = ('bracket', 'before', 'none')
EXIT_FAILURE = 1
EXIT_USAGE = 2
#: A vehicle run is stopped after this many wall seconds per second of --duration, plus 120 s.
VEHICLE_TIMEOUT_PER_S = 40.0


@dataclass(frozen=True)
class Config:
    """One configuration of a run.

    ``kind``: ``graph`` (one process per node), ``loop`` (``suspension_loop``, one process),
    ``vehicle`` (the whole vehicle from ``launch/full_car.launch.yaml`` in ``layout``) or
    ``reference`` (the bare chain; ``processes`` 4 or 1, ``executor`` rclpy or lean).
    """

    label: str
    mode: str
    kind: str
    recorder: bool = False
    monitor: bool = False
    processes: int = 4
    executor: str = 'rclpy'
    layout: VehicleLayout | None = None

    @property
    def _reference_processes(self) -> int:
        """The chain compared with: one process for a one-process run, else the 4 processes."""
        one = self.kind == 'loop' or (self.layout is not None and self.layout.one_process)
        return 1 if one else 4

    @property
    def reference(self) -> str | None:
        """Label of the reference this configuration is compared with (None for a reference)."""
        if self.kind == 'reference':
            return None
        return reference_label(self.mode, self._reference_processes, 'rclpy')

    @property
    def lean_reference(self) -> str | None:
        if self.kind == 'reference':
            return None
        return reference_label(self.mode, self._reference_processes, 'lean')


def reference_label(mode: str, processes: int, executor: str) -> str:
    """``reference real_time, 4 processes`` (``, lean executor`` with the package's executor)."""
    text = f'reference {mode}, {processes} process{"es" if processes > 1 else ""}'
    return text + (', lean executor' if executor == 'lean' else '')


def our_configs(mode: str, monitor: bool) -> list[Config]:
    """Our configurations of one loop mode, in run order."""
    if mode == 'real_time':
        configs = [
            Config('real_time, 4 processes', mode, 'graph'),
            Config('real_time, 5 processes', mode, 'graph', recorder=True),
        ]
        if monitor:
            configs.append(
                Config(
                    'real_time, 5 processes + monitor', mode, 'graph', recorder=True, monitor=True
                )
            )
        return configs + [
            Config('real_time, 1 process', mode, 'loop'),
            Config('real_time, 1 process + recorder', mode, 'loop', recorder=True),
        ]
    return [
        Config('lock_step, 5 processes', mode, 'graph', recorder=True),
        Config('lock_step, 4 processes', mode, 'graph'),
        Config('lock_step, 1 process', mode, 'loop'),
        Config('lock_step, 1 process + recorder', mode, 'loop', recorder=True),
    ]


def vehicle_configs(mode: str) -> list[Config]:
    """The whole vehicle's configurations of one loop mode, in run order.

    The quarter car's 5-process graph first (the same configuration as without ``--vehicle``),
    then each layout of :data:`~suspension_ros.benchmarking.vehicle.LAYOUTS`, all recorded.
    """
    quarter = next(c for c in our_configs(mode, False) if c.label == f'{mode}, 5 processes')
    return [quarter] + [
        Config(f'{mode}, {layout.label}', mode, 'vehicle', recorder=True, layout=layout)
        for layout in VEHICLE_LAYOUTS
    ]


def reference_configs(mode: str, lean: bool) -> list[Config]:
    """The references of one loop mode: 4 processes and one process, each executor available."""
    return [
        Config(reference_label(mode, n, ex), mode, 'reference', processes=n, executor=ex)
        for ex in (('rclpy', 'lean') if lean else ('rclpy',))
        for n in (4, 1)
    ]


def run_plan(
    modes: list[str], monitor: bool, lean: bool, order: str, vehicle: bool = False
) -> list[tuple[Config, str]]:
    """(configuration, ``before``/``after``/``''``) in run order.

    Per mode: the references, ours (``vehicle``: :func:`vehicle_configs`), the references again.
    """
    plan: list[tuple[Config, str]] = []
    for mode in modes:
        refs = reference_configs(mode, lean) if order != 'none' else []
        plan += [(c, 'before') for c in refs]
        ours = vehicle_configs(mode) if vehicle else our_configs(mode, monitor)
        plan += [(c, '') for c in ours]
        if order == 'bracket':
            plan += [(c, 'after') for c in refs]
    return plan


def _common_args(mode: str, duration_s: float) -> list[str]:
    # Lock-step runs on the plant's step stamps; no node needs simulated time (no use_sim_time).
    return ['-p', f'loop_mode:={mode}', '-p', f'duration_s:={duration_s}']


def graph_specs(
    scenario: Path,
    mode: str,
    duration_s: float,
    recorder_bag: Path | None,
    monitor_out: Path | None,
    record_dir: Path | None = None,
) -> list[NodeCommand]:
    """One process per node: the observer(s) first, the plant (which gates the start) last.

    The monitor subscribes plant/state too, so the plant waits for it as well. With
    ``record_dir`` every loop node writes its run record there, a file of its own.
    """
    specs = []
    if monitor_out is not None:
        argv = (
            sys.executable,
            '-m',
            'suspension_ros.benchmarking.monitor',
            '--out',
            str(monitor_out),
        )
        specs.append(NodeCommand('monitor', argv))
    return specs + corner_commands(
        scenario,
        bag=recorder_bag,
        common_args=_common_args(mode, duration_s),
        observers=len(specs),
        record_dir=record_dir,
    )


def loop_specs(
    scenario: Path,
    mode: str,
    duration_s: float,
    recorder_bag: Path | None,
    record_dir: Path | None = None,
) -> list[NodeCommand]:
    """The one-process option: ``suspension_loop``; ``--record-dir``: a record per loop node."""
    return [
        loop_command(
            scenario,
            bag=recorder_bag,
            common_args=_common_args(mode, duration_s),
            record_dir=record_dir,
        )
    ]


def vehicle_specs(
    layout: VehicleLayout, scenario: Path, mode: str, duration_s: float, bag: Path, run_dir: Path
) -> list[NodeCommand]:
    """The vehicle's processes as ``launch/full_car.launch.yaml`` starts them in ``layout``.

    Every loop node writes its run record in ``run_dir``; the duration and the record paths go
    in a params overlay there (:func:`~suspension_ros.benchmarking.vehicle.write_overlay`), the
    launch file's generated params files in ``run_dir/params``. Each process is labelled by its
    namespace and name (``front_left/road_generator``).
    """
    overlay = write_overlay(run_dir / 'overlay.yaml', layout, duration_s, run_dir)
    params_dir = run_dir / 'params'
    params_dir.mkdir(exist_ok=True)
    return launch_commands(
        params_dir,
        layout.launch_arguments(mode, scenario, overlay, bag),
        launch_file=launch_path(FULL_CAR_LAUNCH),
        qualified_labels=True,
    )


def reference_specs(
    mode: str, steps: int, processes: int, executor: str, record_dir: Path
) -> list[NodeCommand]:
    """The bare chain: responders first, the plant (which gates the start) last; or one process.

    Every node writes its run record in ``record_dir``, named after the node.
    """
    base = (
        sys.executable,
        '-m',
        REFERENCE_MODULE,
        '--shape',
        mode,
        '--steps',
        str(steps),
        '--executor',
        executor,
        '--record-dir',
        str(record_dir),
    )
    if processes == 1:
        return [NodeCommand('reference', (*base, '--role', 'all'))]
    specs = [
        NodeCommand(f'reference_{r}', (*base, '--role', r))
        for r in ('road', 'controller', 'actuator')
    ]
    return specs + [NodeCommand(REFERENCE_PLANT, (*base, '--role', 'plant'))]


def probe_lean_executor() -> tuple[bool, str]:
    """Whether the package's lean executor exists (a child asks: this one never imports rclpy)."""
    try:
        done = subprocess.run(
            (sys.executable, '-m', REFERENCE_MODULE, '--probe-executor'),
            capture_output=True,
            text=True,
            timeout=60,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return False, f'probe failed: {exc}'
    text = done.stdout.strip() or done.stderr.strip() or '-'
    return done.returncode == 0, text.splitlines()[-1]


def _run_dir(run_dir: Path, label: str, when: str) -> Path:
    name = label.replace(', ', '_').replace(' + ', '_').replace(' ', '_') + (
        f'_{when}' if when else ''
    )
    d = run_dir / name
    d.mkdir(parents=True)
    return d


def _failures(label: str, children: list[ChildResult], followers: tuple[str, ...]) -> list[str]:
    stopped = ' after the benchmark stopped it (it did not exit by itself)'
    return [
        f'{label}: {c.name} exited with {c.returncode}{stopped if c.signalled else ""}; '
        f'see {c.log_path}'
        for c in children
        if c.returncode != 0 or (c.signalled and c.name not in followers)
    ]


def run_reference(
    config: Config, when: str, args: argparse.Namespace, run_dir: Path
) -> tuple[dict[str, Any], list[str]]:
    """Run one reference chain and analyse its plant's record; one run's result and problems."""
    env = local_dds_env()
    domain = int(env['ROS_DOMAIN_ID'])
    label = f'{config.label} ({when})' if when else config.label
    d = _run_dir(run_dir, config.label, when)
    steps = int(round(args.duration / args.time_step))
    specs = reference_specs(config.mode, steps, config.processes, config.executor, d)
    # Real-time responders answer until the plant has gone: they are told to stop once it exited.
    # Lock-step responders end by themselves after the last step.
    followers = (
        tuple(sp.label for sp in specs if sp.label != REFERENCE_PLANT)
        if config.mode == 'real_time' and config.processes > 1
        else ()
    )
    timeout = args.timeout if args.timeout else 3 * args.duration + 60
    print(
        f'[benchmark] {label}: ROS_DOMAIN_ID={domain}, {len(specs)} processes, logs in {d}',
        file=sys.stderr,
        flush=True,
    )
    machine = MachineSamples()
    children = run_children(
        specs,
        env,
        d,
        timeout,
        followers=followers,
        machine=machine,
        anchor=specs[-1].label,
    )
    problems = _failures(label, children, followers)
    result: dict[str, Any] = {
        'when': when,
        'domain_id': domain,
        'processes': _process_summary(children),
        'published': published_counts(d, REFERENCE_NODES),
    }
    record_path = record_file(d, REFERENCE_PLANT)
    try:
        if config.mode == 'lock_step':
            span = load_loop_span(record_path)
            if span is None:
                raise ValueError(f'no run record from the reference plant ({record_path})')
            result.update(analyze_reference_lock_step(span, children, machine))
        else:
            record = load_timing_record(record_path)
            if record is None:
                raise ValueError(f'no timing record from the reference plant ({record_path})')
            result['timing'] = analyze_timing(record, children, machine)
    except (OSError, ValueError, KeyError) as exc:
        problems.append(f'{label}: analysis failed: {exc}')
        result['error'] = str(exc)
    return result, problems


def _our_specs(
    config: Config, args: argparse.Namespace, d: Path, bag: Path | None, mon: Path | None
) -> list[NodeCommand]:
    """The processes of one of our configurations; every loop node writes its run record in d."""
    if config.layout is not None:
        assert bag is not None, 'a vehicle run is always recorded'
        return vehicle_specs(
            config.layout, args.vehicle_scenario, config.mode, args.duration, bag, d
        )
    if config.kind == 'loop':
        return loop_specs(args.scenario, config.mode, args.duration, bag, d)
    return graph_specs(args.scenario, config.mode, args.duration, bag, mon, d)


def _run_timeout(config: Config, args: argparse.Namespace) -> float:
    """Wall time after which a run is stopped: ``--timeout``, else a multiple of the duration.

    The whole vehicle in lock-step runs far slower than real time on 2 cores (60-100 steps/s
    here), hence its larger allowance.
    """
    if args.timeout:
        return args.timeout
    if config.layout is not None:
        return VEHICLE_TIMEOUT_PER_S * args.duration + 120
    return 3 * args.duration + 60


def run_configuration(
    config: Config, args: argparse.Namespace, run_dir: Path
) -> tuple[dict[str, Any], list[str]]:
    """Run one of our configurations and analyse it; returns the result and problems seen."""
    label, mode, recorder, monitor = config.label, config.mode, config.recorder, config.monitor
    env = local_dds_env()
    domain = int(env['ROS_DOMAIN_ID'])
    d = _run_dir(run_dir, label, '')
    bag = d / 'bag' if recorder else None
    mon = d / 'monitor.npz' if monitor else None
    # Every mode, every loop node: a run record in d (what it published); the plant's also says
    # when its loop started and ended (and, in real time, its ticks).
    timing_path = record_file(d, FULL_CAR_PLANT_NODE if config.layout else PLANT)
    try:
        specs = _our_specs(config, args, d, bag, mon)
    except LaunchError as exc:
        not_run = {'mode': mode, 'kind': config.kind, 'error': str(exc)}
        return not_run, [f'{label}: not run: {exc}']
    timeout = _run_timeout(config, args)
    print(
        f'[benchmark] {label}: ROS_DOMAIN_ID={domain}, {len(specs)} processes, logs in {d}',
        file=sys.stderr,
        flush=True,
    )
    machine = MachineSamples()
    if config.layout is not None:
        anchor = config.layout.plant_process
    else:
        anchor = LOOP_EXECUTABLE if config.kind == 'loop' else PLANT
    children = run_children(
        specs, env, d, timeout, followers=('monitor',), machine=machine, anchor=anchor
    )
    problems = _failures(label, children, ('monitor',))
    base: dict[str, Any] = {
        'mode': mode,
        'kind': config.kind,
        'reference': config.reference,
        'lean_reference': config.lean_reference,
        'domain_id': domain,
        'processes': _process_summary(children),
    }
    if config.layout is not None:
        base['layout'] = config.layout.label
    plant = plant_child(children)
    span = load_loop_span(timing_path)
    expected = int(round(args.duration / args.time_step))
    if span is None:
        problems.append(
            f'{label}: no run record from the plant ({timing_path}); see {plant.log_path}'
        )
        return {**base, 'error': 'no run record from the plant'}, problems
    if span.start_ns is None:
        problems.append(f'{label}: the plant never started its loop; see {plant.log_path}')
        return {**base, 'error': 'plant did not start'}, problems
    steps = span.planned_steps
    if steps != expected:
        problems.append(
            f'{label}: the plant ran {steps} steps, expected {expected} '
            '(duration_s override not applied?)'
        )
    result = dict(base)
    if config.layout is not None:
        published = vehicle_published_counts(d, config.layout)
        unrecorded = missing_records(config.layout, published)
    else:
        published = published_counts(d)
        unrecorded = [n for n in LOOP_NODES if n not in published]
    result['published'] = published
    if unrecorded:
        # Their topics' loss is then unknown ('-'): say why.
        problems.append(f'{label}: no run record from {", ".join(unrecorded)} in {d}')
    try:
        if config.layout is not None:
            result.update(
                _analyze_vehicle(
                    config.layout, mode, children, span, bag, timing_path, published, machine
                )
            )
        elif mode == 'lock_step':
            streams = read_bag_streams(bag) if bag else None
            result.update(analyze_lock_step(children, span, streams, machine, published))
        else:
            record = load_timing_record(timing_path)
            if record is None:
                result['timing_note'] = (
                    f'no timing record from the plant ({timing_path} absent or incomplete)'
                )
            else:
                result['timing'] = analyze_timing(record, children, machine)
            if bag is None and mon is None:
                result['unobserved'] = analyze_real_time_unobserved(children, span, machine)
            if bag is not None:
                result['recorder'] = analyze_real_time(
                    read_bag_streams(bag), 'recorder', span, children, machine, published
                )
            if mon is not None:
                mon_streams = read_monitor_streams(mon)
                result['monitor'] = analyze_real_time(
                    mon_streams, 'monitor', span, children, machine, published
                )
                if bag is not None:
                    result['recorder_vs_monitor'] = recorder_vs_monitor(
                        read_bag_streams(bag), mon_streams
                    )
    except (OSError, ValueError, KeyError) as exc:
        problems.append(f'{label}: analysis failed: {exc}')
        result['error'] = str(exc)
    return result, problems


def _analyze_vehicle(
    layout: VehicleLayout,
    mode: str,
    children: list[ChildResult],
    span: LoopSpan,
    bag: Path | None,
    timing_path: Path,
    published: dict[str, int],
    machine: MachineSamples,
) -> dict[str, Any]:
    """A vehicle run: lock-step steps/s, or the plant's tick timing; loss bag vs run records.

    ``published``: messages per node from the run records
    (:func:`~suspension_ros.benchmarking.vehicle.vehicle_published_counts`).
    """
    if bag is None:
        raise ValueError('a vehicle run has no bag to count its messages in')
    streams = read_bag_streams(bag)
    if mode == 'lock_step':
        return analyze_lock_step(children, span, streams, machine, published, layout.publishers())
    recorded = {topic: int(s.arrival.size) for topic, s in streams.items()}
    record = load_timing_record(timing_path)
    return analyze_vehicle_real_time(record, span, children, recorded, published, layout, machine)


def _process_summary(children: list[ChildResult]) -> dict[str, Any]:
    return {
        c.name: {
            'returncode': c.returncode,
            'wall_s': c.wall_s,
            'cpu_s': c.cpu_s,
            'log': str(c.log_path),
        }
        for c in children
    }


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return '-'


def machine_info() -> dict[str, Any]:
    """What the numbers were measured on."""
    model = '-'
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                model = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    return {
        'date': time.strftime('%Y-%m-%d %H:%M:%S %Z'),
        'nproc': os.cpu_count(),
        'cpu_model': model,
        'kernel': platform.release(),
        'python': platform.python_version(),
        'rclpy': _version('ros-kilted-rclpy'),
        'rmw_fastrtps_cpp': _version('ros-kilted-rmw-fastrtps-cpp'),
        'fastdds': _version('ros-fastdds'),
        'rosbags': _version('rosbags'),
    }


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``suspension-benchmark``."""
    p = argparse.ArgumentParser(prog='suspension-benchmark', description=__doc__.splitlines()[0])
    p.add_argument(
        '--duration',
        type=float,
        default=10.0,
        metavar='S',
        help='simulated/real seconds per run (default 10)',
    )
    p.add_argument(
        '--modes',
        default='real_time,lock_step',
        help='comma-separated: real_time, lock_step (default both)',
    )
    p.add_argument(
        '--scenario',
        type=Path,
        help=f"params file (default: {DEFAULT_SCENARIO} of the package's config/)",
    )
    p.add_argument(
        '--vehicle',
        nargs='?',
        type=Path,
        const=True,
        default=None,
        metavar='FILE',
        help='run the whole vehicle (launch/full_car.launch.yaml): 14 processes, the vehicle '
        'controller layout (11), one process + recorder, beside the quarter car\'s 5-process '
        f'graph and the references; FILE: its scenario (default: {DEFAULT_VEHICLE_SCENARIO} of '
        "the package's config/). A vehicle file given as --scenario selects this too",
    )
    p.add_argument(
        '--offline',
        action='store_true',
        help='instead: the offline loop (simulate) beside solve_ivp and a bare RK4 loop, in this '
        'process (suspension_ros/benchmarking/offline_loop.py); --scenario, --duration, --json, '
        '--markdown apply',
    )
    p.add_argument(
        '--analysis',
        action='store_true',
        help='instead: how fast a long quarter-car bag is analysed, beside rosbags alone '
        '(its own options: suspension-benchmark --analysis --help)',
    )
    p.add_argument(
        '--time-step',
        type=float,
        default=0.001,
        metavar='S',
        help="the scenario's time_step_s, to check the plant's step count (default 0.001)",
    )
    p.add_argument(
        '--repeat',
        type=int,
        default=1,
        metavar='K',
        help='run the whole set of configurations K times, interleaved, and report the spread '
        '(default 1)',
    )
    p.add_argument(
        '--no-monitor', action='store_true', help='skip the real-time run with the monitor process'
    )
    p.add_argument(
        '--reference',
        choices=REFERENCE_ORDERS,
        default='bracket',
        help='bracket: the bare rclpy references before and after our runs of each mode '
        '(default); '
        'before: only before; none: no reference (no ratios)',
    )
    p.add_argument(
        '--out',
        type=Path,
        help='keep bags, monitor records, logs and results.json under DIR '
        '(default: a temporary folder)',
    )
    p.add_argument(
        '--timeout',
        type=float,
        default=0.0,
        metavar='S',
        help='stop a run after S s (default 3 x duration + 60)',
    )
    p.add_argument(
        '--from-results',
        type=Path,
        metavar='FILE',
        help='run nothing: print the report of a results.json that an earlier --out run saved',
    )
    batch_benchmark.add_arguments(p)
    out = p.add_mutually_exclusive_group()
    out.add_argument('--json', action='store_true', help='print the results as JSON')
    out.add_argument(
        '--markdown', action='store_true', help='print Markdown tables (for docs/benchmark.md)'
    )
    return p


def _json_safe(x: Any) -> Any:
    if isinstance(x, float) and math.isnan(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    return x


def _nan_for_none(x: Any) -> Any:
    """Inverse of :func:`_json_safe` for the report: JSON null back to NaN."""
    if x is None:
        return math.nan
    if isinstance(x, dict):
        return {k: _nan_for_none(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_nan_for_none(v) for v in x]
    return x


def print_report(doc: dict[str, Any], markdown: bool) -> None:
    """The text or Markdown report of a results document: each repetition, then the spread."""
    info, repetitions = doc['machine'], doc['repetitions']
    header = (
        f"{doc['command'].strip()}  ({info['date']}; {info['nproc']} x {info['cpu_model']}; "
        f"Python {info['python']}, "
        f"rclpy {info['rclpy']}, rmw_fastrtps_cpp {info['rmw_fastrtps_cpp']}, Fast DDS "
        f"{info['fastdds']})"
    )
    for i, results in enumerate(repetitions):
        ok = {k: v for k, v in results.items() if 'error' not in v}
        title = (
            header
            if len(repetitions) == 1
            else f'{header}\nrepetition {i + 1} of {len(repetitions)}'
        )
        print(format_report(ok, title, markdown))
    if len(repetitions) > 1:
        h = '### ' if markdown else '== '
        print(f'{h}spread over {len(repetitions)} repetitions\n')
        print(
            spread_table(
                [{k: v for k, v in r.items() if 'error' not in v} for r in repetitions], markdown
            )
        )


def scenarios(scenario: Path | None, vehicle: Path | bool | None) -> tuple[Path, Path | None]:
    """(the quarter car's scenario, the vehicle's or None), resolved, from the two options.

    ``--scenario`` names the quarter car's, unless it is a vehicle scenario (a ``full_car_plant``
    section): then it is the vehicle's and selects the vehicle plan. ``--vehicle`` alone takes
    the package's :data:`~suspension_ros.benchmarking.vehicle.DEFAULT_VEHICLE_SCENARIO`; the
    quarter car then runs the package's default scenario.

    Raises
    ------
    FileNotFoundError
        A scenario file does not exist.
    ValueError
        Both options name a vehicle scenario.
    SuspensionError
        The package's config/ is not found, or a file cannot be read as a params file.
    """
    vehicle_file = vehicle if isinstance(vehicle, Path) else None
    if scenario is not None and scenario.is_file() and is_vehicle_scenario(scenario):
        if vehicle_file is not None:
            raise ValueError(
                f'--scenario {scenario} is a vehicle scenario and --vehicle {vehicle_file} names '
                'another; give the vehicle one once'
            )
        vehicle_file, scenario = scenario, None
    elif vehicle_file is None and vehicle:
        vehicle_file = config_path(DEFAULT_VEHICLE_SCENARIO)
    quarter = scenario or config_path(DEFAULT_SCENARIO)
    for path in (quarter, vehicle_file):
        if path is not None and not path.is_file():
            raise FileNotFoundError(f'scenario {path} not found')
    return quarter.resolve(), None if vehicle_file is None else vehicle_file.resolve()


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark (or report a saved one); 0, or 1 with problems, or 2 for bad usage."""
    given = sys.argv[1:] if argv is None else list(argv)
    if '--analysis' in given:  # docs/benchmark.md, "Bag analysis throughput"
        return analysis_throughput.main([a for a in given if a != '--analysis'])
    args = build_parser().parse_args(argv)
    if args.from_results is not None:
        try:
            doc = json.loads(args.from_results.read_text())
        except (OSError, ValueError) as exc:
            print(f'suspension-benchmark: cannot read {args.from_results}: {exc}', file=sys.stderr)
            return EXIT_USAGE
        doc['repetitions'] = _nan_for_none(doc['repetitions'])
        if args.json:
            print(json.dumps(_json_safe(doc), indent=2))
        else:
            print_report(doc, args.markdown)
        return 0
    if args.batch:
        return batch_benchmark.run(args)
    modes = [m.strip() for m in args.modes.split(',') if m.strip()]
    bad = [m for m in modes if m not in MODES]
    if bad or not modes:
        print(
            f'suspension-benchmark: --modes: unknown {bad or modes}; choose from '
            f'{", ".join(MODES)}',
            file=sys.stderr,
        )
        return EXIT_USAGE
    if args.repeat < 1:
        print('suspension-benchmark: --repeat must be >= 1', file=sys.stderr)
        return EXIT_USAGE
    if args.duration <= 0:
        print('suspension-benchmark: --duration must be > 0', file=sys.stderr)
        return EXIT_USAGE
    if args.offline:
        info = machine_info()
        header = (
            f'suspension-benchmark {" ".join(argv if argv is not None else sys.argv[1:])}  '
            f'({info["date"]}; {info["nproc"]} x {info["cpu_model"]}; Python {info["python"]}, '
            f'numpy {_version("numpy")}, scipy {_version("scipy")})'
        )
        scenario = args.scenario or config_path(DEFAULT_SCENARIO)
        return main_offline(scenario, args.duration, header, args.json, args.markdown)
    try:
        args.scenario, args.vehicle_scenario = scenarios(args.scenario, args.vehicle)
    except (SuspensionError, FileNotFoundError, ValueError) as exc:
        print(f'suspension-benchmark: {exc}', file=sys.stderr)
        return EXIT_USAGE
    lean, lean_text = (
        probe_lean_executor()
        if args.reference != 'none'
        else (False, 'not probed (--reference none)')
    )
    print(f'[benchmark] lean executor: {lean_text}', file=sys.stderr, flush=True)
    vehicle = args.vehicle_scenario is not None
    plan = run_plan(modes, not args.no_monitor, lean, args.reference, vehicle)

    tmp = None
    if args.out is None:
        tmp = tempfile.TemporaryDirectory(prefix='suspension-benchmark-')
        run_dir = Path(tmp.name)
    else:
        run_dir = args.out / time.strftime('benchmark-%Y%m%d-%H%M%S')
        n = 1
        while run_dir.exists():
            n += 1
            run_dir = args.out / f'{time.strftime("benchmark-%Y%m%d-%H%M%S")}-{n}'
    info = machine_info()
    info['lean_executor'] = lean_text if lean else f'none ({lean_text})'
    info['reference_order'] = args.reference
    repetitions: list[dict[str, Any]] = []
    problems: list[str] = []
    try:
        for rep in range(args.repeat):
            results: dict[str, Any] = {}
            rep_dir = run_dir / f'rep{rep + 1}' if args.repeat > 1 else run_dir
            for config, when in plan:
                if config.kind == 'reference':
                    run, p = run_reference(config, when, args, rep_dir)
                    entry = results.setdefault(
                        config.label,
                        {
                            'kind': 'reference',
                            'mode': config.mode,
                            'processes_in_chain': config.processes,
                            'executor': config.executor,
                            'runs': [],
                        },
                    )
                    entry['runs'].append(run)
                else:
                    results[config.label], p = run_configuration(config, args, rep_dir)
                problems += p
            repetitions.append(results)
    except KeyboardInterrupt:
        print('suspension-benchmark: interrupted', file=sys.stderr)
        return 130
    except (FileNotFoundError, LaunchError) as exc:
        print(f'suspension-benchmark: {exc}', file=sys.stderr)
        return EXIT_FAILURE
    finally:
        if tmp is not None:
            tmp.cleanup()

    command = 'suspension-benchmark ' + ' '.join(argv if argv is not None else sys.argv[1:])
    doc = {'command': command, 'machine': info, 'repetitions': repetitions, 'problems': problems}
    if args.out is not None:
        (run_dir / 'results.json').write_text(json.dumps(_json_safe(doc), indent=2) + '\n')
    if args.json:
        print(json.dumps(_json_safe(doc), indent=2))
    else:
        print_report(doc, args.markdown)
        if args.out is not None:
            print(f'\nbags, monitor records and logs: {run_dir}')
    for p in problems:
        print(f'problem: {p}', file=sys.stderr)
    return EXIT_FAILURE if problems else 0


if __name__ == '__main__':
    sys.exit(main())
