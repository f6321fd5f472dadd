"""The variants of a study: every scenario x every grid point (full factorial) x every draw.

Order (the row order of the table): scenario files as given, then the grid points with the last
``--grid`` varying fastest (``itertools.product``), then the draws 0 .. N-1.

Random draws come from ``numpy.random.Generator`` (PCG64): one generator per ``--random``
parameter, seeded from ``--seed`` and the parameter's column name (``SeedSequence(seed,
spawn_key=(crc32(column),))``), so adding or reordering a ``--random`` leaves the other
parameters' draws as they were. Draw ``d`` holds the same values at every grid point and on every
road (common random numbers): the difference between two grid points is not sampling noise.
"""

from __future__ import annotations

import itertools
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path, PurePath

import numpy as np

from suspension_ros.core.parameters import ParamValue
from suspension_ros.studies.spec import GridSpec, RandomSpec, SpecError


@dataclass(frozen=True)
class Variant:
    """One run of a study.

    Attributes
    ----------
    index : int
        Row of the table, 0 .. count-1.
    scenario : str
        The scenario file as given.
    road : str
        Its short label (the file name without ``.yaml``, longer where two would be the same).
    draw : int
        Index of the random draw, 0 .. samples-1 (0 without ``--random``).
    values : tuple of (str, value)
        Column -> value of every varied parameter, grids first, then the random ones.
    overrides : tuple of str
        What :func:`~suspension_ros.core.scenario.load_scenario` applies after the file: the
        study's ``-p`` first, then one ``[node:]name:=value`` per varied parameter.
    """

    index: int
    scenario: str
    road: str
    draw: int
    values: tuple[tuple[str, ParamValue], ...]
    overrides: tuple[str, ...]


def road_labels(scenarios: Sequence[str]) -> tuple[str, ...]:
    """Short unique labels of scenario paths: their stems, with as much parent as tells apart.

    Raises
    ------
    SpecError
        The same file twice.
    """
    resolved = [str(Path(s).resolve()) for s in scenarios]
    for i, path in enumerate(resolved):
        if path in resolved[:i]:
            raise SpecError(f'{scenarios[i]}: this scenario is given twice; give each file once')
    parts = [PurePath(s).with_suffix('').parts or (s,) for s in scenarios]
    depth = [1] * len(parts)
    while True:
        labels = ['/'.join(p[-d:]) for p, d in zip(parts, depth)]
        clashes = {label for label in labels if labels.count(label) > 1}
        grown = [
            d + 1 if label in clashes and d < len(p) else d
            for p, d, label in zip(parts, depth, labels)
        ]
        if not clashes or grown == depth:
            # Different resolved paths with the same written tail: the full paths tell apart.
            return tuple(labels if not clashes else resolved)
        depth = grown


def draw_values(spec: RandomSpec, samples: int, seed: int) -> tuple[ParamValue, ...]:
    """``samples`` draws of ``spec``'s distribution, from ``seed`` and the parameter's column."""
    key = zlib.crc32(spec.target.column.encode('utf-8'))
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(key,)))
    if spec.distribution == 'normal':
        return tuple(float(v) for v in rng.normal(spec.a, spec.b, samples))
    if spec.distribution == 'uniform':
        return tuple(float(v) for v in rng.uniform(spec.a, spec.b, samples))
    return tuple(int(v) for v in rng.integers(spec.a, spec.b, samples, endpoint=True))


@dataclass(frozen=True)
class Study:
    """What a study runs: scenario files, grids, random parameters, draws, seed, fixed overrides.

    Attributes
    ----------
    scenarios : tuple of str
        Scenario files as given (each a road of the study).
    grids : tuple of GridSpec
        Full factorial over these, in order.
    randoms : tuple of RandomSpec
        Drawn ``samples`` times each.
    samples : int
        Draws per grid point and road (1 without ``randoms``).
    seed : int
        Seed of the draws (>= 0).
    base_overrides : tuple of str
        ``-p`` overrides applied to every variant, before the varied parameters.
    """

    scenarios: tuple[str, ...]
    grids: tuple[GridSpec, ...] = ()
    randoms: tuple[RandomSpec, ...] = ()
    samples: int = 1
    seed: int = 0
    base_overrides: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.scenarios:
            raise SpecError('a study needs at least one scenario file')
        if self.samples < 1:
            raise SpecError(f'--samples {self.samples}: must be at least 1')
        if self.samples > 1 and not self.randoms:
            raise SpecError(
                f'--samples {self.samples}: draws of what? give the parameters to draw with '
                '--random (the runs are deterministic: repeating one gives the same numbers)'
            )
        if self.seed < 0:
            raise SpecError(f'--seed {self.seed}: must be >= 0')
        seen: dict[str, str] = {}
        for spec in (*self.grids, *self.randoms):
            option = '--grid' if isinstance(spec, GridSpec) else '--random'
            column = spec.target.column
            if column in seen:
                raise SpecError(
                    f'{option} {spec.text}: {column} is varied twice (also by {seen[column]}); '
                    'vary each parameter once'
                )
            seen[column] = f'{option} {spec.text}'

    @property
    def columns(self) -> tuple[str, ...]:
        """The varied parameters' columns: grids first, then the random ones."""
        return tuple(s.target.column for s in (*self.grids, *self.randoms))

    @property
    def grid_points(self) -> int:
        """Number of grid points (1 without grids)."""
        return int(np.prod([len(g.values) for g in self.grids], dtype=np.int64))

    @property
    def count(self) -> int:
        """Number of variants: scenarios x grid points x samples."""
        return len(self.scenarios) * self.grid_points * self.samples

    def draws(self) -> dict[str, tuple[ParamValue, ...]]:
        """Column -> the ``samples`` draws of each random parameter."""
        return {s.target.column: draw_values(s, self.samples, self.seed) for s in self.randoms}

    def variants(self) -> list[Variant]:
        """Every variant, in table order (module docstring)."""
        roads = road_labels(self.scenarios)
        draws = self.draws()
        grid_columns = [g.target for g in self.grids]
        random_targets = [r.target for r in self.randoms]
        out: list[Variant] = []
        for scenario, road in zip(self.scenarios, roads):
            for point in itertools.product(*(g.values for g in self.grids)):
                fixed = list(zip(grid_columns, point))
                for d in range(self.samples):
                    varied = fixed + [(t, draws[t.column][d]) for t in random_targets]
                    out.append(
                        Variant(
                            index=len(out),
                            scenario=scenario,
                            road=road,
                            draw=d,
                            values=tuple((t.column, v) for t, v in varied),
                            overrides=self.base_overrides
                            + tuple(t.override(v) for t, v in varied),
                        )
                    )
        return out
