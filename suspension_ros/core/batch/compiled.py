"""The batch's block kernel compiled by numba, for the groups it does, where numba is installed.

:func:`block_kernel_for` gives a :class:`BlockKernel` for a group whose plant is the linear quarter
car, whose actuator is ideal and whose law is of the ``linear`` family (passive, skyhook,
groundhook, hybrid, LQR, pressure control, mass-flow velocity) or the clipped or on-off
skyhook; :func:`~suspension_ros.core.batch.loop.run_group` then lets it do the steps of each
block of frames (:mod:`~suspension_ros.core.batch.block_kernel`), and does with the numpy forms
only the steps it returns at (a tire leaving the road within the step). Any other group, or no
numba, runs the numpy forms as before, with the same results to round-off.

The choice follows the fast loop's (:mod:`suspension_ros.core.offline.compiled`, the same
``SUSPENSION_ROS_NUMBA``): ``0`` never, ``1`` wherever numba is, ``auto`` (default) where it
pays for its first use, or at once once this process has loaded the kernel. Its first use in a
process costs numba's import and the kernel's load from numba's on-disk cache (its compilation,
~3 s, the first time on a machine), about :data:`LOAD_S`; what it saves is mostly the numpy
forms' fixed cost per call, so it depends on the steps more than on the variants
(:func:`expected_saving_s`). Not the fast loop's rule in variant-steps: 500,000 variant-steps
are 5,000 steps of 100 variants (0.14 s saved) or 500 steps of 1000 (0.025 s). A study that runs
many batches in one process sets ``SUSPENSION_ROS_NUMBA=1``: the load is paid once.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np

from suspension_ros.core.batch import block_kernel
from suspension_ros.core.batch import frame as fr
from suspension_ros.core.batch.actuators import BatchActuator, BatchIdealActuator
from suspension_ros.core.batch.controllers import (
    BatchClippedSkyhook,
    BatchController,
    BatchLinearLaw,
    BatchOnOffSkyhook,
)
from suspension_ros.core.batch.plant import BatchQuarterCar
from suspension_ros.core.offline.compiled import ENVIRONMENT_VARIABLE, choice

#: The kernel's first use in a process, s: numba's import (0.3-0.4 s) and the kernel's load from
#: its cache (0.4-0.6 s), measured on the development machine (loaded, numba 0.68.1).
LOAD_S = 1.0
#: What the kernel saves against the numpy forms, s: per step (their ~14 calls of ~2 us each)
#: and per variant-step (measured: 27-36 us per step saved for 1-100 variants, 50 us for 1000;
#: docs/batch.md, "Speed and memory").
SAVING_S_PER_STEP = 25e-6
SAVING_S_PER_VARIANT_STEP = 25e-9

Law = tuple[int, np.ndarray, np.ndarray]


def expected_saving_s(n_variants: int, n_steps: int) -> float:
    """The time the kernel saves on a group of ``n_variants`` x ``n_steps``, s (an estimate)."""
    return n_steps * (SAVING_S_PER_STEP + n_variants * SAVING_S_PER_VARIANT_STEP)


def kernel_law(controller: BatchController) -> Law | None:
    """(law family, rows, gains) of :func:`~block_kernel.run_block` for a law, or None."""
    if isinstance(controller, BatchLinearLaw):
        rows = np.array(controller.rows, dtype=np.int64)
        gains = np.ascontiguousarray(controller.gains, dtype=np.float64)
        return block_kernel.LINEAR, rows, gains
    no_rows = np.zeros(0, dtype=np.int64)
    if isinstance(controller, BatchClippedSkyhook):
        return block_kernel.CLIPPED_SKYHOOK, no_rows, controller.neg_gain[None, :].copy()
    if isinstance(controller, BatchOnOffSkyhook):
        return block_kernel.ON_OFF_SKYHOOK, no_rows, np.stack(controller.dampings)
    return None


class BlockKernel:
    """The compiled :func:`~block_kernel.run_block` bound to one group's models.

    Parameters
    ----------
    run_block : callable
        The compiled kernel.
    plant, law, actuator :
        The group's models; the kernel reads their constants and keeps the actuator's held
        force up to date, so that a step the caller does with the numpy forms goes on from it.
    """

    def __init__(
        self,
        run_block: Callable[..., int],
        plant: BatchQuarterCar,
        law: Law,
        actuator: BatchIdealActuator,
    ) -> None:
        form = plant.affine_form
        assert form is not None, 'BlockKernel: the plant is not linear'
        coefficients, floor, mass, check_stages = form
        self._run = run_block
        self._actuator = actuator
        self._constants = (
            *law,
            np.ascontiguousarray(actuator.step_constants),
            coefficients,
            floor,
            mass,
            check_stages,
        )

    def run(self, buffer: np.ndarray, start: int, stop: int) -> int:
        """Steps ``start .. stop - 1`` of ``buffer`` (shape (m + 1, ROWS, N)); the first not done.

        ``stop`` when all were done; else the step the caller does with the numpy forms.
        """
        reached = self._run(buffer, start, stop, self._actuator.force, *self._constants)
        if reached > start:
            # The force of the last step done: a view of its frame row, as the numpy form keeps.
            self._actuator.hold(buffer[reached - 1, fr.FA])
        return reached


def block_kernel_for(
    plant: BatchQuarterCar,
    controller: BatchController,
    actuator: BatchActuator,
    n_steps: int,
) -> BlockKernel | None:
    """The compiled kernel for a group's models, or None: the numpy forms (module docstring).

    ``n_steps`` is the group's steps (the ``auto`` rule: :func:`expected_saving_s` of them and
    the plant's variants against :data:`LOAD_S`).
    """
    law = kernel_law(controller)
    if plant.affine_form is None or law is None or not isinstance(actuator, BatchIdealActuator):
        return None
    how = choice()
    if how == '0':
        return None
    if (
        how == 'auto'
        and expected_saving_s(plant.n, n_steps) < LOAD_S
        and _compile.cache_info().currsize == 0
    ):
        return None
    run_block = _compile()
    if run_block is None:
        return None
    return BlockKernel(run_block, plant, law, actuator)


@cache
def _compile() -> Callable[..., int] | None:
    try:
        import numba  # noqa: PLC0415 - optional, and ~0.5 s to import: only where it is used
    except ImportError:
        return None
    jit: Callable[[Any], Any] = numba.njit(cache=True, nogil=True, fastmath=False)
    run_block = jit(block_kernel.run_block)
    try:
        _warm_up(run_block)
    except Exception as exc:  # noqa: BLE001 - any failure of an optional compiler: numpy forms
        warnings.warn(
            f'numba {numba.__version__} could not compile the batch\'s block kernel '
            f'({type(exc).__name__}: {exc}); the numpy forms run instead (the same results, '
            f'slower); {ENVIRONMENT_VARIABLE}=0 skips numba',
            RuntimeWarning,
            stacklevel=3,
        )
        return None
    return run_block


def _warm_up(run_block: Callable[..., int]) -> None:
    """Compile (or load) the kernel for the argument types :class:`BlockKernel` passes."""
    n = 1
    buffer = np.zeros((2, fr.ROWS, n))
    zeros = np.zeros(n)
    run_block(
        buffer,
        0,
        1,
        zeros,
        block_kernel.LINEAR,
        np.zeros(0, dtype=np.int64),
        np.zeros((0, n)),
        np.zeros((5, n)),
        np.zeros((10, 8, n)),
        zeros,
        np.ones(n),
        True,
    )


def describe() -> str:
    """Which forms a qualifying group of the batch runs, and why: for benchmark reports."""
    how = choice()
    if how == '0':
        return f'numpy forms ({ENVIRONMENT_VARIABLE}=0)'
    if _compile() is None:
        return 'numpy forms (numba not installed or not working)'
    import numba  # noqa: PLC0415 - imported by _compile already

    if how == 'auto':
        return (
            f'block kernel compiled by numba {numba.__version__} where it saves its '
            f'{LOAD_S:g} s load or once loaded ({ENVIRONMENT_VARIABLE}=auto), else numpy forms'
        )
    return f'block kernel compiled by numba {numba.__version__}'
