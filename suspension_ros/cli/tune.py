r"""``suspension-tune``: tune a quarter car's controller or damper parameters over roads.

::

    suspension-tune config/iso8608_class_c.yaml --set controller:type:=skyhook \
        --param controller:skyhook_gain_n_s_per_m=0:6000 \
        --constraint max_suspension_travel_m<=0.08 --out tuned.yaml

Minimises an objective of the run metrics (default: the Wk-weighted r.m.s. body acceleration,
``wk_rms_m_s2``), aggregated over the roads (mean or max), under constraints on metrics, by
differential evolution and an SLSQP polish (``suspension_ros/tuning/``, docs/tuning.md). Prints
the tuned point with its metrics against the starting point (the scenario's values) and passive
(``controller:type:=passive``), per road and aggregated, and writes the tuned values as a params
file overlay (``--out``) that ``suspension-sim ROAD tuned.yaml`` and ``suspension-launch ...
params_overlay:=tuned.yaml`` run unchanged; ``--pareto DIR`` writes the comfort / road-holding
front (CSV and PNG).

Exit status: 0 when the tuned point meets every constraint; 1 when no point evaluated does (the
least violating one is reported and written); 2 on a user error (a bad --param, --objective or
--constraint, a parameter the nodes do not declare, a scenario file that cannot be read, a
metric that has no value for the runs), as one line on stderr.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from suspension_ros.cli.failure import fail
from suspension_ros.cli.tune_output import Report, render_json, render_text
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.offline.compiled import prefer_compiled
from suspension_ros.metrics.registry import METRICS
from suspension_ros.tuning.evaluate import EvaluatedPoint, Evaluator
from suspension_ros.tuning.objective import aggregate, metric_matrix, objective_values
from suspension_ros.tuning.optimise import (
    References,
    TuneOptions,
    TuneResult,
    check_references,
    reference_runs,
    tune,
)
from suspension_ros.tuning.overlay import overlay_text
from suspension_ros.tuning.pareto import (
    DEFAULT_ROAD_HOLDING,
    check_road_holding_key,
    pareto_points,
    sample_bounds,
    write_pareto_csv,
)
from suspension_ros.tuning.pareto_plot import write_pareto_plot
from suspension_ros.tuning.problem import TuningProblem, check_problem
from suspension_ros.tuning.specs import (
    AGGREGATES,
    DEFAULT_OBJECTIVE,
    TuningError,
    parse_constraint,
    parse_objective_term,
    parse_tuned_param,
)

PROG = 'suspension-tune'
CSV_NAME = 'pareto.csv'
PNG_NAME = 'pareto.png'
#: Exit status when no point evaluated meets every constraint.
EXIT_INFEASIBLE = 1


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of this command."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description='Tune controller or damper parameters of a quarter car over a set of roads: '
        'differential evolution, then an SLSQP polish (docs/tuning.md).',
    )
    parser.add_argument(
        'roads',
        type=Path,
        nargs='+',
        metavar='ROAD',
        help='scenario file(s), one per road (ROS 2 params files, quarter car)',
    )
    what = parser.add_argument_group('what to tune, for what')
    what.add_argument(
        '--param',
        action='append',
        default=[],
        metavar='NODE:NAME=LOWER:UPPER',
        help='a tuned parameter and its bounds, e.g. controller:skyhook_gain_n_s_per_m=0:6000 '
        '(nodes: controller, actuator, quarter_car_plant); repeat for several',
    )
    what.add_argument(
        '--objective',
        action='append',
        default=[],
        metavar='[WEIGHT*]KEY',
        help=f'a term of the objective, a weighted sum of metrics per road (default: '
        f'{DEFAULT_OBJECTIVE}, the Wk-weighted a_w); repeat for several, e.g. --objective '
        'wk_rms_m_s2 --objective 2*dynamic_tire_load_ratio',
    )
    what.add_argument(
        '--aggregate',
        choices=AGGREGATES,
        default='mean',
        help='the objective over the roads: mean, or max (the worst road) (default: mean)',
    )
    what.add_argument(
        '--constraint',
        action='append',
        default=[],
        metavar='KEY<=BOUND',
        help='a constraint on a metric, on every road: KEY<=BOUND or KEY>=BOUND, e.g. '
        'max_suspension_travel_m<=0.08, dynamic_tire_load_ratio<=0.3, '
        'peak_actuator_force_n<=2000, peak_actuator_power_w<=500',
    )
    runs = parser.add_argument_group('the runs')
    runs.add_argument(
        '--set',
        action='append',
        default=[],
        dest='overrides',
        metavar='[NODE:]NAME:=VALUE',
        help='override a parameter of every run, before the tuned ones (as suspension-sim -p); '
        'not written to the overlay',
    )
    runs.add_argument(
        '--passive-set',
        action='append',
        default=[],
        dest='passive_overrides',
        metavar='[NODE:]NAME:=VALUE',
        help='what the passive reference changes besides controller:type:=passive, e.g. '
        'actuator:type:=ideal for a car whose passive version has no actuator',
    )
    runs.add_argument(
        '--duration', type=float, metavar='S', help='simulated seconds (default: duration_s)'
    )
    runs.add_argument(
        '--settle',
        type=float,
        default=0.0,
        metavar='S',
        help='leave the first S seconds of each run out of its metrics (a random road\'s '
        'start-up transient; default 0)',
    )
    runs.add_argument(
        '--workers',
        type=int,
        default=1,
        metavar='N',
        help='run the simulations in N processes (default 1)',
    )
    search = parser.add_argument_group('the search')
    search.add_argument('--seed', type=int, default=0, help='seed of the search (default 0)')
    search.add_argument(
        '--popsize',
        type=int,
        default=TuneOptions.popsize,
        metavar='K',
        help=f'population members per tuned parameter (default {TuneOptions.popsize})',
    )
    search.add_argument(
        '--maxiter',
        type=int,
        default=TuneOptions.maxiter,
        metavar='G',
        help=f'generations at most (default {TuneOptions.maxiter})',
    )
    search.add_argument(
        '--tol',
        type=float,
        default=TuneOptions.tol,
        help=f'relative convergence tolerance of the population (default {TuneOptions.tol})',
    )
    search.add_argument('--no-polish', action='store_true', help='skip the local SLSQP polish')
    out = parser.add_argument_group('outputs')
    out.add_argument(
        '--out',
        type=Path,
        metavar='FILE',
        help='write the tuned parameters to this params file overlay (default: print it)',
    )
    out.add_argument(
        '--pareto',
        type=Path,
        metavar='DIR',
        help=f'write the comfort / road-holding front: DIR/{CSV_NAME} and DIR/{PNG_NAME}',
    )
    out.add_argument(
        '--pareto-samples',
        type=int,
        default=32,
        metavar='M',
        help='--pareto: Latin hypercube points over the bounds added to those the search '
        'evaluated (default 32)',
    )
    out.add_argument(
        '--pareto-road-holding',
        default=DEFAULT_ROAD_HOLDING,
        metavar='KEY',
        help=f'--pareto: the road-holding axis (default {DEFAULT_ROAD_HOLDING})',
    )
    out.add_argument('--json', action='store_true', help='print the report as JSON')
    out.add_argument(
        '--quiet', action='store_true', help='no progress lines on stderr (warnings still)'
    )
    return parser


def _problem(args: argparse.Namespace) -> TuningProblem:
    """The problem the arguments describe; :class:`TuningError` for a bad one."""
    for name, value, low in (
        ('--workers', args.workers, 1),
        ('--popsize', args.popsize, 1),
        ('--maxiter', args.maxiter, 0),
        ('--pareto-samples', args.pareto_samples, 0),
    ):
        if value < low:
            raise TuningError(f'{name} {value}: must be at least {low}')
    if args.duration is not None and not args.duration > 0.0:
        raise TuningError(f'--duration {args.duration!r}: must be > 0 s')
    if args.pareto is not None:
        check_road_holding_key(args.pareto_road_holding)
    # Before the runs: a tuning that cannot write its result at the end has been run for nothing.
    if args.out is not None and not args.out.parent.is_dir():
        raise TuningError(
            f'{args.out}: cannot write the overlay there: {args.out.parent} is not a folder'
        )
    if args.pareto is not None and args.pareto.exists() and not args.pareto.is_dir():
        raise TuningError(f'{args.pareto}: cannot write the front there: not a folder')
    return TuningProblem(
        roads=tuple(args.roads),
        params=tuple(parse_tuned_param(t) for t in args.param),
        objective=tuple(parse_objective_term(t) for t in args.objective or [DEFAULT_OBJECTIVE]),
        aggregate=args.aggregate,
        constraints=tuple(parse_constraint(t) for t in args.constraint),
        overrides=tuple(args.overrides),
        duration_s=args.duration,
        settle_s=args.settle,
        passive_overrides=tuple(args.passive_overrides),
    )


def _overlay_header(problem: TuningProblem, feasible: bool) -> list[str]:
    roads = ' '.join(str(p) for p in problem.roads)
    lines = [
        f'suspension-tune: tuned over {roads}',
        f'objective: {problem.objective_text}',
    ]
    if problem.constraints:
        met = 'met' if feasible else 'NOT met by any point evaluated'
        lines.append(f'constraints ({met}): {", ".join(c.text for c in problem.constraints)}')
    if problem.overrides:
        lines.append(
            f'the runs also had --set {" --set ".join(problem.overrides)} (not in this file)'
        )
    first = problem.roads[0]
    given = ''.join(f' -p {o}' for o in problem.overrides)
    lines += [
        'An overlay: give it after the scenario,',
        f'  suspension-sim {first} THIS_FILE{given}',
        f'  suspension-launch launch/quarter_car.launch.yaml scenario:={first} '
        'params_overlay:=THIS_FILE',
    ]
    return lines


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit code."""
    args = build_parser().parse_args(argv)
    say = (lambda _line: None) if args.quiet else (lambda line: print(line, file=sys.stderr))

    def warn(line: str) -> None:
        print(f'warning: {line}', file=sys.stderr)

    started = time.perf_counter()
    try:
        # Hundreds of batches in one process: the compiled kernels pay their load from the second.
        prefer_compiled()
        problem = _problem(args)
        notes = check_problem(problem)
        for note in notes:
            warn(note)
        options = TuneOptions(
            seed=args.seed,
            popsize=args.popsize,
            maxiter=args.maxiter,
            tol=args.tol,
            polish=not args.no_polish,
        )
        with Evaluator(problem, workers=args.workers) as evaluator:
            references = reference_runs(problem, evaluator)
            check_references(problem, references)
            start_x = references['start'][1]
            inside = start_x is not None and bool(
                ((problem.lower <= start_x) & (start_x <= problem.upper)).all()
            )
            result = tune(
                problem, evaluator, options, x0=start_x if inside else None, progress=say
            )
            pareto = None
            if args.pareto is not None:
                sample_bounds(problem, evaluator, args.pareto_samples, args.seed)
                pareto = _write_pareto(args, problem, evaluator.history, references, result)
    except SuspensionError as exc:
        return fail(PROG, exc)
    except OSError as exc:
        return fail(PROG, f'{exc.filename}: cannot write: {exc.strerror or exc}')
    notes = [*notes, *result.notes]
    text = overlay_text(problem, result.x, _overlay_header(problem, result.feasible))
    if args.out is not None:
        try:
            args.out.write_text(text)
        except OSError as exc:
            return fail(PROG, f'{args.out}: cannot write the overlay: {exc.strerror or exc}')
    report = Report(
        problem=problem,
        result=result,
        runs={
            'passive': references['passive'][0],
            'start': references['start'][0],
            'tuned': result.outcomes,
        },
        start_x=start_x,
        seconds=time.perf_counter() - started,
        overlay=str(args.out) if args.out is not None else None,
        pareto=pareto,
        notes=notes,
    )
    if args.json:
        print(render_json(report))
    else:
        print(render_text(report))
        for note in result.notes:
            print(f'note: {note}')
        print()
        if args.out is not None:
            print(f'overlay: {args.out}')
        else:
            print('overlay (give it after the scenario; --out FILE writes it):')
            print(text, end='')
        if pareto is not None:
            print(f'pareto front: {pareto["csv"]}, {pareto["png"]}')
    if problem.overrides:
        given = ' '.join(f'-p {o}' for o in problem.overrides)
        warn(
            f'the overlay holds only the tuned parameters; the runs also had --set '
            f'{" --set ".join(problem.overrides)}: give those too (suspension-sim ROAD OVERLAY '
            f'{given}) or put them in the scenario'
        )
    return 0 if result.feasible else EXIT_INFEASIBLE


