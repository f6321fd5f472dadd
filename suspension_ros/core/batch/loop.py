"""The closed loop of a group of variants, stepped together as ``simulate`` steps one scenario.

Per step k, for all N variants at once, in the order of :class:`~suspension_ros.core.
closed_loop.ClosedLoop.step`:

1. frame k holds the plant state at t_k and its outputs (written by the plant's step k - 1);
2. the road sample of t_k is in it (sampled for every step before the loop:
   :mod:`suspension_ros.core.batch.roads`, once per distinct road, and written into a block of
   frames at once); the controller writes its command from the measurements of step k; the
   actuator its force over [t_k, t_k+1];
3. the plant integrates to t_k+1 and writes the state and outputs into frame k + 1.

Every model is a vectorised form (:mod:`~suspension_ros.core.batch.plant`,
:mod:`~suspension_ros.core.batch.controllers`, :mod:`~suspension_ros.core.batch.actuators`), a
handful of numpy operations on arrays of N values per step; the frames go to the records every
:data:`~suspension_ros.core.batch.recording.FRAMES_PER_FLUSH` steps. For a group the compiled
block kernel does (:func:`~suspension_ros.core.batch.compiled.block_kernel_for`: linear plant,
ideal actuator, a state-feedback law), the kernel does the steps of each block of frames in one
call, with the same arithmetic per variant, and the numpy forms only the steps it returns at (a
tire that may leave the road within the step: the plant's stage path).

Divergence: numpy's warnings are off inside the loop, and a variant whose values stop being
finite goes on as NaN without touching the others. It is found cheaply, not per value: NaN and
infinity stay in the state once they are there (every model passes them on), so at each store
the last frame stored and the state after it, and every command stored, are tested; a
variant with a non-finite value there (or a gas spring at zero volume, whose values are not the
scalar plant's) is *flagged*: its record is not made, and the caller runs it one by one, where
``simulate`` raises its :class:`~suspension_ros.core.closed_loop.DivergenceError` with the step,
time and variables as it would alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from suspension_ros.core.batch import frame as fr
from suspension_ros.core.batch.actuators import make_batch_actuator
from suspension_ros.core.batch.compiled import block_kernel_for
from suspension_ros.core.batch.controllers import make_batch_controller
from suspension_ros.core.batch.frame import frames_of
from suspension_ros.core.batch.plant import BatchQuarterCar
from suspension_ros.core.batch.recording import (
    FRAMES_PER_FLUSH,
    RecordBlock,
    loop_times_s,
    make_records,
    read_only,
)
from suspension_ros.core.batch.roads import sample_road
from suspension_ros.core.batch.variants import Variant
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.units import NS_PER_S


@dataclass
class GroupResult:
    """What a group's run gives: a record per variant, or None where it was flagged."""

    records: list[RunRecord | None]
    #: Variants whose values left the finite numbers (or their elements' domain), bool (N,).
    flagged: np.ndarray
    #: Steps in which some variant's tire left the road within the step (stage path taken).
    clamped_steps: int
    #: Whether the compiled block kernel did the regular steps (else the numpy forms did all).
    compiled: bool = False


class _Roads:
    """The road samples of every step, per distinct road, and how a step fills its frame."""

    def __init__(self, variants: Sequence[Variant], time_s: np.ndarray) -> None:
        # The planner builds one road object per distinct road: its identity is the road's key.
        keys: dict[int, int] = {}
        columns: list[tuple[np.ndarray, np.ndarray]] = []
        index = []
        for v in variants:
            key = id(v.road)
            if key not in keys:
                keys[key] = len(columns)
                h, r = sample_road(v.road, time_s)
                columns.append((read_only(h), read_only(r)))
            index.append(keys[key])
        #: Each variant's (heights, rates), shape (n,) each, shared read-only arrays.
        self.per_variant = [columns[i] for i in index]
        self._one = len(columns) == 1
        if self._one:
            self._h, self._r = columns[0]
        else:
            # Time-major (n, distinct roads): a block of steps reads a block of rows of each.
            self._h2 = np.stack([c[0] for c in columns], axis=1)
            self._r2 = np.stack([c[1] for c in columns], axis=1)
            self._index = np.array(index)

    def fill(self, first_step: int, frames: np.ndarray) -> None:
        """Write the road of steps ``first_step ..`` into rows ZR and VR of ``frames``.

        ``frames`` has shape (m, ROWS, N), frame i for step ``first_step + i``. The road does
        not depend on the state: one block of steps is one assignment per row, not one per step.
        """
        steps = slice(first_step, first_step + frames.shape[0])
        if self._one:
            frames[:, fr.ZR] = self._h[steps, None]
            frames[:, fr.VR] = self._r[steps, None]
        else:
            frames[:, fr.ZR] = self._h2[steps][:, self._index]
            frames[:, fr.VR] = self._r2[steps][:, self._index]


