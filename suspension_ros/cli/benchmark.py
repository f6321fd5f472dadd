"""``suspension-benchmark``: run the node graph for a set time and report rate, jitter, latency, loss, CPU.

Configurations, one after another in the same invocation (the machine is shared and noisy, so
compare within one invocation, as ratios):

- ``real_time, 4 processes``: road, plant, controller, actuator and no observer; only the plant's
  rate (N / its start log line -> its exit) and CPU are measured;
- ``real_time, 5 processes``: road, plant, controller, actuator, recorder, each on its 1 kHz
  timer; the recorder's bag is the observer (no process added to the graph);
- ``real_time, 5 processes + monitor``: the same plus a monitor process that records, per
  message, the DDS publication sequence number and DDS timestamps (exact loss, reception
  independent of an executor's delay); it costs CPU, and the ratios to the run without it say how
  much it disturbs (skip it with ``--no-monitor``);
- ``lock_step, 5 processes`` and ``lock_step, 4 processes``: the deterministic chain with and
  without the recorder, steps per second side by side.

Every child runs with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and ``ROS_DOMAIN_ID`` (the one
in the environment, else a random one in 1-100 per configuration). See docs/benchmark.md for what
each number means and how it is measured.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import random
import shutil
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path
from typing import Any

from suspension_ros.benchmarking.analysis import (
    analyze_lock_step, analyze_real_time, analyze_real_time_unobserved, plant_loop_times, read_bag_streams,
    read_monitor_streams, recorder_vs_monitor,
)
from suspension_ros.benchmarking.processes import ChildResult, ChildSpec, MachineSamples, run_children
from suspension_ros.benchmarking.report import format_report, spread_table

DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml'
MODES = ('real_time', 'lock_step')
NODES = ('road_generator', 'controller', 'actuator', 'quarter_car_plant')
#: rcutils' default console format, set explicitly: the plant's log lines give the lock-step timing.
LOG_FORMAT = '[{severity}] [{time}] [{name}]: {message}'
EXIT_FAILURE = 1
EXIT_USAGE = 2


def _executable(name: str) -> str:
    """A console script of this package: next to the running interpreter (the venv), else on PATH."""
    here = Path(sys.executable).parent / name
    found = str(here) if here.exists() else shutil.which(name)
    if found is None:
        raise FileNotFoundError(f'executable {name!r} not found next to {sys.executable} or on PATH')
    return found


def _env(domain_id: int) -> dict[str, str]:
    env = dict(os.environ)
    env.update(
        ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(domain_id),
        RCUTILS_CONSOLE_OUTPUT_FORMAT=LOG_FORMAT, PYTHONUNBUFFERED='1',
    )
    return env


def graph_specs(
    scenario: Path, mode: str, duration_s: float, recorder_bag: Path | None, monitor_out: Path | None
) -> list[ChildSpec]:
    """Command lines of one configuration: the observer(s) first, the plant (which gates the start) last."""
    common = ['--ros-args', '--params-file', str(scenario), '-p', f'loop_mode:={mode}', '-p', f'duration_s:={duration_s}']
    if mode == 'lock_step':
        common += ['-p', 'use_sim_time:=true']
    specs = []
    # Every other process subscribes plant/state (road, controller, actuator, and the observers);
    # the plant starts once it has matched all of them.
    subscribers = sum(1 for n in NODES if n != 'quarter_car_plant')
    if monitor_out is not None:
        specs.append(ChildSpec('monitor', (sys.executable, '-m', 'suspension_ros.benchmarking.monitor', '--out', str(monitor_out))))
        subscribers += 1
    if recorder_bag is not None:
        specs.append(ChildSpec('bag_recorder', (_executable('bag_recorder'), *common, '-p', f'bag_path:={recorder_bag}')))
        subscribers += 1
    for node in NODES:
        extra = ['-p', f'min_state_subscribers:={subscribers}'] if node == 'quarter_car_plant' else []
        specs.append(ChildSpec(node, (_executable(node), *common, *extra)))
    return specs


def _planned_steps(log_path: Path) -> int | None:
    """N as the plant announced it ('peers matched; starting N ... steps')."""
    for line in log_path.read_text(errors='replace').splitlines():
        if 'peers matched; starting' in line:
            word = line.split('starting', 1)[1].split()[0]
            return int(word) if word.isdigit() else None
    return None


def run_configuration(
    label: str, mode: str, recorder: bool, monitor: bool, args: argparse.Namespace, run_dir: Path
) -> tuple[dict[str, Any], list[str]]:
    """Run one configuration and analyse it; returns the result and problems seen."""
    domain = int(os.environ['ROS_DOMAIN_ID']) if os.environ.get('ROS_DOMAIN_ID') else random.SystemRandom().randint(1, 100)
    d = run_dir / label.replace(', ', '_').replace(' + ', '_').replace(' ', '_')
    d.mkdir(parents=True)
    bag = d / 'bag' if recorder else None
    mon = d / 'monitor.npz' if monitor else None
    specs = graph_specs(args.scenario, mode, args.duration, bag, mon)
    timeout = args.timeout if args.timeout else 3 * args.duration + 60
    print(f'[benchmark] {label}: ROS_DOMAIN_ID={domain}, {len(specs)} processes, logs in {d}', file=sys.stderr, flush=True)
    machine = MachineSamples()
    children = run_children(specs, _env(domain), d, timeout, followers=('monitor',), machine=machine,
                            anchor='quarter_car_plant')
    problems = [
        f'{label}: {c.name} exited with {c.returncode}{" after the benchmark stopped it (it did not exit by itself)" if c.signalled else ""}; see {c.log_path}'
        for c in children if c.returncode != 0 or (c.signalled and c.name != 'monitor')
    ]
    plant = next(c for c in children if c.name == 'quarter_car_plant')
    steps = _planned_steps(plant.log_path)
    expected = int(round(args.duration / args.time_step))
    if steps is None:
        problems.append(f'{label}: the plant never started its loop; see {plant.log_path}')
        return {'error': 'plant did not start', 'processes': _process_summary(children)}, problems
    if steps != expected:
        problems.append(f'{label}: the plant ran {steps} steps, expected {expected} (duration_s override not applied?)')
    result: dict[str, Any] = {'mode': mode, 'domain_id': domain, 'processes': _process_summary(children)}
    try:
        if mode == 'lock_step':
            result.update(analyze_lock_step(children, steps, read_bag_streams(bag) if bag else None, machine))
            _, end = plant_loop_times(plant.log_path)
            if end is None:
                problems.append(f"{label}: no 'run complete' line from the plant; timing from its process lifetime")
        elif bag is None and mon is None:
            result['unobserved'] = analyze_real_time_unobserved(children, steps, machine)
        else:
            if bag is not None:
                result['recorder'] = analyze_real_time(read_bag_streams(bag), 'recorder', steps, children, machine)
            if mon is not None:
                mon_streams = read_monitor_streams(mon)
                result['monitor'] = analyze_real_time(mon_streams, 'monitor', steps, children, machine)
                if bag is not None:
                    result['recorder_vs_monitor'] = recorder_vs_monitor(read_bag_streams(bag), mon_streams)
    except (OSError, ValueError, KeyError) as exc:
        problems.append(f'{label}: analysis failed: {exc}')
        result['error'] = str(exc)
    return result, problems


def _process_summary(children: list[ChildResult]) -> dict[str, Any]:
    return {c.name: {'returncode': c.returncode, 'wall_s': c.wall_s, 'cpu_s': c.cpu_s, 'log': str(c.log_path)} for c in children}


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
    p = argparse.ArgumentParser(prog='suspension-benchmark', description=__doc__.splitlines()[0])
    p.add_argument('--duration', type=float, default=10.0, metavar='S', help='simulated/real seconds per run (default 10)')
    p.add_argument('--modes', default='real_time,lock_step', help='comma-separated: real_time, lock_step (default both)')
    p.add_argument('--scenario', type=Path, default=DEFAULT_SCENARIO, help='params file (default config/quarter_car_bump.yaml)')
    p.add_argument('--time-step', type=float, default=0.001, metavar='S',
                   help="the scenario's time_step_s, to check the plant's step count (default 0.001)")
    p.add_argument('--repeat', type=int, default=1, metavar='K',
                   help='run the whole set of configurations K times, interleaved, and report the spread (default 1)')
    p.add_argument('--no-monitor', action='store_true', help='skip the real-time run with the monitor process')
    p.add_argument('--out', type=Path,
                   help='keep bags, monitor records, logs and results.json under DIR (default: a temporary folder)')
    p.add_argument('--timeout', type=float, default=0.0, metavar='S', help='stop a run after S s (default 3 x duration + 60)')
    p.add_argument('--from-results', type=Path, metavar='FILE',
                   help='run nothing: print the report of a results.json that an earlier --out run saved')
    out = p.add_mutually_exclusive_group()
    out.add_argument('--json', action='store_true', help='print the results as JSON')
    out.add_argument('--markdown', action='store_true', help='print Markdown tables (for docs/benchmark.md)')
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
    """The text or Markdown report of a results document (one section per repetition, then the spread)."""
    info, repetitions = doc['machine'], doc['repetitions']
    header = (
        f"{doc['command'].strip()}  ({info['date']}; {info['nproc']} x {info['cpu_model']}; Python {info['python']}, "
        f"rclpy {info['rclpy']}, rmw_fastrtps_cpp {info['rmw_fastrtps_cpp']}, Fast DDS {info['fastdds']})"
    )
    for i, results in enumerate(repetitions):
        ok = {k: v for k, v in results.items() if 'error' not in v}
        title = header if len(repetitions) == 1 else f'{header}\nrepetition {i + 1} of {len(repetitions)}'
        print(format_report(ok, title, markdown))
    if len(repetitions) > 1:
        h = '### ' if markdown else '== '
        print(f'{h}spread over {len(repetitions)} repetitions\n')
        print(spread_table([{k: v for k, v in r.items() if 'error' not in v} for r in repetitions], markdown))


def main(argv: list[str] | None = None) -> int:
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
    modes = [m.strip() for m in args.modes.split(',') if m.strip()]
    bad = [m for m in modes if m not in MODES]
    if bad or not modes:
        print(f'suspension-benchmark: --modes: unknown {bad or modes}; choose from {", ".join(MODES)}', file=sys.stderr)
        return EXIT_USAGE
    if args.repeat < 1:
        print('suspension-benchmark: --repeat must be >= 1', file=sys.stderr)
        return EXIT_USAGE
    if args.duration <= 0:
        print('suspension-benchmark: --duration must be > 0', file=sys.stderr)
        return EXIT_USAGE
    if not args.scenario.is_file():
        print(f'suspension-benchmark: scenario {args.scenario} not found', file=sys.stderr)
        return EXIT_USAGE
    args.scenario = args.scenario.resolve()
    configs = []
    if 'real_time' in modes:
        configs.append(('real_time, 4 processes', 'real_time', False, False))
        configs.append(('real_time, 5 processes', 'real_time', True, False))
        if not args.no_monitor:
            configs.append(('real_time, 5 processes + monitor', 'real_time', True, True))
    if 'lock_step' in modes:
        configs += [('lock_step, 5 processes', 'lock_step', True, False), ('lock_step, 4 processes', 'lock_step', False, False)]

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
    repetitions: list[dict[str, Any]] = []
    problems: list[str] = []
    try:
        for rep in range(args.repeat):
            results: dict[str, Any] = {}
            rep_dir = run_dir / f'rep{rep + 1}' if args.repeat > 1 else run_dir
            for label, mode, recorder, monitor in configs:
                results[label], p = run_configuration(label, mode, recorder, monitor, args, rep_dir)
                problems += p
            repetitions.append(results)
    except KeyboardInterrupt:
        print('suspension-benchmark: interrupted', file=sys.stderr)
        return 130
    except FileNotFoundError as exc:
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