def _write_pareto(
    args: argparse.Namespace,
    problem: TuningProblem,
    history: Sequence[EvaluatedPoint],
    references: References,
    result: TuneResult,
) -> dict[str, str]:
    """Write the front's CSV and PNG into ``args.pareto``; their paths."""
    key = args.pareto_road_holding
    points = pareto_points(problem, history, key)
    args.pareto.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = args.pareto / CSV_NAME, args.pareto / PNG_NAME
    write_pareto_csv(csv_path, problem, points, key)
    runs = {
        'passive': references['passive'][0],
        'start': references['start'][0],
        'tuned': result.outcomes,
    }
    marks = {
        name: (
            float(objective_values(problem, [outcomes])[0]),
            float(aggregate(metric_matrix([outcomes], key), problem.aggregate)[0]),
        )
        for name, outcomes in runs.items()
    }
    front = sum(p.on_front for p in points)
    (first, *more) = problem.objective
    label = METRICS[first.key].heading if not more and first.weight == 1.0 else None
    if len(problem.roads) > 1 or label is None:
        label = problem.objective_text
    write_pareto_plot(
        png_path,
        points,
        label,
        key,
        marks,
        f'{front} non-dominated of {len(points)} points evaluated',
    )
    return {'csv': str(csv_path), 'png': str(png_path)}


if __name__ == '__main__':
    sys.exit(main())
