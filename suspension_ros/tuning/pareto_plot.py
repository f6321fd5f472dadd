"""The Pareto figure of ``suspension-tune --pareto``: every point, the front, the marked runs.

Built on :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot state, no display);
matplotlib is imported only when a figure is drawn.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from suspension_ros.metrics.registry import METRICS
from suspension_ros.tuning.pareto import ParetoPoint

__all__ = ['write_pareto_plot']

#: Marker of each reference point drawn beside the front.
_MARKS = {'tuned': ('*', 'C3', 14), 'start': ('s', 'C2', 8), 'passive': ('D', 'k', 7)}


def write_pareto_plot(
    path: Path,
    points: Sequence[ParetoPoint],
    objective_label: str,
    road_holding_key: str,
    marks: Mapping[str, tuple[float, float]],
    title: str,
) -> None:
    """Write the PNG: feasible and infeasible points, the front as a line, the marked runs.

    Parameters
    ----------
    path : Path
        The PNG to write.
    points : sequence of ParetoPoint
        Every evaluated point (:func:`~suspension_ros.tuning.pareto.pareto_points`).
    objective_label : str
        The x axis' label (the objective as written).
    road_holding_key : str
        The y axis' metric key (its registry label and unit are used).
    marks : mapping of str to (objective, road holding)
        Named points to draw on top (``tuned``, ``start``, ``passive``).
    title : str
        The figure title.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 5.0), layout='constrained')
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    feasible = [p for p in points if p.feasible and np.isfinite(p.road_holding)]
    infeasible = [
        p for p in points if not p.feasible and np.isfinite(p.objective + p.road_holding)
    ]
    front = sorted((p for p in points if p.on_front), key=lambda p: p.objective)
    if feasible:
        ax.plot(
            [p.objective for p in feasible],
            [p.road_holding for p in feasible],
            'o',
            color='0.65',
            markersize=3,
            label=f'evaluated, feasible ({len(feasible)})',
        )
    if infeasible:
        ax.plot(
            [p.objective for p in infeasible],
            [p.road_holding for p in infeasible],
            'x',
            color='C1',
            markersize=4,
            label=f'evaluated, infeasible ({len(infeasible)})',
        )
    if front:
        ax.plot(
            [p.objective for p in front],
            [p.road_holding for p in front],
            '-o',
            color='C0',
            markersize=4,
            linewidth=1.2,
            label=f'Pareto front ({len(front)})',
        )
    for name, (f, r) in marks.items():
        if not np.isfinite(f + r):
            continue
        marker, color, size = _MARKS.get(name, ('^', 'C4', 8))
        ax.plot([f], [r], marker, color=color, markersize=size, linestyle='none', label=name)
    ax.set_xlabel(objective_label)
    ax.set_ylabel(METRICS[road_holding_key].heading)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize='small')
    ax.set_title(title, fontsize='medium')
    fig.savefig(path, dpi=110)
