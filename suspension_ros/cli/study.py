"""``suspension-study``: parameter grids and Monte Carlo draws over scenarios, a table and plots.

Every variant is a scenario file with overrides (``[node:]name:=value``), run offline as
``suspension-sim`` runs it and measured with the metric registry's ``full_metrics``; the
variants run on all local cores (``--workers``) or on a Dask cluster (``--scheduler``). Writes
into ``--out``: ``study.csv`` (one row per variant), ``study.json`` (what was run), and the plots
``tradeoff.png`` and, for a two-parameter grid, ``carpet.png``. docs/studies.md.

Exit status: 0 when the study ran (a variant that failed is a row with its error, and a
warning); 2 on a user error (a bad ``--grid``/``--random``/``--metric``, a scenario or override
``suspension-sim`` refuses, no scheduler at ``--scheduler``, an output folder that cannot be
written) and when every variant failed. Errors are one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from suspension_ros.cli.failure import EXIT_USAGE, fail, one_line
from suspension_ros.core.closed_loop import stability_warning
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.scenario import EmptyScenarioError
from suspension_ros.metrics.registry import metric
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.studies.execution import default_workers
from suspension_ros.studies.metric_set import (
    DEFAULT_METRICS,
    DEFAULT_X_METRIC,
    DEFAULT_Y_METRIC,
    check_metric,
    resolve_metrics,
)
from suspension_ros.studies.runner import StudyResult, check_scenarios, run_study
from suspension_ros.studies.spec import (
    GRID_SYNTAX,
    RANDOM_SYNTAX,
    SpecError,
    parse_grid,
    parse_random,
    resolve_target,
    translate_override,
)
from suspension_ros.studies.table import columns, write_csv
from suspension_ros.studies.variants import Study, road_labels

PROG = 'suspension-study'
CSV_NAME = 'study.csv'
JSON_NAME = 'study.json'
CARPET_NAME = 'carpet.png'
TRADEOFF_NAME = 'tradeoff.png'
#: Variants listed by --dry-run.
DRY_RUN_LIST = 10


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of this command."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description='Parameter study of the quarter car: grids (full factorial) and random draws '
        '(Monte Carlo) of its parameters over one or more scenario files (roads), run on all '
        'local cores or on a Dask cluster; a table of metrics per variant and plots.',
    )
    parser.add_argument(
        'scenario',
        type=Path,
        nargs='*',
        help='scenario file(s), each a road of the study (also --scenario)',
    )
    parser.add_argument(
        '--scenario',
        dest='more_scenarios',
        type=Path,
        action='append',
        default=[],
        metavar='FILE',
        help='one more scenario file (repeatable); the road is a column of the table',
    )
    parser.add_argument(
        '--grid',
        action='append',
        default=[],
        metavar='SPEC',
        help=f'a parameter grid: {GRID_SYNTAX}; several --grid: the full factorial',
    )
    parser.add_argument(
        '--random',
        action='append',
        default=[],
        metavar='SPEC',
        help=f'a random parameter: {RANDOM_SYNTAX}; drawn --samples times at every grid point',
    )
    parser.add_argument(
        '--samples', type=int, metavar='N', help='random draws per grid point and road'
    )
    parser.add_argument(
        '--seed', type=int, default=0, metavar='S', help='seed of the random draws (default 0)'
    )
    parser.add_argument(
        '-p',
        '--param',
        action='append',
        default=[],
        metavar='[NODE:]NAME:=VALUE',
        help='override a parameter of every variant, as suspension-sim -p does '
        '(e.g. -p controller:type:=skyhook; also plant:, road:, shared:)',
    )
    parser.add_argument(
        '--duration', type=float, metavar='S', help='simulated seconds (default: duration_s)'
    )
    parser.add_argument(
        '--metric',
        action='append',
        default=[],
        metavar='KEY',
        help='metric registry key(s) to report, repeatable or comma-separated, or all '
        f'(default: {", ".join(DEFAULT_METRICS)}, the last two where the actuator has them)',
    )
    run = parser.add_argument_group('where it runs')
    run.add_argument(
        '--workers',
        type=int,
        metavar='N',
        help=f'local processes (default: every core, {default_workers()} here; 1: in this '
        'process)',
    )
    run.add_argument(
        '--scheduler',
        metavar='ADDRESS',
        help='run on the workers of this Dask scheduler instead (tcp://host:8786)',
    )
    run.add_argument(
        '--chunk-size',
        type=int,
        metavar='N',
        help='variants per unit of work (default: about four chunks per worker)',
    )
    run.add_argument(
        '--connect-timeout',
        type=float,
        default=10.0,
        metavar='S',
        help='Dask: seconds to wait for the scheduler and its first worker (default 10)',
    )
    run.add_argument(
        '--dry-run',
        action='store_true',
        help='check the study and list its variants; run nothing, write nothing',
    )
    out = parser.add_argument_group('output')
    out.add_argument(
        '--out',
        type=Path,
        default=Path('out/study'),
        metavar='DIR',
        help='output folder (default out/study)',
    )
    out.add_argument(
        '--x-metric',
        default=DEFAULT_X_METRIC,
        metavar='KEY',
        help=f'metric on the plots\' x axis (default {DEFAULT_X_METRIC}: comfort)',
    )
    out.add_argument(
        '--y-metric',
        default=DEFAULT_Y_METRIC,
        metavar='KEY',
        help=f'metric on the plots\' y axis (default {DEFAULT_Y_METRIC}: road holding)',
    )
    out.add_argument(
        '--color-by',
        metavar='PARAM',
        help='colour the trade-off plot by this varied parameter, or road (default: the '
        'first varied parameter, else road)',
    )
    out.add_argument('--no-plots', action='store_true', help='write the table only')
    return parser


def _study(args: argparse.Namespace) -> Study:
    scenarios = tuple(str(p) for p in [*args.scenario, *args.more_scenarios])
    if not scenarios:
        raise SpecError(
            'no scenario file given; pass one or more (positional or --scenario), e.g. '
            'config/quarter_car_bump.yaml'
        )
    grids = tuple(parse_grid(text, NODE_PARAMS) for text in args.grid)
    randoms = tuple(parse_random(text, NODE_PARAMS) for text in args.random)
    if randoms and args.samples is None:
        raise SpecError(f'--random {args.random[0]}: give the number of draws with --samples N')
    return Study(
        scenarios=scenarios,
        grids=grids,
        randoms=randoms,
        samples=1 if args.samples is None else args.samples,
        seed=args.seed,
        base_overrides=tuple(translate_override(text) for text in args.param),
    )


def _color_by(args: argparse.Namespace, study: Study) -> str:
    if args.color_by is None:
        return study.columns[0] if study.columns else 'road'
    if args.color_by == 'road':
        return 'road'
    what = f'--color-by {args.color_by}'
    column = resolve_target(args.color_by, NODE_PARAMS, what).column
    if column not in study.columns:
        choices = ', '.join(['road', *study.columns])
        raise SpecError(f'{what}: not a parameter this study varies; one of {choices}')
    return column


def _check_args(args: argparse.Namespace) -> None:
    if args.workers is not None and args.scheduler is not None:
        raise SpecError(
            '--workers and --scheduler: give one; with --scheduler the cluster\'s workers run '
            'the study'
        )
    if args.workers is not None and args.workers < 1:
        raise SpecError(f'--workers {args.workers}: must be at least 1')
    if args.chunk_size is not None and args.chunk_size < 1:
        raise SpecError(f'--chunk-size {args.chunk_size}: must be at least 1')
    if not args.connect_timeout > 0.0:
        raise SpecError(f'--connect-timeout {args.connect_timeout!r}: must be > 0 s')
    if args.duration is not None and not args.duration > 0.0:
        raise SpecError(f'--duration {args.duration!r}: must be > 0 s')
    for option, key in (('--x-metric', args.x_metric), ('--y-metric', args.y_metric)):
        if metric(check_metric(key, option)).unit == 'text':
            raise SpecError(f'{option} {key}: a text label, not a number to plot')


def _shape(study: Study) -> str:
    parts = [f'{len(study.scenarios)} road{"s" if len(study.scenarios) > 1 else ""}']
    if study.grids:
        parts.append(f'{study.grid_points} grid points')
    if study.randoms:
        parts.append(f'{study.samples} draws')
    return ' x '.join(parts) + f' = {study.count} variants'


def _dry_run(study: Study) -> None:
    print(f'{PROG}: {_shape(study)} (dry run: nothing runs)')
    for v in study.variants()[:DRY_RUN_LIST]:
        print(f'  {v.index}: {v.road}, draw {v.draw}: {" ".join(v.overrides) or "(as the file)"}')
    if study.count > DRY_RUN_LIST:
        print(f'  ... {study.count - DRY_RUN_LIST} more')


def _progress(done: int, total: int) -> None:
    end = '\n' if done == total else ''
    print(f'\r{PROG}: {done}/{total} variants', end=end, file=sys.stderr, flush=True)


def summary_table(result: StudyResult) -> str:
    """Minimum, median and maximum of each numeric metric over the variants that ran, per road."""
    roads = list(dict.fromkeys(r.variant.road for r in result.rows))
    lines = []
    for road in roads:
        rows = [r for r in result.rows if r.ok and r.variant.road == road]
        if not rows:
            lines.append(f'{road}: no variant ran')
            continue
        body = []
        for key in result.metric_keys:
            values = [r.value(key) for r in rows]
            numbers = np.array(
                [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)],
                dtype=float,
            )
            numbers = numbers[np.isfinite(numbers)]
            if numbers.size == 0:
                continue
            body.append(
                [
                    metric(key).heading,
                    *(f'{q:.4g}' for q in np.quantile(numbers, [0.0, 0.5, 1.0])),
                ]
            )
        if not body:
            lines.append(f'{road}: no metric with a finite value')
            continue
        head = [f'{road} ({len(rows)} variants)', 'min', 'median', 'max']
        widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(head)]
        lines.append(
            '  '.join(
                [head[0].ljust(widths[0])] + [h.rjust(w) for h, w in zip(head[1:], widths[1:])]
            )
        )
        lines.append('  '.join('-' * w for w in widths))
        lines += [
            '  '.join([b[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(b[1:], widths[1:])])
            for b in body
        ]
    return '\n'.join(lines)


def _definition(result: StudyResult, args: argparse.Namespace) -> dict[str, Any]:
    study, execution = result.study, result.execution
    return {
        'scenarios': list(study.scenarios),
        'roads': list(road_labels(study.scenarios)),
        'grid': [
            {'spec': g.text, 'column': g.target.column, 'values': list(g.values)}
            for g in study.grids
        ],
        'random': [
            {
                'spec': r.text,
                'column': r.target.column,
                'distribution': r.distribution,
                'a': r.a,
                'b': r.b,
            }
            for r in study.randoms
        ],
        'samples': study.samples,
        'seed': study.seed,
        'overrides': list(study.base_overrides),
        'duration_s': args.duration,
        'metrics': list(result.metric_keys),
        'variants': len(result.rows),
        'ok': len(result.rows) - len(result.failed),
        'failed': len(result.failed),
        'execution': {
            'mode': execution.mode,
            'slots': execution.slots,
            'chunks': execution.chunks,
            'chunk_size': execution.chunk_size,
            'scheduler': execution.scheduler,
        },
    }


def _plots(
    result: StudyResult, args: argparse.Namespace, color_by: str
) -> tuple[list[str], list[str]]:
    """Write the plots: (names written, notes on a plot left out and why)."""
    # Imported here: matplotlib is needed for the plots only.
    from suspension_ros.studies.plots import carpet_figure, tradeoff_figure, write_png

    study = result.study
    roads = list(road_labels(study.scenarios))
    written, notes = [], []
    write_png(
        tradeoff_figure(result.rows, args.x_metric, args.y_metric, color_by, roads, study.samples),
        args.out / TRADEOFF_NAME,
    )
    written.append(TRADEOFF_NAME)
    grids = [g for g in study.grids if len(g.values) > 1]
    if len(grids) == 2:
        first, second = ((g.target.column, g.values) for g in grids)
        fig = carpet_figure(
            result.rows, first, second, args.x_metric, args.y_metric, roads, study.samples
        )
        write_png(fig, args.out / CARPET_NAME)
        written.append(CARPET_NAME)
    else:
        notes.append(
            f'no {CARPET_NAME}: a carpet plot needs a grid of two parameters with two values or '
            f'more each (this study has {len(grids)})'
        )
    return written, notes


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        _check_args(args)
        study = _study(args)
        color_by = _color_by(args, study)
        metric_keys = resolve_metrics(args.metric, (args.x_metric, args.y_metric))
        for scenario in check_scenarios(study, args.duration):
            for warning in (*scenario.warnings, stability_warning(scenario)):
                if warning is not None:
                    print(f'warning: {warning}', file=sys.stderr)
        if args.dry_run:
            _dry_run(study)
            return 0
        args.out.mkdir(parents=True, exist_ok=True)
        for name in (CSV_NAME, JSON_NAME, TRADEOFF_NAME, CARPET_NAME):
            # A plot of an earlier study in the same folder must not pass for this one's.
            (args.out / name).unlink(missing_ok=True)
        result = run_study(
            study,
            metric_keys,
            args.duration,
            workers=default_workers() if args.workers is None else args.workers,
            scheduler=args.scheduler,
            chunk_size=args.chunk_size,
            progress=_progress if sys.stderr.isatty() else None,
            connect_timeout_s=args.connect_timeout,
        )
        write_csv(args.out / CSV_NAME, result.rows, columns(study.columns, result.metric_keys))
        (args.out / JSON_NAME).write_text(
            json.dumps(_definition(result, args), indent=2) + '\n', encoding='utf-8'
        )
        ran = len(result.rows) - len(result.failed)
        plotted, notes = _plots(result, args, color_by) if not args.no_plots and ran else ([], [])
    except EmptyScenarioError as exc:
        return fail(
            PROG,
            f'{exc}; a study needs the plant, actuator and controller of a scenario (e.g. '
            'config/quarter_car_bump.yaml)',
        )
    except SuspensionError as exc:
        return fail(PROG, exc)
    except OSError as exc:
        where = exc.filename or args.out
        return fail(
            PROG,
            f'{where}: cannot write the study results: {exc.strerror or exc}; choose another '
            '--out folder',
        )
    report = [
        f'{PROG}: {_shape(study)}, {result.execution.describe()}',
        f'ok {ran}, failed {len(result.failed)}',
        summary_table(result),
        *notes,
        f'wrote {", ".join(str(args.out / n) for n in [CSV_NAME, JSON_NAME, *plotted])}',
    ]
    try:
        print('\n'.join(report))
    except BrokenPipeError:
        # Piped into head: not an error; keep Python's flush at exit quiet.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    if result.failed:
        first = result.failed[0]
        message = (
            f'{len(result.failed)} of {len(result.rows)} variants failed (status failed in '
            f'{args.out / CSV_NAME}); the first, variant {first.variant.index} '
            f'({first.variant.road}, {" ".join(first.variant.overrides)}): '
            f'{first.outcome.error}'
        )
        if not ran:
            return fail(PROG, f'every variant failed: {message}', EXIT_USAGE)
        print(f'warning: {one_line(message)}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
