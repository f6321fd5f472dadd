"""``suspension-benchmark --analysis``: how fast a long quarter-car bag is analysed, as ratios.

One invocation writes a bag of ``--duration`` seconds (or takes ``--bag``) and measures, each
in a child process of its own so that its peak memory is its own (the child's ``VmHWM``, its
peak resident set: Linux carries a parent's peak into a child's ``ru_maxrss`` across fork and
exec, so ``ru_maxrss`` of a child forked by the parent that wrote the bag reads the parent's
500 MB; ``ru_maxrss`` is used where ``/proc`` is missing):

- ``rosbags read + deserialise``: the reference, ``AnyReader.messages()`` and
  ``deserialize_cdr`` of every loop message, nothing else;
- ``per message``: ``analyze_bag(streaming='always', bulk=False)``, the streaming analysis
  that decodes, joins and counts every message by itself (the analysis before the bulk decoder,
  kept as its fallback);
- ``bulk``: ``analyze_bag(streaming='always')``, what ``suspension-analyze`` runs on such a bag.

Throughput is loop messages per second of the analysis call (the bag opened, read and
analysed; the interpreter's start and imports not counted). The two analyses must agree: every
metric to a relative 1e-9 (round-off), the loss figures, rows and notes exactly; otherwise the
exit code is 1. Every figure is printed beside its ratio to the reference measured in the same
invocation, ratios first (docs/benchmark.md, "Bag analysis throughput").

The bag: the scenario (default ``config/iso8608_class_c.yaml``, a random road) simulated
offline for the duration and written with the bag writer's connections and custom data, each
message encoded by :mod:`suspension_ros.cdr` (the bytes ``write_run_bag`` writes, tested), which
is about twice as fast as building rosbags messages. No rclpy here.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from suspension_ros import cdr
from suspension_ros.analysis.bag import analyze_bag
from suspension_ros.bags.opening import open_bag
from suspension_ros.bags.reader import ROLES, RunBagStream
from suspension_ros.bags.writer import (
    CUSTOM_GRAVITY,
    CUSTOM_SOURCE,
    CUSTOM_STATIC_TIRE_LOAD,
    add_loop_connections,
    open_bag_writer,
    record_stamps_ns,
)
from suspension_ros.benchmarking.tables import format_table
from suspension_ros.core import names
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.scenario import load_scenario
from suspension_ros.launching.share import config_path

__all__ = [
    'DEFAULT_DURATION_S',
    'DEFAULT_SCENARIO',
    'MODES',
    'Measurement',
    'agreement',
    'build_parser',
    'main',
    'measure',
    'write_benchmark_bag',
]

#: Seconds of the bag written: 600 s at 1 kHz, five topics, 3,000,000 messages.
DEFAULT_DURATION_S = 600.0
#: In the package's config/: a random road, so that every metric has something to measure.
DEFAULT_SCENARIO = 'iso8608_class_c.yaml'
#: What each child measures, in run order, and its label in the table.
MODES = {
    'rosbags': 'rosbags read + deserialise',
    'per_message': 'analysis, per message',
    'bulk': 'analysis, bulk',
}
#: The reference every figure is a ratio to.
REFERENCE = 'rosbags'
#: Largest relative difference between the two analyses' metrics taken as round-off.
RELATIVE_TOLERANCE = 1e-9
EXIT_DISAGREE = 1
EXIT_USAGE = 2


def write_benchmark_bag(path: Path, scenario_path: Path, duration_s: float) -> tuple[Path, int]:
    """Simulate ``scenario_path`` for ``duration_s`` and write it as a loop bag at ``path``.

    The bag holds the five loop topics, one message per step each, as
    :func:`~suspension_ros.bags.writer.write_run_bag` writes them (same connections, stamps and
    bytes), and the gravity, static tire load and source in custom_data.

    Returns
    -------
    (Path, int)
        The bag and its number of messages.
    """
    scenario = load_scenario(scenario_path)
    record = simulate(scenario, duration_s)
    gravity = scenario.plant.gravity_m_s2
    custom = {CUSTOM_GRAVITY: repr(float(gravity)), CUSTOM_SOURCE: record.label}
    if record.static_tire_load_n is not None:
        custom[CUSTOM_STATIC_TIRE_LOAD] = repr(float(record.static_tire_load_n))
    writer = open_bag_writer(path, custom_data=custom)
    try:
        conns = add_loop_connections(writer)
        road = cdr.joint_state_encoder(('road',))
        plant = cdr.joint_state_encoder(('sprung', 'unsprung'))
        command = cdr.joint_state_encoder(('actuator',))
        actuator = cdr.joint_state_encoder(('force', 'demand'))
        c = {name: values.tolist() for name, values in record.channels().items()}
        topics = (
            names.ROAD_PROFILE,
            names.PLANT_STATE,
            names.BODY_IMU,
            names.CONTROLLER_COMMAND,
            names.ACTUATOR_STATE,
        )
        c_road, c_plant, c_imu, c_command, c_actuator = (conns[t] for t in topics)
        write = writer.write
        for k, stamp in enumerate(record_stamps_ns(record).tolist()):
            write(
                c_road,
                stamp,
                road.encode(stamp, (c['road_height_m'][k],), (c['road_rate_m_s'][k],), (0.0,)),
            )
            write(
                c_plant,
                stamp,
                plant.encode(
                    stamp,
                    (c['sprung_position_m'][k], c['unsprung_position_m'][k]),
                    (c['sprung_velocity_m_s'][k], c['unsprung_velocity_m_s'][k]),
                    (c['suspension_force_n'][k], c['tire_force_n'][k]),
                ),
            )
            # The IMU reads the specific force: acceleration plus gravity (the contract).
            imu_z = c['body_acceleration_m_s2'][k] + gravity
            write(c_imu, stamp, cdr.encode_imu(stamp, names.IMU_FRAME_ID, (0.0, 0.0, imu_z)))
            write(c_command, stamp, command.encode(stamp, (0.0,), (0.0,), (c['command_n'][k],)))
            write(
                c_actuator,
                stamp,
                actuator.encode(
                    stamp,
                    (c['actuator_force_n'][k], c['actuator_demand_n'][k]),
                    (0.0, 0.0),
                    (0.0, 0.0),
                ),
            )
    except BaseException:
        writer.close()
        raise
    writer.close()
    return path, 5 * len(record)


# -- the children --------------------------------------------------------------------------------


def _run_rosbags(bag: Path) -> dict[str, Any]:
    """Read and deserialise every loop message with rosbags alone."""
    with RunBagStream(bag) as stream:
        wanted = set(stream.topics.values())
    count = 0
    reader = open_bag(bag)
    try:
        connections = [c for c in reader.connections if c.topic in wanted]
        deserialize = reader.typestore.deserialize_cdr
        for connection, _, raw in reader.messages(connections=connections):
            deserialize(raw, connection.msgtype)
            count += 1
    finally:
        reader.close()
    return {'messages': count, 'roles': len(ROLES)}


def _run_analysis(bag: Path, bulk: bool) -> dict[str, Any]:
    """Analyse the bag streaming, in bulk or message by message."""
    with RunBagStream(bag) as stream:
        count = stream.message_count
    analysis = analyze_bag(bag, streaming='always', bulk=bulk)
    return {
        'messages': count,
        'metrics': analysis.metrics,
        'loss': {role: loss.as_dict() for role, loss in analysis.loss.items()},
        'info': analysis.info,
        'notes': analysis.notes,
    }


def child_main(mode: str, bag: Path) -> int:
    """In the child: run ``mode`` on ``bag`` and print its result as one JSON line.

    Everything is imported before the clock starts (this module imports the analysis).
    """
    started = time.perf_counter()
    result = _run_rosbags(bag) if mode == REFERENCE else _run_analysis(bag, mode == 'bulk')
    result['seconds'] = time.perf_counter() - started
    result['peak_rss_mb'] = _peak_rss_mb()
    print(json.dumps(_json_safe(result)))
    return 0


def _peak_rss_mb() -> float | None:
    """This process's peak resident set (``VmHWM`` of /proc/self/status), MB; None without it."""
    try:
        for line in Path('/proc/self/status').read_text().splitlines():
            if line.startswith('VmHWM:'):
                return int(line.split()[1]) / 1024.0  # kB
    except (OSError, ValueError, IndexError):
        pass
    return None


