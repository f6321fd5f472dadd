"""The plots of a study (matplotlib, Agg canvas, no display needed).

- :func:`carpet_figure`: a two-parameter grid as a carpet: metric y against metric x, one line
  per value of the first parameter (through the values of the second) and one per value of the
  second (through the first), each labelled with its value at one end (a label that would
  stack on its neighbour's is left out); one panel per road; with random draws,
  each grid point is the mean over its draws that ran.
- :func:`tradeoff_figure`: every variant that ran, metric y against metric x (comfort against
  road holding by default), coloured by a parameter (a colour bar for numbers, a legend for
  text) or by road, marked by road when there are several; on one road, without random draws,
  where lower is better on both axes, the non-dominated variants are joined (no other variant is
  better on both).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from suspension_ros.core.parameters import ParamValue
from suspension_ros.metrics.registry import LOWER, metric
from suspension_ros.studies.table import Cell, StudyRow

#: Marker of each road in the trade-off plot (cycled).
ROAD_MARKERS = ('o', 's', '^', 'D', 'v', 'P', 'X', '*')
#: Panels per row of the carpet figure.
PANELS_PER_ROW = 3


def label_value(value: Cell) -> str:
    """A parameter value for a label: 4 significant digits for floats, text as it is."""
    if isinstance(value, float):
        return f'{value:.4g}'
    if isinstance(value, bool):
        return 'true' if value else 'false'
    return str(value)


def _number(value: Cell) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return math.nan


def _xy(rows: Sequence[StudyRow], x_key: str, y_key: str) -> tuple[np.ndarray, np.ndarray]:
    x = np.array([_number(r.value(x_key)) for r in rows])
    y = np.array([_number(r.value(y_key)) for r in rows])
    return x, y


def grid_means(
    rows: Sequence[StudyRow],
    first: tuple[str, Sequence[ParamValue]],
    second: tuple[str, Sequence[ParamValue]],
    x_key: str,
    y_key: str,
) -> np.ndarray:
    """Mean (x, y) of the rows that ran at each grid point: shape (len(first), len(second), 2).

    NaN at a point where no row ran or a metric is not finite.
    """
    (col_a, values_a), (col_b, values_b) = first, second
    out = np.full((len(values_a), len(values_b), 2), np.nan)
    index_a = {(type(v), v): i for i, v in enumerate(values_a)}
    index_b = {(type(v), v): j for j, v in enumerate(values_b)}
    sums = np.zeros_like(out)
    counts = np.zeros(out.shape[:2])
    for row in rows:
        if not row.ok:
            continue
        a, b = row.value(col_a), row.value(col_b)
        i, j = index_a.get((type(a), a)), index_b.get((type(b), b))
        xy = np.array([_number(row.value(x_key)), _number(row.value(y_key))])
        if i is None or j is None or not np.all(np.isfinite(xy)):
            continue
        sums[i, j] += xy
        counts[i, j] += 1
    ran = counts > 0
    out[ran] = sums[ran] / counts[ran][:, None]
    return out


#: A carpet label closer than this to one of its family already written (as a fraction of the
#: data's width and height) is left out, so that converging lines do not stack their labels.
LABEL_SPACING = 0.05


def _end(xs: np.ndarray, ys: np.ndarray, at_start: bool) -> np.ndarray | None:
    """The first (``at_start``) or last finite point of a line, or None."""
    finite = np.flatnonzero(np.isfinite(xs) & np.isfinite(ys))
    if finite.size == 0:
        return None
    k = finite[0] if at_start else finite[-1]
    return np.array([xs[k], ys[k]])


def _spread(points: list[np.ndarray], span: np.ndarray) -> float:
    """Smallest distance between consecutive points, in fractions of ``span`` (inf for < 2)."""
    if len(points) < 2:
        return math.inf
    scaled = np.array(points) / span
    return float(np.min(np.hypot(*np.diff(scaled, axis=0).T)))


def _label_family(
    ax: Axes,
    lines: list[tuple[np.ndarray, np.ndarray]],
    values: Sequence[ParamValue],
    color: str,
    span: np.ndarray,
    *,
    left: bool,
) -> None:
    """Label each line with its value at the end where the family's ends lie furthest apart.

    ``left``: the labels go left of their point (the other family's to the right), so that the
    corner both families label holds one on each side.
    """
    ends = {
        start: [p for xs, ys in lines if (p := _end(xs, ys, start)) is not None]
        for start in (True, False)
    }
    at_start = _spread(ends[True], span) >= _spread(ends[False], span)
    kept: list[np.ndarray] = []
    for (xs, ys), value in zip(lines, values):
        point = _end(xs, ys, at_start)
        if point is None:
            continue
        if any(np.hypot(*((point - k) / span)) < LABEL_SPACING for k in kept):
            continue
        kept.append(point)
        ax.annotate(
            label_value(value),
            tuple(point),
            xytext=(-5, 0) if left else (5, 0),
            textcoords='offset points',
            ha='right' if left else 'left',
            va='center',
            fontsize='small',
            color=color,
            # On a light box: a label often sits across the other family's lines.
            bbox={
                'boxstyle': 'round,pad=0.1',
                'facecolor': 'white',
                'edgecolor': 'none',
                'alpha': 0.8,
            },
        )


def carpet_figure(
    rows: Sequence[StudyRow],
    first: tuple[str, Sequence[ParamValue]],
    second: tuple[str, Sequence[ParamValue]],
    x_key: str,
    y_key: str,
    roads: Sequence[str],
    samples: int = 1,
) -> Figure:
    """The carpet plot of a two-parameter grid (module docstring); one panel per road.

    Parameters
    ----------
    rows : sequence of StudyRow
        The study's rows (failed ones are left out).
    first, second : (column, values)
        The two grid parameters and their values, in grid order.
    x_key, y_key : str
        Metric keys of the axes.
    roads : sequence of str
        Road labels, one panel each, in this order.
    samples : int
        Draws per grid point (> 1: the title says the points are means).
    """
    n = len(roads)
    cols = min(PANELS_PER_ROW, n)
    nrows = math.ceil(n / cols)
    fig = Figure(figsize=(6.4 * cols, 5.2 * nrows), layout='constrained')
    FigureCanvasAgg(fig)
    axes = np.atleast_1d(fig.subplots(nrows, cols, squeeze=False)).ravel()
    (col_a, values_a), (col_b, values_b) = first, second
    for ax, road in zip(axes, roads):
        means = grid_means(
            [r for r in rows if r.variant.road == road], first, second, x_key, y_key
        )
        lines_a = [(means[i, :, 0], means[i, :, 1]) for i in range(len(values_a))]
        lines_b = [(means[:, j, 0], means[:, j, 1]) for j in range(len(values_b))]
        for xs, ys in lines_a:
            ax.plot(xs, ys, '-o', color='C0', markersize=3, linewidth=1.2)
        for xs, ys in lines_b:
            ax.plot(xs, ys, '--', color='C1', linewidth=1.0)
        finite = means[np.all(np.isfinite(means), axis=-1)]
        if finite.size:
            span = np.ptp(finite, axis=0)
            span[span == 0.0] = 1.0
            _label_family(ax, lines_a, values_a, 'C0', span, left=True)
            _label_family(ax, lines_b, values_b, 'C1', span, left=False)
        handles = [
            Line2D(
                [],
                [],
                color='C0',
                marker='o',
                markersize=3,
                label=f'{col_a} constant (labels: its values)',
            ),
            Line2D(
                [], [], color='C1', linestyle='--', label=f'{col_b} constant (labels: its values)'
            ),
        ]
        ax.legend(handles=handles, fontsize='small', loc='best')
        ax.set_xlabel(metric(x_key).heading)
        ax.set_ylabel(metric(y_key).heading)
        mean = f' (each point the mean of up to {samples} draws)' if samples > 1 else ''
        ax.set_title(f'{road}{mean}', fontsize='medium')
        ax.grid(True, alpha=0.3)
        ax.margins(0.15)
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig


def _non_dominated(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices of the points no other point beats on both (lower x and lower y), by x."""
    order = np.lexsort((y, x))
    front: list[int] = []
    best_y = math.inf
    for k in order:
        if y[k] < best_y:
            front.append(int(k))
            best_y = float(y[k])
    return np.array(front, dtype=int)


def tradeoff_figure(
    rows: Sequence[StudyRow],
    x_key: str,
    y_key: str,
    color_by: str,
    roads: Sequence[str],
    samples: int = 1,
) -> Figure:
    """Metric y against metric x for every variant that ran (module docstring).

    ``color_by``: a parameter column, or ``road``. ``samples``: random draws per grid point; the
    non-dominated variants are joined only without draws (a front through random draws would
    read as a choice of design).
    """
    fig = Figure(figsize=(8.0, 6.0), layout='constrained')
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ran = [r for r in rows if r.ok]
    x, y = _xy(ran, x_key, y_key)
    keep = np.isfinite(x) & np.isfinite(y)
    shown = [r for r, k in zip(ran, keep) if k]
    x, y = x[keep], y[keep]
    colours = [r.value(color_by) for r in shown]
    numeric = bool(colours) and all(
        isinstance(c, (int, float)) and not isinstance(c, bool) for c in colours
    )
    several_roads = len(roads) > 1 and color_by != 'road'
    marker_of = {road: ROAD_MARKERS[i % len(ROAD_MARKERS)] for i, road in enumerate(roads)}
    handles: list[Line2D] = []
    if numeric:
        values = np.array(colours, dtype=float)
        lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
        scatter = None
        for road in roads:
            on = np.array([r.variant.road == road for r in shown], dtype=bool)
            if not np.any(on):
                continue
            scatter = ax.scatter(
                x[on],
                y[on],
                c=values[on],
                cmap='viridis',
                vmin=lo,
                vmax=hi if hi > lo else lo + 1.0,
                marker=marker_of[road] if several_roads else 'o',
                s=28,
                edgecolors='none',
            )
        if scatter is not None:
            fig.colorbar(scatter, ax=ax, label=color_by)
    else:
        levels = list(dict.fromkeys(label_value(c) for c in colours))
        for i, level in enumerate(levels):
            for road in roads:
                on = np.array(
                    [
                        label_value(c) == level and r.variant.road == road
                        for c, r in zip(colours, shown)
                    ],
                    dtype=bool,
                )
                if np.any(on):
                    ax.scatter(
                        x[on],
                        y[on],
                        color=f'C{i % 10}',
                        marker=marker_of[road] if several_roads else 'o',
                        s=28,
                    )
            handles.append(
                Line2D([], [], color=f'C{i % 10}', marker='o', linestyle='', label=level)
            )
    if several_roads:
        handles += [
            Line2D([], [], color='0.4', marker=marker_of[road], linestyle='', label=road)
            for road in roads
        ]
    lower_on_both = metric(x_key).direction == LOWER == metric(y_key).direction
    if len(roads) == 1 and samples == 1 and lower_on_both and x.size:
        front = _non_dominated(x, y)
        ax.plot(x[front], y[front], '-', color='0.3', linewidth=0.9, zorder=0)
        handles.append(
            Line2D([], [], color='0.3', label='non-dominated (lower is better on both)')
        )
    if handles:
        title = color_by if not numeric else None
        ax.legend(handles=handles, fontsize='small', title=title, title_fontsize='small')
    ax.set_xlabel(metric(x_key).heading)
    ax.set_ylabel(metric(y_key).heading)
    failed = len(rows) - len(ran)
    dropped = len(ran) - len(shown)
    notes = [f'{len(shown)} variants']
    if failed:
        notes.append(f'{failed} failed, not shown')
    if dropped:
        notes.append(f'{dropped} without a finite value, not shown')
    ax.set_title(
        f'{metric(x_key).label} vs {metric(y_key).label}: ' + ', '.join(notes), fontsize='medium'
    )
    ax.grid(True, alpha=0.3)
    return fig


def write_png(fig: Figure, path: Path) -> None:
    """Save ``fig`` as a PNG (110 dpi)."""
    fig.savefig(path, dpi=110)
