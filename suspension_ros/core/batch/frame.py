"""The rows of one step of a batch: what every vectorised model reads and writes, shape (ROWS, N).

A batch holds each step k of its N variants as one *frame*, an array of shape ``(ROWS, N)``
(row = quantity, column = variant): the road sample of step k, the actuator force held over
``[t_k, t_k+1]``, the plant state at t_k and its outputs, the command and the actuator's demand.
The rows are ordered for the plant's step: rows ``ZR .. VU`` (0 .. 7) are its inputs, read as one
block, and it writes its results for step k + 1 as one block, rows ``ZS .. STAGE_END - 1`` of the
next frame (state, outputs, and the tire force of the four RK4 stages that the lift-off check
reads). The other rows follow.

Row ``ONE`` is the constant 1: it carries the static tire load into the affine step of the
linear plant (:mod:`suspension_ros.core.batch.affine`).
"""

from __future__ import annotations

import numpy as np

#: Road height z_r at t_k, m.
ZR = 0
#: Road rate v_r at t_k, m/s.
VR = 1
#: The constant 1 (the affine terms of the plant step).
ONE = 2
#: Actuator force held over [t_k, t_k+1], N (the plant's input; ``actuator_force_n``).
FA = 3
#: Plant state at t_k: body and wheel displacement (m) and velocity (m/s).
ZS = 4
VS = 5
ZU = 6
VU = 7
#: Number of rows the plant step reads: ZR .. VU.
PLANT_INPUTS = 8
#: Suspension force and total tire force at t_k, N (``suspension_force_n``, ``tire_force_n``).
F_SUSP = 8
F_TIRE = 9
#: Total tire force of the four RK4 stages of step k - 1 without the lift-off clamp, N (scratch).
STAGE = 10
STAGE_END = 14
#: Body acceleration at t_k without gravity, m/s^2.
ACCEL = 14
#: The controller's command of step k (N, or the unit the actuator reads it in).
COMMAND = 15
#: The actuator's (saturated) demand of step k, N.
DEMAND = 16
#: Rows of a frame.
ROWS = 17

#: Record channel -> frame row, for every channel a variant has of its own (the time and the road
#: are shared: :mod:`suspension_ros.core.batch.recording`). Two blocks of consecutive rows, in
#: the order of :data:`RECORDED_BLOCKS`.
RECORDED: dict[str, int] = {
    'actuator_force_n': FA,
    'sprung_position_m': ZS,
    'sprung_velocity_m_s': VS,
    'unsprung_position_m': ZU,
    'unsprung_velocity_m_s': VU,
    'suspension_force_n': F_SUSP,
    'tire_force_n': F_TIRE,
    'body_acceleration_m_s2': ACCEL,
    'command_n': COMMAND,
    'actuator_demand_n': DEMAND,
}
#: The recorded rows as slices of a frame: FA .. F_TIRE and ACCEL .. DEMAND.
RECORDED_BLOCKS: tuple[slice, ...] = (slice(FA, F_TIRE + 1), slice(ACCEL, DEMAND + 1))


class Frame:
    """One frame, ``rows`` of shape (ROWS, N), and a named view of each row or block of rows.

    The views are made once per frame of the loop's buffer, not once per step: a step reads
    and writes them by name (``frame.command``), which costs an attribute lookup where slicing
    would make a new view object each time.
    """

    __slots__ = (
        'rows',
        'zr',
        'vr',
        'fa',
        'zs',
        'vs',
        'zu',
        'vu',
        'f_susp',
        'f_tire',
        'accel',
        'command',
        'demand',
        'plant_inputs',
        'plant_outputs',
        'state_outputs',
        'stage',
    )

    def __init__(self, rows: np.ndarray) -> None:
        if rows.shape[0] != ROWS or rows.ndim != 2:
            raise ValueError(f'Frame: rows must have shape ({ROWS}, N), got {rows.shape}')
        self.rows = rows
        self.zr, self.vr, self.fa = rows[ZR], rows[VR], rows[FA]
        self.zs, self.vs, self.zu, self.vu = rows[ZS], rows[VS], rows[ZU], rows[VU]
        self.f_susp, self.f_tire, self.accel = rows[F_SUSP], rows[F_TIRE], rows[ACCEL]
        self.command, self.demand = rows[COMMAND], rows[DEMAND]
        #: Rows ZR .. VU: what the plant's step reads.
        self.plant_inputs = rows[:PLANT_INPUTS]
        #: Rows ZS .. STAGE_END - 1: what the linear plant's step writes (into the next frame).
        self.plant_outputs = rows[ZS:STAGE_END]
        #: Rows ZS .. F_TIRE: the same without the stage tire forces (no lift-off to check).
        self.state_outputs = rows[ZS:STAGE]
        self.stage = rows[STAGE:STAGE_END]


def frames_of(buffer: np.ndarray) -> list[Frame]:
    """The frames of a buffer of shape (m, ROWS, N), one :class:`Frame` each."""
    return [Frame(buffer[i]) for i in range(buffer.shape[0])]