def run_group(variants: Sequence[Variant]) -> GroupResult:
    """Run the variants of one group (same :attr:`Variant.group`) together; module docstring."""
    first = variants[0]
    dt_ns, n_steps = first.dt_ns, first.n_steps
    if any(v.group != first.group for v in variants):
        raise ValueError('run_group: the variants are not of one group')
    if FRAMES_PER_FLUSH < 2:
        # The actuator keeps the previous step's frame row; refilling frame 0 from frame 1
        # would overwrite it.
        raise ValueError(f'run_group: FRAMES_PER_FLUSH must be >= 2, got {FRAMES_PER_FLUSH}')
    dt_s = dt_ns / NS_PER_S
    scenarios = [v.scenario for v in variants]
    n = len(variants)
    time_s = loop_times_s(n_steps, dt_ns)
    roads = _Roads(variants, time_s)
    plant = BatchQuarterCar([s.plant for s in scenarios], dt_s, kind=first.structure[0])
    controller = make_batch_controller(
        [s.controller for s in scenarios], [v.law for v in variants], dt_s
    )
    actuator = make_batch_actuator([s.actuator for s in scenarios], dt_s)
    block = RecordBlock(n, n_steps)

    buffer = np.zeros((FRAMES_PER_FLUSH + 1, fr.ROWS, n))
    buffer[:, fr.ONE] = 1.0
    frames = frames_of(buffer)
    bad = np.zeros(n, dtype=bool)
    plant.start(frames[0])
    kernel = block_kernel_for(plant, controller, actuator, n_steps)
    command, actuate, integrate = controller.command, actuator.step, plant.step
    times = time_s.tolist()
    first_step = 0
    with np.errstate(all='ignore'):
        while first_step < n_steps:
            m = min(FRAMES_PER_FLUSH, n_steps - first_step)
            roads.fill(first_step, buffer[:m])
            j = 0
            while j < m:
                if kernel is not None:
                    # The kernel does the regular steps; it returns at one it cannot do.
                    j = kernel.run(buffer, j, m)
                    if j == m:
                        break
                frame = frames[j]
                command(times[first_step + j], frame)
                actuate(frame)
                integrate(frame, frames[j + 1])
                j += 1
            block.store(buffer[:m], first_step)
            # A command the actuator clipped back to finite values would not stay in the
            # state: every command is tested; the rest stays non-finite once it is.
            bad |= ~np.isfinite(buffer[:m, fr.COMMAND].sum(axis=0))
            bad |= ~np.isfinite(buffer[m - 1].sum(axis=0))
            bad |= ~np.isfinite(buffer[m, fr.ZS : fr.ACCEL + 1].sum(axis=0))
            # Frame m (the state after the block) starts the next block. The previous frame,
            # m - 1, is not overwritten by it (FRAMES_PER_FLUSH >= 2): the actuator keeps its
            # force as a view of the row it last wrote.
            buffer[0] = buffer[m]
            first_step += m
    flagged = bad | plant.failed
    records: list[RunRecord | None] = list(
        make_records(block, scenarios, read_only(time_s), roads.per_variant)
    )
    for i in np.flatnonzero(flagged):
        records[i] = None
    return GroupResult(records, flagged, plant.clamped_steps, kernel is not None)
