"""What ``suspension-tune`` prints: the tuned point against the start and passive, per road.

Text tables (the metric tables of ``suspension-sim``, ``cli/table.py``) or one JSON document.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from suspension_ros.cli.table import format_metrics_table, format_value
from suspension_ros.metrics.comparison import improvements
from suspension_ros.metrics.registry import HIGHER, LOWER, SUMMARY_KEYS, metric
from suspension_ros.tuning.evaluate import Outcome
from suspension_ros.tuning.objective import objective_values, per_road_objective
from suspension_ros.tuning.optimise import TuneResult, is_feasible
from suspension_ros.tuning.problem import TuningProblem

__all__ = ['Report', 'aggregate_metrics', 'render_json', 'render_text']

#: The columns of every table, in order; passive is the baseline of the improvements.
COLUMNS = ('passive', 'start', 'tuned')


@dataclass(frozen=True)
class Report:
    """Everything the command prints.

    Attributes
    ----------
    problem : TuningProblem
        What was tuned.
    result : TuneResult
        The search's result.
    runs : mapping of str to tuple of Outcome
        ``passive``, ``start``, ``tuned`` -> the run on each road.
    start_x : ndarray or None
        The starting point's values (None when the roads disagree).
    seconds : float
        Wall time of the tuning, s.
    overlay : str or None
        Where the overlay was written (None: printed).
    pareto : mapping of str to str, or None
        ``csv`` and ``png`` paths of the front.
    notes : sequence of str
        Warnings and notes.
    """

    problem: TuningProblem
    result: TuneResult
    runs: Mapping[str, tuple[Outcome, ...]]
    start_x: np.ndarray | None
    seconds: float
    overlay: str | None = None
    pareto: Mapping[str, str] | None = None
    notes: Sequence[str] = ()


def _rows(problem: TuningProblem) -> list[str]:
    """The metric rows of the tables: objective, constraints, then the headline metrics."""
    keys = [t.key for t in problem.objective] + [c.key for c in problem.constraints]
    keys += ['wk_rms_m_s2', *SUMMARY_KEYS]
    return list(dict.fromkeys(keys))


def aggregate_metrics(per_road: Sequence[Mapping[str, float]], how: str) -> dict[str, float]:
    """One value per metric over the roads: the mean, or for ``'max'`` the worst road.

    The worst is the largest value where lower is better, the smallest where higher is better;
    a metric without a direction is averaged in both cases. A key missing on a road gives NaN.
    """
    keys = list(dict.fromkeys(k for m in per_road for k in m))
    out: dict[str, float] = {}
    for key in keys:
        values = np.array([m.get(key, math.nan) for m in per_road], dtype=float)
        direction = metric(key).direction
        if how == 'max' and direction == LOWER:
            out[key] = float(np.max(values))
        elif how == 'max' and direction == HIGHER:
            out[key] = float(np.min(values))
        else:
            out[key] = float(np.mean(values))
    return out


def _metrics(outcome: Outcome, keys: Sequence[str]) -> dict[str, float]:
    return {k: outcome.value(k) for k in keys}


def _objective(problem: TuningProblem, outcomes: tuple[Outcome, ...]) -> float:
    return float(objective_values(problem, [outcomes])[0])


def _values(problem: TuningProblem, report: Report, column: str) -> list[str]:
    if column == 'tuned':
        x: np.ndarray | None = report.result.x
    elif column == 'start':
        x = report.start_x
    else:
        return ['-'] * len(problem.params)
    if x is None:
        return ['(per road)'] * len(problem.params)
    return [f'{v:.6g}' for v in x]


def _grid(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        head = cells[0].ljust(widths[0])
        rest = [c.rjust(w) for c, w in zip(cells[1:], widths[1:])]
        return '  '.join([head, *rest]).rstrip()

    return [line(header), '  '.join('-' * w for w in widths), *map(line, rows)]


def render_text(report: Report) -> str:
    """The report as text: parameters, objective, constraints, then a metric table per road."""
    problem, result = report.problem, report.result
    out = [
        f'suspension-tune: {len(problem.params)} parameter(s) over {len(problem.roads)} road(s); '
        f'objective: {problem.objective_text}',
        f'search: differential evolution, {result.generations} generation(s) '
        f'({result.global_message}); polish: SLSQP, '
        + (
            ('kept' if result.polish.accepted else 'not kept, the global best is')
            + f' ({result.polish.message})'
            if result.polish.ran
            else 'off'
        ),
        f'{result.evaluations} points, {result.simulations} runs in {report.seconds:.1f} s',
        '',
    ]
    out += _grid(
        ['parameter', 'bounds', *COLUMNS],
        [
            [p.label, f'[{p.lower:g}, {p.upper:g}] {p.unit}', *cells]
            for p, *cells in zip(problem.params, *(_values(problem, report, c) for c in COLUMNS))
        ],
    )
    per_road = {c: per_road_objective(problem, [report.runs[c]])[0] for c in COLUMNS}
    rows = [
        [problem.objective_text]
        + [format_value(_objective(problem, report.runs[c])) for c in COLUMNS]
    ]
    if len(problem.roads) > 1:
        rows += [
            [f'  {label}'] + [format_value(float(per_road[c][r])) for c in COLUMNS]
            for r, label in enumerate(problem.labels)
        ]
    out += ['', *_grid(['objective', *COLUMNS], rows)]
    if problem.constraints:
        rows = []
        for c in problem.constraints:
            for r, label in enumerate(problem.labels):
                cells = []
                for column in COLUMNS:
                    value = report.runs[column][r].value(c.key)
                    cells.append(
                        f'{format_value(value)} {"ok" if c.satisfied(value) else "VIOLATED"}'
                    )
                rows.append([f'{c.text} ({label})', *cells])
        out += ['', *_grid(['constraint (road)', *COLUMNS], rows)]
        met = ', '.join(
            f'{column} {"meets" if is_feasible(problem, report.runs[column]) else "violates"}'
            for column in COLUMNS
        )
        out.append(f'every constraint on every road: {met}')
    keys = _rows(problem)
    tables = [
        (label, {c: _metrics(report.runs[c][r], keys) for c in COLUMNS})
        for r, label in enumerate(problem.labels)
    ]
    if len(problem.roads) > 1:
        how = 'mean' if problem.aggregate == 'mean' else 'worst road'
        tables.append(
            (
                f'aggregated over the roads ({how})',
                {
                    c: aggregate_metrics(
                        [_metrics(o, keys) for o in report.runs[c]], problem.aggregate
                    )
                    for c in COLUMNS
                },
            )
        )
    for title, columns in tables:
        gains = {c: improvements(columns[c], columns['passive']) for c in COLUMNS[1:]}
        out += [
            '',
            f'{title}:',
            format_metrics_table(columns, gains, baseline='passive', sign_convention=False),
        ]
    out += ['', 'improvement % = (passive - run) / |passive| * 100: positive = better']
    return '\n'.join(out)


def _finite(value: Any) -> Any:
    """JSON has no NaN or infinity: None for them, recursively."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def render_json(report: Report) -> str:
    """The report as one JSON document (NaN and infinity as null)."""
    problem, result = report.problem, report.result
    doc = {
        'roads': [str(p) for p in problem.roads],
        'objective': problem.objective_text,
        'aggregate': problem.aggregate,
        'constraints': [c.text for c in problem.constraints],
        'parameters': [
            {
                'node': p.node,
                'name': p.name,
                'unit': p.unit,
                'lower': p.lower,
                'upper': p.upper,
                'start': None if report.start_x is None else float(report.start_x[i]),
                'tuned': float(result.x[i]),
            }
            for i, p in enumerate(problem.params)
        ],
        'runs': {
            c: {
                'objective': _objective(problem, report.runs[c]),
                'feasible': is_feasible(problem, report.runs[c]),
                'per_road': {
                    label: o.metrics if o.metrics is not None else {'error': o.error}
                    for label, o in zip(problem.labels, report.runs[c])
                },
            }
            for c in COLUMNS
        },
        'search': {
            'generations': result.generations,
            'global_message': result.global_message,
            'global_x': [float(v) for v in result.global_x],
            'global_objective': result.global_objective,
            'polish': {
                'ran': result.polish.ran,
                'kept': result.polish.accepted,
                'message': result.polish.message,
                'iterations': result.polish.iterations,
            },
            'evaluations': result.evaluations,
            'simulations': result.simulations,
            'seconds': report.seconds,
        },
        'overlay': report.overlay,
        'pareto': dict(report.pareto) if report.pareto is not None else None,
        'notes': list(report.notes),
    }
    return json.dumps(_finite(doc), indent=2)
