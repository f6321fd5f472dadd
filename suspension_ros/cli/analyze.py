"""``suspension-analyze``: ride comfort, road holding and travel metrics of recorded bags.

Examples
--------
::

    suspension-analyze out/passive out/skyhook --baseline out/passive
    suspension-analyze corner.mcap --namespace front_left --json

Exit status: 0 on success, 2 on a user error (missing or unreadable bag, topic missing, bad
arguments); the error is one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence

from suspension_ros.bags import ROLES, read_run_bag
from suspension_ros.cli.table import format_metrics_table
from suspension_ros.core.errors import SuspensionError
from suspension_ros.metrics import improvements, ride_metrics

PROG = 'suspension-analyze'
EXIT_USAGE = 2


def _topic_override(text: str) -> tuple[str, str]:
    role, sep, name = text.partition('=')
    if not sep or not role or not name:
        raise argparse.ArgumentTypeError(f'expected ROLE=TOPIC (roles: {", ".join(ROLES)}), got {text!r}')
    return role, name


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (also used to document the command)."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description='Ride comfort, road holding and suspension travel metrics of rosbag2 bags '
        '(MCAP or sqlite3, ours or ros2 bag record\'s).',
    )
    parser.add_argument('bags', nargs='+', metavar='BAG', help='bag directory (or a bare .mcap/.db3 file)')
    parser.add_argument(
        '--baseline', metavar='BAG', help='bag to compare against (e.g. the passive run): adds improvement in %%'
    )
    parser.add_argument('--json', action='store_true', help='print one JSON object instead of a table')
    parser.add_argument(
        '--namespace', metavar='NS', help='namespace of the corner to read when a bag holds several (front_left)'
    )
    parser.add_argument(
        '--topic',
        action='append',
        default=[],
        type=_topic_override,
        metavar='ROLE=TOPIC',
        help=f'read ROLE from TOPIC instead of the default name (roles: {", ".join(ROLES)}); repeatable',
    )
    return parser


def _json_number(value: float) -> float | None:
    """JSON has no NaN/inf: undefined values become null."""
    return value if math.isfinite(value) else None


def _note(message: str) -> None:
    print(f'{PROG}: note: {message}', file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse has printed usage and the error already
        return int(exc.code) if isinstance(exc.code, int) else EXIT_USAGE

    bags: list[str] = list(dict.fromkeys(args.bags))
    if args.baseline is not None and args.baseline not in bags:
        bags.insert(0, args.baseline)
    topics = dict(args.topic) or None

    runs: dict[str, dict[str, float]] = {}
    try:
        for bag in bags:
            record = read_run_bag(bag, topics=topics, namespace=args.namespace)
            if (dropped := int(record.extra.get('dropped_rows', '0'))) > 0:
                _note(f'{bag}: {dropped} rows dropped (some topic has no message at those stamps)')
            if 'padded_messages' in record.extra:
                _note(f'{bag}: {record.extra["padded_messages"]} messages had trailing CDR padding (read tolerantly)')
            runs[bag] = ride_metrics(record)
    except SuspensionError as exc:
        print(f'{PROG}: error: {exc}', file=sys.stderr)
        return EXIT_USAGE

    gains: dict[str, dict[str, float]] | None = None
    if args.baseline is not None:
        base = runs[args.baseline]
        gains = {bag: improvements(metrics, base) for bag, metrics in runs.items() if bag != args.baseline}

    if args.json:
        doc = {
            'runs': {bag: {k: _json_number(v) for k, v in m.items()} for bag, m in runs.items()},
            'baseline': args.baseline,
            'improvement_percent': {
                bag: {k: _json_number(v) for k, v in m.items()} for bag, m in (gains or {}).items()
            },
        }
        print(json.dumps(doc, indent=2, allow_nan=False))
    else:
        print(format_metrics_table(runs, gains, baseline=args.baseline))
    return 0


if __name__ == '__main__':
    sys.exit(main())
