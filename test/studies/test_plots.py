"""The study plots: carpet lines and labels, grid means, trade-off colours and front."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from suspension_ros.studies.evaluate import VariantOutcome
from suspension_ros.studies.plots import (
    _non_dominated,
    carpet_figure,
    grid_means,
    tradeoff_figure,
    write_png,
)
from suspension_ros.studies.table import StudyRow
from suspension_ros.studies.variants import Variant

A = ('controller:skyhook_gain_n_s_per_m', (500.0, 1000.0, 2000.0))
B = ('quarter_car_plant:sprung_mass_kg', (250.0, 350.0))
X, Y = 'wk_rms_m_s2', 'dynamic_tire_load_ratio'


def _rows(roads: tuple[str, ...] = ('bump',), draws: int = 2) -> list[StudyRow]:
    """Synthetic rows: x = a / 1000 + b / 100 + draw, y = a * b / 1e6 - draw; one failure."""
    rows = []
    for road, a, b, d in itertools.product(roads, A[1], B[1], range(draws)):
        i = len(rows)
        variant = Variant(i, f'{road}.yaml', road, d, ((A[0], a), (B[0], b)), ())
        ok = not (a == 2000.0 and b == 350.0 and d == 1)
        metrics = {X: a / 1000 + b / 100 + d, Y: a * b / 1e6 - d} if ok else {}
        rows.append(StudyRow(variant, VariantOutcome(i, ok, '' if ok else 'diverged', metrics)))
    return rows


def test_grid_means_average_the_draws_that_ran() -> None:
    means = grid_means(_rows(), A, B, X, Y)
    assert means.shape == (3, 2, 2)
    # Draws 0 and 1: the mean adds 0.5 to x and takes 0.5 from y.
    assert means[0, 0] == pytest.approx([0.5 + 2.5 + 0.5, 0.125 - 0.5])
    # At (2000, 350) draw 1 failed: the mean is draw 0 alone.
    assert means[2, 1] == pytest.approx([2.0 + 3.5, 0.7])


def test_carpet_has_a_line_per_value_of_each_parameter_labelled(tmp_path: Path) -> None:
    fig = carpet_figure(_rows(('bump', 'pothole')), A, B, X, Y, ['bump', 'pothole'], samples=2)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 2
    for ax, road in zip(axes, ['bump', 'pothole']):
        assert len(ax.lines) == len(A[1]) + len(B[1])
        labels = {t.get_text() for t in ax.texts}
        assert labels == {'500', '1000', '2000', '250', '350'}
        assert ax.get_xlabel() == 'wk rms [m/s^2]'
        assert ax.get_ylabel() == 'dynamic tire load ratio [-]'
        assert ax.get_title().startswith(road) and 'mean of up to 2 draws' in ax.get_title()
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        assert legend[0].startswith(A[0]) and legend[1].startswith(B[0])
    # A line of constant gain runs through the masses: its points are the grid means.
    means = grid_means(_rows(), A, B, X, Y)
    assert list(axes[0].lines[0].get_xdata()) == pytest.approx(list(means[0, :, 0]))
    path = tmp_path / 'carpet.png'
    write_png(fig, path)
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_tradeoff_colour_bar_for_numbers_legend_for_text() -> None:
    rows = _rows(('bump', 'pothole'), draws=2)
    numeric = tradeoff_figure(rows, X, Y, A[0], ['bump', 'pothole'])
    assert len(numeric.axes) == 2  # the plot and its colour bar
    assert numeric.axes[1].get_ylabel() == A[0]
    by_road = tradeoff_figure(rows, X, Y, 'road', ['bump', 'pothole'])
    (ax,) = by_road.axes
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ['bump', 'pothole']
    assert '2 failed, not shown' in ax.get_title() and '22 variants' in ax.get_title()


def test_one_road_joins_the_non_dominated_variants() -> None:
    (ax,) = tradeoff_figure(_rows(draws=1), X, Y, 'road', ['bump']).axes
    front_lines = [line for line in ax.lines if line.get_linestyle() == '-']
    assert len(front_lines) == 1
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert 'non-dominated (lower is better on both)' in labels
    # Through random draws no front is drawn.
    (drawn,) = tradeoff_figure(_rows(draws=2), X, Y, 'road', ['bump'], samples=2).axes
    assert not [line for line in drawn.lines if line.get_linestyle() == '-']


def test_non_dominated_matches_a_brute_force_search() -> None:
    rng = np.random.default_rng(5)
    x, y = rng.random(60), rng.random(60)
    brute = {
        i
        for i in range(60)
        if not any(
            x[j] <= x[i] and y[j] <= y[i] and (x[j], y[j]) != (x[i], y[i]) for j in range(60)
        )
    }
    front = _non_dominated(x, y)
    assert set(front.tolist()) == brute
    assert list(x[front]) == sorted(x[front]) and not math.isnan(float(x[front][0]))
