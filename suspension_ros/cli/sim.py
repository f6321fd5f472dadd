"""``suspension-sim``: run a scenario offline (no ROS needed) and print its metrics.

The loop is the one the node graph runs in lock-step (``core/closed_loop.py``); with ``--bag`` the
run is written as a rosbag2 bag with the topics, types and stamps the graph publishes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from suspension_ros.bags import write_run_bag
from suspension_ros.cli.table import format_metrics_table
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.scenario import load_scenario, scenario_to_yaml
from suspension_ros.metrics import ride_metrics


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='suspension-sim',
        description='Run a suspension scenario offline and print its ride, road-holding and travel metrics.',
    )
    parser.add_argument(
        'scenario', type=Path, nargs='+',
        help='scenario params file(s) (YAML, ROS 2 params-file format); later files win, as with several --params-file',
    )
    parser.add_argument('--duration', type=float, metavar='S', help='simulated seconds (default: duration_s)')
    parser.add_argument('--bag', type=Path, metavar='DIR', help='write the run to a new rosbag2 bag DIR')
    parser.add_argument(
        '--storage', choices=('mcap', 'sqlite3'), default='mcap', help='bag storage plugin (default: mcap)'
    )
    parser.add_argument('--json', action='store_true', help='print the metrics as JSON')
    parser.add_argument(
        '-p', '--param', action='append', default=[], metavar='[NODE:]NAME:=VALUE',
        help='override a parameter after the file, as ros2 run -p does, e.g. -p controller:type:=skyhook',
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        scenario = load_scenario(args.scenario, overrides=args.param)
        for warning in scenario.warnings:
            print(f'warning: {warning}', file=sys.stderr)
        if args.duration is not None and not args.duration >= scenario.shared.time_step_s:
            raise SuspensionError(
                f'--duration {args.duration!r}: must be at least one time step ({scenario.shared.time_step_s} s)'
            )
        record = simulate(scenario, args.duration)
        if args.bag is not None:
            write_run_bag(
                args.bag,
                record,
                gravity_m_s2=scenario.plant.gravity_m_s2,
                scenario_yaml=scenario_to_yaml(scenario),
                storage=args.storage,
            )
    except SuspensionError as exc:
        print(f'suspension-sim: {exc}', file=sys.stderr)
        return 2
    metrics = ride_metrics(record)
    if args.json:
        print(json.dumps({
            'scenario': [str(p) for p in args.scenario],
            'controller': scenario.controller.type,
            'steps': len(record),
            'time_step_s': scenario.shared.time_step_s,
            'metrics': metrics,
            'bag': str(args.bag) if args.bag is not None else None,
        }, indent=2))
    else:
        label = f'{scenario.controller.type}'
        print(f'{scenario.source}: {len(record)} steps of {scenario.shared.time_step_s} s')
        print(format_metrics_table({label: metrics}, None))
        if args.bag is not None:
            print(f'bag: {args.bag}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
