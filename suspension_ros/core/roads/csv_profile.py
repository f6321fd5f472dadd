"""A road read from a CSV file of distance and height, at constant vehicle speed.

File format (UTF-8 text, comma separated, one point a line):

- two columns: distance along the road (m) and road height (m, z up), e.g. ``12.5,0.013``;
- an optional header row as the first non-comment line (any line whose fields are not both
  numbers there, e.g. ``distance_m,height_m``);
- blank lines and lines starting with ``#`` are skipped;
- distances strictly increasing, at least two points, all values finite.

With x = v (t - t0) the distance travelled since ``start_time_s``, the height is the linear
interpolation of the file's points; before the first distance it is 0 and after the last it is
the last height (both with rate 0). The rate between points is v times the segment's slope, the
exact derivative of the interpolated height. A first height other than 0 (or a first distance
above 0 with a nonzero height) is a step at that point: the height jumps there and the reported
rate is 0, as for the ideal ``step``. A relative path is resolved against the current working
directory of the process that builds the road (the node or ``suspension-sim``), not the scenario
file's folder: a node is handed parameters, not the file they came from.
"""

from __future__ import annotations

import bisect
import csv
import math
from pathlib import Path

import numpy as np

from suspension_ros.core.errors import ParameterError
from suspension_ros.core.roads.sample import RoadSample


def resolve_csv_path(csv_path: str) -> Path:
    """``csv_path`` as an absolute path (relative paths: against the current working directory)."""
    path = Path(csv_path).expanduser()
    return path if path.is_absolute() else Path.cwd() / path


def read_road_csv(csv_path: str) -> tuple[np.ndarray, np.ndarray]:
    """Read a road CSV (module docstring) into distances (m) and heights (m), shapes (N,).

    Raises
    ------
    ParameterError
        Missing or unreadable file, or a bad line; the message names the file and the line.
    """
    where = f'road_generator: csv_path = {csv_path!r}'
    if not csv_path:
        raise ParameterError(f'{where}: profile csv needs a file (distance_m,height_m per line)')
    path = resolve_csv_path(csv_path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise ParameterError(
            f'{where}: cannot read {path}: {exc.strerror or exc} (relative paths are resolved '
            f'against the working directory {Path.cwd()})'
        ) from exc
    except UnicodeDecodeError as exc:
        raise ParameterError(f'{where}: {path} is not UTF-8 text: {exc}') from exc
    distances: list[float] = []
    heights: list[float] = []
    seen_data_or_header = False
    for lineno, row in enumerate(csv.reader(text.splitlines()), start=1):
        if not row or not ''.join(row).strip() or row[0].lstrip().startswith('#'):
            continue
        first = not seen_data_or_header
        seen_data_or_header = True
        if len(row) != 2:
            if first and not _numbers(row):
                continue  # a header with another column count is still a header
            raise ParameterError(
                f'{path}:{lineno}: expected 2 fields (distance_m,height_m), got {len(row)}: '
                f'{",".join(row)!r}'
            )
        values = _numbers(row)
        if values is None:
            if first:
                continue  # header row
            raise ParameterError(
                f'{path}:{lineno}: not two numbers (distance_m,height_m): {",".join(row)!r}'
                ' (only the first line may be a header)'
            )
        d, h = values
        if not (math.isfinite(d) and math.isfinite(h)):
            raise ParameterError(
                f'{path}:{lineno}: distance and height must be finite, got {d!r}, {h!r}'
            )
        if distances and not d > distances[-1]:
            raise ParameterError(
                f'{path}:{lineno}: distance {d!r} m does not increase (previous point: '
                f'{distances[-1]!r} m); '
                'distances must be strictly increasing'
            )
        distances.append(d)
        heights.append(h)
    if len(distances) < 2:
        raise ParameterError(
            f'{path}: needs at least 2 points (distance_m,height_m), found {len(distances)}'
        )
    return np.array(distances), np.array(heights)


def _numbers(row: list[str]) -> tuple[float, float] | None:
    try:
        return float(row[0]), float(row[1])
    except (ValueError, IndexError):
        return None


class CsvRoad:
    """Linear interpolation of (distance, height) points, read at speed ``speed_m_s``.

    Parameters
    ----------
    distances_m : numpy.ndarray, shape (N,)
        Strictly increasing distances, m (N >= 2).
    heights_m : numpy.ndarray, shape (N,)
        Heights, m.
    speed_m_s : float
        v, m/s (> 0).
    start_time_s : float
        t0, s: the wheel is at distance 0 at t0.
    source : str
        Where the points came from (for ``repr``).
    """

    def __init__(
        self,
        distances_m: np.ndarray,
        heights_m: np.ndarray,
        speed_m_s: float,
        start_time_s: float,
        source: str = '<array>',
    ) -> None:
        d = np.asarray(distances_m, dtype=np.float64)
        h = np.asarray(heights_m, dtype=np.float64)
        if d.ndim != 1 or d.shape != h.shape or d.size < 2 or not np.all(np.diff(d) > 0.0):
            raise ValueError(
                'CsvRoad: need >= 2 points with strictly increasing distances and as many heights'
            )
        if not speed_m_s > 0.0:
            raise ValueError(f'CsvRoad: speed_m_s = {speed_m_s!r} m/s: must be > 0')
        # Python lists: bisect on a list and list indexing are the fastest reads CPython has.
        self._d = d.tolist()
        self._h = h.tolist()
        self._slope = (np.diff(h) / np.diff(d)).tolist()
        self.speed_m_s = float(speed_m_s)
        self.start_time_s = float(start_time_s)
        self.source = source

    @classmethod
    def from_file(cls, csv_path: str, speed_m_s: float, start_time_s: float) -> CsvRoad:
        """Read ``csv_path`` (relative: against the working directory) and build the road."""
        d, h = read_road_csv(csv_path)
        return cls(d, h, speed_m_s, start_time_s, source=str(resolve_csv_path(csv_path)))

    @property
    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """The points read: distances (m) and heights (m), shape (N,) each (copies)."""
        return np.array(self._d), np.array(self._h)

    @property
    def length_m(self) -> float:
        """Distance from the first to the last point, m."""
        return self._d[-1] - self._d[0]

    def height_at(self, x_m: float) -> tuple[float, float]:
        """Height (m) and slope dz/dx (m/m) at distance ``x_m``."""
        d = self._d
        if x_m < d[0]:
            return 0.0, 0.0
        if x_m >= d[-1]:
            return self._h[-1], 0.0
        i = bisect.bisect_right(d, x_m) - 1  # d[i] <= x < d[i + 1]: O(log N)
        s = self._slope[i]
        return self._h[i] + s * (x_m - d[i]), s

    def sample(self, time_s: float) -> RoadSample:
        z, slope = self.height_at(self.speed_m_s * (time_s - self.start_time_s))
        return RoadSample(z, self.speed_m_s * slope)

    def __repr__(self) -> str:
        return (
            f'CsvRoad({self.source}, {len(self._d)} points, v={self.speed_m_s} m/s, '
            f't0={self.start_time_s} s)'
        )
