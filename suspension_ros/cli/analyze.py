"""``suspension-analyze``: comfort, road holding, travel, transient and actuator metrics of bags.

Examples
--------
::

    suspension-analyze out/passive out/skyhook --baseline out/passive
    suspension-analyze corner.mcap --namespace front_left --format markdown
    suspension-analyze run --clearances 0.08 0.08 --plots out/figures --strict
    suspension-analyze drive.mcap --imu-topic /sensors/imu --travel-topic /suspension/travel

Every bag gets all of :func:`~suspension_ros.metrics.ride.full_metrics` and a per-topic message
loss section, from :func:`~suspension_ros.analysis.bag.analyze_bag` (bags with more than
``STREAM_THRESHOLD_MESSAGES`` loop messages are analysed streaming, in bounded memory); with
``--baseline``, the improvement of each bag over it (``metrics.comparison.improvements``, the
directions of the metric registry). This module parses the arguments and writes the output.

A whole vehicle's bag (``body/state`` and the corners ``front_left`` ... in the vehicle's
namespace; ``docs/full_car.md``) is analysed per corner, each as a quarter car, and for the body
(:func:`~suspension_ros.analysis.vehicle.analyze_vehicle_bag`): a table per corner and one for
the body, compared part by part with ``--baseline`` (``cli/analyze_vehicle_output.py``).
``--namespace CORNER`` reads one corner of it as a quarter-car bag. Vehicle and quarter-car bags
do not mix in one call. A quarter-car bag's output is what it always was.

A log from a real vehicle (a bag with an IMU and none of the loop topics, or any bag with
``--imu-topic``; :func:`~suspension_ros.analysis.vehicle_log.is_vehicle_log`) gets what it
supports (:func:`~suspension_ros.analysis.vehicle_log.analyze_log_bag`): ISO 2631-1 comfort of
the IMU, its PSDs, suspension travel with ``--travel-topic``, and what is left out with the
reason (``cli/analyze_log_output.py``); it does not mix with our bags in one call either.

Exit status: 0 on success, 1 with ``--strict`` when a lock-step bag lost, duplicated or reordered
any message, 2 on a user error (missing, damaged or unreadable bag, topic missing, bad arguments)
and with ``--strict`` when a bag holds NaN or infinite samples; the error is one line on stderr.

While a quarter-car bag is read, a progress bar (messages read / total, rate) is drawn on
stderr when stderr is a terminal (:class:`~suspension_ros.cli.progress.ProgressBar`; never in a
pipe or a file, nor with ``--no-progress``).

Non-finite samples (NaN, +-inf) are reported per topic and field (count, kinds, first time) as
notes on stderr, and the rows holding one are left out of the metrics, as rows with a lost
message are; ``info['nonfinite_rows']`` counts them. A bag with no finite row is an error.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from suspension_ros.analysis.bag import STREAM_THRESHOLD_MESSAGES, STREAMING_CHOICES, analyze_bag
from suspension_ros.analysis.bag_analysis import BagAnalysis
from suspension_ros.analysis.resampling import MAX_GAP_S
from suspension_ros.analysis.vehicle import VehicleAnalysis, analyze_vehicle_bag, vehicle_topics
from suspension_ros.analysis.vehicle_log import LogAnalysis, analyze_log_bag, is_vehicle_log
from suspension_ros.bags import ROLES
from suspension_ros.bags.loss import has_loss
from suspension_ros.bags.vehicle_reader import VehicleTopics
from suspension_ros.cli.analyze_log_output import log_report
from suspension_ros.cli.analyze_output import FORMATS, AnalysisReport, render
from suspension_ros.cli.analyze_vehicle_output import (
    part_gains,
    render_vehicle,
    vehicle_gains,
    vehicle_report,
)
from suspension_ros.cli.failure import fail
from suspension_ros.cli.progress import ProgressBar
from suspension_ros.core.errors import SuspensionError
from suspension_ros.metrics.comparison import improvements

PROG = 'suspension-analyze'
EXIT_LOSS = 1
EXIT_USAGE = 2


def _topic_override(text: str) -> tuple[str, str]:
    role, sep, name = text.partition('=')
    if not sep or not role or not name:
        raise argparse.ArgumentTypeError(
            f'expected ROLE=TOPIC (roles: {", ".join(ROLES)}), got {text!r}'
        )
    return role, name


def _clearance(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f'clearance must be a number in m, got {text!r}'
        ) from None
    if not (value > 0.0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f'clearance must be > 0 m, got {text!r}')
    return value


def _gap(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'gap must be a number in s, got {text!r}') from None
    if not (value > 0.0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f'gap must be > 0 s, got {text!r}')
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (also used to document the command)."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description='Ride comfort (ISO 2631-1), road holding, suspension travel, transient and '
        'actuator metrics of rosbag2 bags (MCAP or sqlite3, ours or ros2 bag record\'s), with '
        'message loss per topic; of a log from a real vehicle (an IMU, perhaps travel), what it '
        'supports and what it leaves out.',
    )
    parser.add_argument(
        'bags', nargs='+', metavar='BAG', help='bag directory (or a bare .mcap/.db3 file)'
    )
    parser.add_argument(
        '--baseline',
        metavar='BAG',
        help='bag to compare against (e.g. the passive run): adds improvement in %% '
        '(positive = better)',
    )
    parser.add_argument(
        '--format', choices=FORMATS, default=None, help='output format (default: table)'
    )
    parser.add_argument('--json', action='store_true', help='same as --format json')
    parser.add_argument(
        '--plots', metavar='DIR', type=Path, help='write PNG figures to DIR (created)'
    )
    parser.add_argument(
        '--namespace',
        metavar='NS',
        help='namespace of the corner to read when a bag holds several (front_left), or of '
        'the vehicle in a vehicle bag (default: found from body/state)',
    )
    parser.add_argument(
        '--topic',
        action='append',
        default=[],
        type=_topic_override,
        metavar='ROLE=TOPIC',
        help=f'read ROLE from TOPIC instead of the default name (roles: {", ".join(ROLES)}); '
        'repeatable',
    )
    parser.add_argument(
        '--weighting',
        choices=('wk', 'wd'),
        default='wk',
        help='ISO 2631-1 weighting of the body acceleration: wk (vertical, default) or wd '
        '(horizontal)',
    )
    parser.add_argument(
        '--clearances',
        nargs=2,
        type=_clearance,
        metavar=('C', 'R'),
        help='bump stop clearances in m, compression C and rebound R (> 0): adds the time on '
        'the stops',
    )
    parser.add_argument(
        '--strict',
        action='store_true',
        help='exit 1 when a lock-step bag has any loss (gap, duplicate, disorder); exit 2 when a '
        'bag holds NaN or infinite samples (without it they are reported and their rows left out '
        'of the metrics)',
    )
    parser.add_argument(
        '--imu-topic',
        metavar='NAME',
        help='a log from a real vehicle: the sensor_msgs/Imu topic to analyse (needed when the '
        'bag has several; found by itself when it has one); reads the bag as a vehicle log',
    )
    parser.add_argument(
        '--travel-topic',
        metavar='TOPIC',
        help='a vehicle log: a sensor_msgs/JointState topic whose joint positions are suspension '
        'travel in m (one part per joint, about its mean)',
    )
    parser.add_argument(
        '--max-gap-s',
        type=_gap,
        default=MAX_GAP_S,
        metavar='S',
        help='a vehicle log: the longest gap between samples bridged by linear interpolation, s '
        f'(default {MAX_GAP_S:g}); a longer gap is refused',
    )
    parser.add_argument(
        '--streaming',
        choices=STREAMING_CHOICES,
        default='auto',
        help='bounded-memory streaming analysis: auto (bags over '
        f'{STREAM_THRESHOLD_MESSAGES} messages), always, never',
    )
    parser.add_argument(
        '--no-progress',
        action='store_true',
        help='no progress bar while a bag is read (it is drawn on stderr only when stderr is a '
        'terminal)',
    )
    return parser


def _note(message: str) -> None:
    print(f'{PROG}: note: {message}', file=sys.stderr)


def _print_and_plot(
    text: str, folder: Path | None, plots: Callable[[Path], Iterable[str]]
) -> int | None:
    """Print the report, then write the figures of ``--plots``; None to go on, else the exit code.

    ``plots(folder)`` writes them and yields one line per file. A report piped into ``head`` is
    not an error (exit 0, and Python's flush at exit kept quiet); a folder that cannot be written
    is one line, exit 2.
    """
    try:
        print(text)
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    if folder is None:
        return None
    try:
        for line in plots(folder):
            _note(line)
    except OSError as exc:
        return fail(
            PROG,
            f'error: {folder}: cannot write plots: {exc.strerror or exc}; choose another '
            '--plots folder',
        )
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse has printed usage and the error already
        return int(exc.code) if isinstance(exc.code, int) else EXIT_USAGE
    fmt = args.format or ('json' if args.json else 'table')
    if args.json and args.format not in (None, 'json'):
        print(f'{PROG}: error: --json conflicts with --format {args.format}', file=sys.stderr)
        return EXIT_USAGE

    bags: list[str] = list(dict.fromkeys(args.bags))
    if args.baseline is not None and args.baseline not in bags:
        bags.insert(0, args.baseline)
    topics = dict(args.topic) or None
    clearances = tuple(args.clearances) if args.clearances else None

    try:
        vehicles = {bag: vehicle_topics(bag, args.namespace) for bag in bags}
    except (SuspensionError, ValueError) as exc:
        return fail(PROG, f'error: {exc}')
    logs = [
        b
        for b in bags
        if vehicles[b] is None and is_vehicle_log(b, topics=topics, imu_topic=args.imu_topic)
    ]
    if not logs and args.imu_topic is None and (args.travel_topic or args.max_gap_s != MAX_GAP_S):
        _note('--travel-topic and --max-gap-s are for logs from a real vehicle; ignored here')
    if args.imu_topic is None and any(v is not None for v in vehicles.values()):
        return _main_vehicle(args, fmt, vehicles, topics, clearances)  # type: ignore[arg-type]
    if args.imu_topic is not None:
        logs = list(bags)  # asked for: every bag's IMU alone
    if logs:
        others = [b for b in bags if b not in logs]
        if others:
            return fail(
                PROG,
                f'error: {logs[0]} is a vehicle log (an IMU, none of the loop topics) and '
                f'{", ".join(others)} not: analyse them apart',
            )
        return _main_log(args, fmt, bags, clearances)  # type: ignore[arg-type]

    analyses: dict[str, BagAnalysis] = {}
    try:
        for bag in bags:
            with ProgressBar(sys.stderr, bag, enabled=not args.no_progress) as bar:
                analysis = analyze_bag(
                    bag,
                    topics=topics,
                    namespace=args.namespace,
                    weighting=args.weighting,
                    clearances=clearances,  # type: ignore[arg-type]
                    streaming=args.streaming,
                    progress=bar,
                )
            if args.strict and analysis.nonfinite:
                first = analysis.nonfinite[0]
                more = (
                    f' (and {len(analysis.nonfinite) - 1} more channels)'
                    if len(analysis.nonfinite) > 1
                    else ''
                )
                return fail(
                    PROG,
                    f'error: {bag}: {first.text(analysis.sources)}{more}; --strict refuses a bag '
                    'with non-finite samples (without it the metrics use the finite rows)',
                )
            for note in analysis.notes:
                _note(f'{bag}: {note}')
            analyses[bag] = analysis
    except (SuspensionError, ValueError) as exc:
        return fail(PROG, f'error: {exc}')

    gains: dict[str, dict[str, float]] | None = None
    if args.baseline is not None:
        base = analyses[args.baseline].metrics
        gains = {
            bag: improvements(a.metrics, base)
            for bag, a in analyses.items()
            if bag != args.baseline
        }
    report = AnalysisReport(
        runs={bag: a.metrics for bag, a in analyses.items()},
        improvements=gains,
        baseline=args.baseline,
        loss={bag: a.loss for bag, a in analyses.items()},
        info={bag: a.info for bag, a in analyses.items()},
        left_out={bag: a.left_out for bag, a in analyses.items()},
    )

    def plots(folder: Path) -> Iterable[str]:
        from suspension_ros.cli.analyze_plots import write_plots  # matplotlib only when asked

        return write_plots(analyses, folder, baseline=args.baseline, gains=gains)

    code = _print_and_plot(render(report, fmt), args.plots, plots)
    if code is not None:
        return code

    lossy = [bag for bag, a in analyses.items() if a.info.get('lockstep') and has_loss(a.loss)]
    if lossy:
        _note('message loss in lock-step bag(s): ' + ', '.join(lossy))
        if args.strict:
            return EXIT_LOSS
    return 0


def _strict_nonfinite(bag: str, texts: list[str]) -> int:
    """The ``--strict`` refusal of a bag with non-finite samples (``texts``: one per channel)."""
    more = f' (and {len(texts) - 1} more channels)' if len(texts) > 1 else ''
    return fail(
        PROG,
        f'error: {bag}: {texts[0]}{more}; --strict refuses a bag with non-finite samples '
        '(without it the metrics use the finite rows)',
    )


def _main_vehicle(
    args: argparse.Namespace,
    fmt: str,
    vehicles: dict[str, VehicleTopics | None],
    topics: dict[str, str] | None,
    clearances: tuple[float, float] | None,
) -> int:
    """``main`` for vehicle bags: per corner and body tables, comparison part by part."""
    quarter = [bag for bag, v in vehicles.items() if v is None]
    if quarter:
        vehicle = next(bag for bag, v in vehicles.items() if v is not None)
        return fail(
            PROG,
            f'error: {vehicle} is a vehicle bag (body/state and corners) and '
            f'{", ".join(quarter)} not: analyse them apart, or compare one corner of the vehicle '
            'with --namespace CORNER (e.g. front_left)',
        )
    analyses: dict[str, VehicleAnalysis] = {}
    try:
        for bag, vehicle in vehicles.items():
            analysis = analyze_vehicle_bag(
                bag,
                vehicle=vehicle,
                topics=topics,
                weighting=args.weighting,
                clearances=clearances,
                streaming=args.streaming,
            )
            if args.strict and analysis.nonfinite:
                return _strict_nonfinite(
                    bag,
                    [f'{part}: {f.text(sources)}' for part, f, sources in analysis.nonfinite],
                )
            for note in analysis.notes:
                _note(f'{bag}: {note}')
            analyses[bag] = analysis
    except (SuspensionError, ValueError) as exc:
        return fail(PROG, f'error: {exc}')

    gains = vehicle_gains(analyses, args.baseline) if args.baseline is not None else None
    report = vehicle_report(analyses, args.baseline, gains)

    def plots(folder: Path) -> Iterable[str]:
        from suspension_ros.cli.analyze_vehicle_plots import write_vehicle_plots

        return write_vehicle_plots(analyses, folder, baseline=args.baseline, gains=gains)

    code = _print_and_plot(render_vehicle(report, fmt), args.plots, plots)
    if code is not None:
        return code

    lossy = [
        f'{bag} ({part})'
        for bag, a in analyses.items()
        for part, info in a.info.items()
        if info.get('lockstep') and has_loss(a.loss[part])
    ]
    if lossy:
        _note('message loss in lock-step bag(s): ' + ', '.join(lossy))
        if args.strict:
            return EXIT_LOSS
    return 0


def _main_log(
    args: argparse.Namespace,
    fmt: str,
    bags: list[str],
    clearances: tuple[float, float] | None,
) -> int:
    """``main`` for logs from a real vehicle: the IMU and travel parts, what is left out."""
    analyses: dict[str, LogAnalysis] = {}
    try:
        for bag in bags:
            analysis = analyze_log_bag(
                bag,
                imu_topic=args.imu_topic,
                travel_topic=args.travel_topic,
                clearances=clearances,
                max_gap_s=args.max_gap_s,
            )
            if args.strict and analysis.nonfinite:
                return _strict_nonfinite(bag, analysis.nonfinite)
            for note in analysis.notes:
                _note(f'{bag}: {note}')
            analyses[bag] = analysis
    except (SuspensionError, ValueError) as exc:
        return fail(PROG, f'error: {exc}')

    gains = (
        part_gains({bag: a.metrics for bag, a in analyses.items()}, args.baseline)
        if args.baseline is not None
        else None
    )
    report = log_report(analyses, args.baseline, gains, max_gap_s=args.max_gap_s)

    def plots(folder: Path) -> Iterable[str]:
        from suspension_ros.cli.analyze_log_plots import write_log_plots

        return write_log_plots(analyses, folder, baseline=args.baseline, gains=gains)

    code = _print_and_plot(render_vehicle(report, fmt), args.plots, plots)
    if code is not None:
        return code
    return 0


if __name__ == '__main__':
    sys.exit(main())
