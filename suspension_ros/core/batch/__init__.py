"""Batch simulation: many variants of a scenario at once, vectorised over the variants.

``simulate_batch(scenarios, duration_s=None)`` gives the records ``simulate`` gives one by one
(to round-off), stepping all variants of a group in a few numpy operations per step (state
arrays of shape (rows, N), one column per variant). What is vectorised, what runs one by one,
and how a diverging variant is reported: docs/batch.md and :mod:`~suspension_ros.core.batch.run`.

Modules, one job each: ``frame`` (the rows of a step), ``roads`` (road profiles over time),
``rk4`` and ``affine`` (the plant's step, stage by stage and as one affine map), ``elements``,
``plant``, ``controllers``, ``actuators`` (the vectorised models), ``variants`` (which scenarios
run together), ``recording`` (frames to records), ``loop`` (a group's run), ``errors``, ``run``
(the entry points).
"""

from suspension_ros.core.batch.errors import VariantDivergenceError
from suspension_ros.core.batch.run import (
    MAX_GROUP_VARIANTS,
    Outcome,
    simulate_batch,
    simulate_batch_outcomes,
)

__all__ = [
    'MAX_GROUP_VARIANTS',
    'Outcome',
    'VariantDivergenceError',
    'simulate_batch',
    'simulate_batch_outcomes',
]
