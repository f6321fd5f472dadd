"""Where a batch keeps its runs: frames buffered by step, stored variant by variant, as records.

The loop writes each step's frame (:mod:`suspension_ros.core.batch.frame`) into a small buffer
of consecutive frames; every :data:`FRAMES_PER_FLUSH` steps :meth:`RecordBlock.store` copies
their recorded rows, transposed, into one block of shape (channels, N, steps), so that each
variant's channel is a contiguous row of it. A record then takes those rows as its arrays: no
copy per variant, and each array is as contiguous as :func:`~suspension_ros.core.closed_loop.
simulate`'s.

The channels every variant of a group has in common are not copied per variant: the time axis
is one array for the group, and the road of variants on the same road one pair of arrays. These
shared arrays are read-only (writing into one would change every record that shares it); the
variant's own channels are ordinary writable arrays.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from suspension_ros.core.batch import frame as fr
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import Scenario
from suspension_ros.core.units import NS_PER_S

#: Steps buffered between two stores (a frame buffer of 513 x 17 x N values: larger buffers
#: store faster, the transposed copy being the costly part). At least 2: the loop relies on the
#: frame of the previous step staying intact while the first frame of a buffer is refilled.
FRAMES_PER_FLUSH = 512

_NAMES = tuple(fr.RECORDED)
#: The frame rows in the order the block holds them: the recorded blocks one after the other.
_BLOCK_FRAME_ROWS = [row for block in fr.RECORDED_BLOCKS for row in range(block.start, block.stop)]
#: Block row of each recorded channel.
_BLOCK_ROW = {name: _BLOCK_FRAME_ROWS.index(row) for name, row in fr.RECORDED.items()}


def loop_times_s(n_steps: int, dt_ns: int) -> np.ndarray:
    """t_k = k * dt_ns / 1e9 for k = 0 .. n - 1, s, shape (n,) (as ``simulate`` stamps rows)."""
    return (np.arange(n_steps, dtype=np.int64) * dt_ns) / NS_PER_S


def read_only(a: np.ndarray) -> np.ndarray:
    """``a`` marked read-only (a channel shared by several records)."""
    a.flags.writeable = False
    return a


class RecordBlock:
    """The recorded channels of N variants over n steps: ``data`` (channels, N, n) float64."""

    def __init__(self, n_variants: int, n_steps: int) -> None:
        self.data = np.empty((len(_BLOCK_ROW), n_variants, n_steps))
        self.n_steps = n_steps

    def store(self, frames: np.ndarray, first_step: int) -> None:
        """Copy the recorded rows of ``frames`` (shape (m, ROWS, N), steps first_step ..)."""
        m = frames.shape[0]
        steps = slice(first_step, first_step + m)
        row = 0
        for block in fr.RECORDED_BLOCKS:
            width = block.stop - block.start
            self.data[row : row + width, :, steps] = frames[:, block].transpose(1, 2, 0)
            row += width

    def channel(self, name: str, variant: int) -> np.ndarray:
        """Variant ``variant``'s channel ``name`` (a row of the block), shape (n,)."""
        return self.data[_BLOCK_ROW[name], variant]


def make_records(
    block: RecordBlock,
    scenarios: Sequence[Scenario],
    time_s: np.ndarray,
    roads: Sequence[tuple[np.ndarray, np.ndarray]],
) -> list[RunRecord]:
    """One record per variant, as ``simulate`` returns it (static tire load and label set).

    ``roads[i]`` is variant i's (heights, rates), shared read-only arrays; ``time_s`` too.
    """
    # Each channel's rows as a list of views, made in one call per channel, not one per value.
    rows = zip(*(list(block.data[_BLOCK_ROW[name]]) for name in _NAMES))
    records = []
    for scenario, (height, rate), own in zip(scenarios, roads, rows):
        rec = RunRecord(time_s, height, rate, **dict(zip(_NAMES, own)))
        rec.static_tire_load_n = scenario.plant.static_tire_load_n
        rec.label = scenario.source
        records.append(rec)
    return records