def _json_safe(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return repr(x)  # 'nan', 'inf': compared as text
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    return x


@dataclass(frozen=True)
class Measurement:
    """One child's run: what it measured, how long the call took, its peak memory."""

    mode: str
    messages: int
    seconds: float
    peak_rss_mb: float
    result: dict[str, Any]

    @property
    def rate(self) -> float:
        """Loop messages per second of the measured call."""
        return self.messages / self.seconds if self.seconds > 0 else math.nan


def measure(mode: str, bag: Path) -> Measurement:
    """Run ``mode`` on ``bag`` in a child process; its time and peak resident memory (module doc).

    Raises
    ------
    SuspensionError
        The child failed (its stderr is in the message).
    """
    env = dict(os.environ)
    paths = (str(_PACKAGE_ROOT), env.get('PYTHONPATH', ''))
    env['PYTHONPATH'] = os.pathsep.join(p for p in paths if p)
    with tempfile.TemporaryFile('w+') as out, tempfile.TemporaryFile('w+') as err:
        child = subprocess.Popen(
            [sys.executable, '-m', __name__, '--child', mode, str(bag)],
            stdout=out,
            stderr=err,
            env=env,
        )
        _, status, usage = os.wait4(child.pid, 0)
        child.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        text, errors = out.read(), err.read()
    if child.returncode != 0:
        raise SuspensionError(
            f'{MODES[mode]} on {bag} failed (exit {child.returncode}): {errors.strip()[-2000:]}'
        )
    result = json.loads(text.strip().splitlines()[-1])
    peak = result.get('peak_rss_mb')
    return Measurement(
        mode,
        int(result['messages']),
        float(result['seconds']),
        float(peak) if peak is not None else usage.ru_maxrss / 1024.0,  # KiB on Linux
        result,
    )


#: The folder holding the package, for the children's PYTHONPATH (the same code as the parent).
_PACKAGE_ROOT = Path(__file__).resolve().parents[2]


def agreement(per_message: dict[str, Any], bulk: dict[str, Any]) -> tuple[bool, str]:
    """Whether the two analyses agree (module docstring), and one line saying how."""
    problems = []
    worst = 0.0
    a, b = per_message['metrics'], bulk['metrics']
    if list(a) != list(b):
        problems.append(f'metric keys differ ({len(a)} and {len(b)})')
    for key in a.keys() & b.keys():
        x, y = a[key], b[key]
        if isinstance(x, (int, float)) and isinstance(y, (int, float)):
            scale = max(abs(x), abs(y))
            diff = abs(x - y) / scale if scale > 0 else 0.0
            worst = max(worst, diff)
            if diff > RELATIVE_TOLERANCE:
                problems.append(f'{key}: {x!r} and {y!r}')
        elif x != y:
            problems.append(f'{key}: {x!r} and {y!r}')
    for part in ('loss', 'notes'):
        if per_message[part] != bulk[part]:
            problems.append(f'{part} differ')
    info = {k: v for k, v in per_message['info'].items()}
    if info != bulk['info']:
        problems.append('reading info differs')
    if problems:
        return False, 'the analyses DISAGREE: ' + '; '.join(problems[:5])
    return True, (
        f'the analyses agree: {len(a)} metrics (largest relative difference {worst:.1e}), loss '
        'per topic, rows and notes'
    )


def report(
    runs: dict[str, Measurement],
    bag: Path,
    size_mb: float,
    seconds_of_bag: float | None,
    markdown: bool,
) -> str:
    """The title line and the table, ratios first."""
    ref = runs[REFERENCE]
    per_message = runs.get('per_message')
    header = [
        'path',
        'x rosbags',
        'x per message',
        'messages/s',
        'time [s]',
        'peak RSS [MB]',
    ]
    rows = []
    for mode, run in runs.items():
        rows.append(
            [
                MODES[mode],
                f'{run.rate / ref.rate:.2f}',
                f'{run.rate / per_message.rate:.2f}' if per_message is not None else '-',
                f'{run.rate:,.0f}',
                f'{run.seconds:.1f}',
                f'{run.peak_rss_mb:.0f}',
            ]
        )
    span = f', {seconds_of_bag:g} s at 1 kHz' if seconds_of_bag else ''
    title = f'{bag}: {ref.messages:,} loop messages{span}, {size_mb:.0f} MB'
    lines = [title, '', format_table(header, rows, markdown)]
    return '\n'.join(lines)


def _storage_files(bag: Path) -> list[Path]:
    if bag.is_file():
        return [bag]
    return sorted(p for p in bag.iterdir() if p.suffix in ('.mcap', '.db3'))


def build_parser() -> argparse.ArgumentParser:
    """The options of ``suspension-benchmark --analysis``."""
    p = argparse.ArgumentParser(
        prog='suspension-benchmark --analysis', description=__doc__.splitlines()[0]
    )
    p.add_argument(
        '--duration',
        type=float,
        default=DEFAULT_DURATION_S,
        metavar='S',
        help=f'seconds of the bag written (default {DEFAULT_DURATION_S:g}: 3,000,000 messages)',
    )
    p.add_argument('--bag', type=Path, help='analyse this quarter-car bag instead of writing one')
    p.add_argument(
        '--scenario',
        type=Path,
        help=f"scenario of the bag written (default: {DEFAULT_SCENARIO} of the package's config/)",
    )
    p.add_argument(
        '--out', type=Path, help='write the bag into DIR and keep it (default: a temporary folder)'
    )
    out = p.add_mutually_exclusive_group()
    out.add_argument('--json', action='store_true', help='print the measurements as JSON')
    out.add_argument('--markdown', action='store_true', help='print a Markdown table')
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark: 0, 1 when the analyses disagree, 2 for bad usage or a failed run."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ['--child']:
        return child_main(argv[1], Path(argv[2]))
    args = build_parser().parse_args(argv)
    if args.bag is None and not args.duration > 0:
        print('suspension-benchmark: --duration must be > 0', file=sys.stderr)
        return EXIT_USAGE
    tmp = None
    try:
        if args.bag is not None:
            bag, seconds = args.bag, None
            if not bag.exists():
                print(f'suspension-benchmark: --bag {bag}: no such bag', file=sys.stderr)
                return EXIT_USAGE
        else:
            if args.out is None:
                tmp = tempfile.TemporaryDirectory(prefix='suspension-benchmark-analysis-')
                folder = Path(tmp.name)
            else:
                folder = args.out
                folder.mkdir(parents=True, exist_ok=True)
            bag = folder / time.strftime(f'analysis-%Y%m%d-%H%M%S-{args.duration:g}s')
            scenario = args.scenario or config_path(DEFAULT_SCENARIO)
            started = time.perf_counter()
            print(f'[benchmark] writing {bag} ({args.duration:g} s) ...', file=sys.stderr)
            _, count = write_benchmark_bag(bag, scenario, args.duration)
            print(
                f'[benchmark] {count:,} messages written in {time.perf_counter() - started:.0f} s',
                file=sys.stderr,
            )
            seconds = args.duration
        size_mb = sum(p.stat().st_size for p in _storage_files(bag)) / 1e6
        runs = {}
        for mode in MODES:
            print(f'[benchmark] {MODES[mode]} ...', file=sys.stderr, flush=True)
            runs[mode] = measure(mode, bag)
    except (SuspensionError, OSError) as exc:
        print(f'suspension-benchmark: {exc}', file=sys.stderr)
        return EXIT_USAGE
    finally:
        if tmp is not None:
            tmp.cleanup()
    ok, line = agreement(runs['per_message'].result, runs['bulk'].result)
    if args.json:
        doc = {
            'bag': str(bag),
            'size_mb': size_mb,
            'runs': {
                mode: {
                    'messages': r.messages,
                    'seconds': r.seconds,
                    'messages_per_s': r.rate,
                    'peak_rss_mb': r.peak_rss_mb,
                }
                for mode, r in runs.items()
            },
            'agree': ok,
            'agreement': line,
        }
        print(json.dumps(doc, indent=2))
    else:
        print(report(runs, bag, size_mb, seconds, args.markdown))
        print()
        print(line)
    return 0 if ok else EXIT_DISAGREE


if __name__ == '__main__':
    sys.exit(main())
