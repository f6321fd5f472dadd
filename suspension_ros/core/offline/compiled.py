"""The fast loop's kernels compiled by numba, where numba is installed (optional).

:mod:`~suspension_ros.core.offline.kernel` writes the regular steps out on plain floats; the same
Python source, compiled by ``numba.njit``, runs them about a hundred times faster (some 13 ns a
step against some 1.5 us, passive). The float operations stay those of the source, in its order:
numba compiles without ``fastmath``, so LLVM neither reassociates nor contracts a multiply and an
add into one fused operation (which would round once instead of twice).
``test/core/offline/test_compiled.py`` checks the compiled kernels' steps against the models'
methods bit for bit for every law family (signed zeros, lift-off, overflowing and non-finite
values, random states), and ``test_fast_loop.py`` the whole fast path with them against the
general path.

numba is not a dependency of the package: without it (or with the environment variable
``SUSPENSION_ROS_NUMBA=0``) :func:`compiled_kernels` returns None and the Python kernels run, with
the same results. With it, the first use in a process imports numba (~0.5 s) and compiles the two
kernels (~2 s), or loads them from numba's on-disk cache (``cache=True``: next to this package's
sources in ``__pycache__``, else in numba's user cache directory; ``NUMBA_CACHE_DIR`` moves it).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from functools import cache
from typing import Any, NamedTuple

import numpy as np

from suspension_ros.core.offline import kernel

#: Set to ``0`` to run the Python kernels even where numba is installed.
ENVIRONMENT_VARIABLE = 'SUSPENSION_ROS_NUMBA'


class Kernels(NamedTuple):
    """The two kernels of :mod:`~suspension_ros.core.offline.kernel`, compiled or not."""

    run_steps: Callable[..., kernel.Reached]
    run_passive_steps: Callable[..., kernel.Reached]
    #: True: they index numpy arrays (compiled); False: Python lists are faster for them.
    compiled: bool


PYTHON = Kernels(kernel.run_steps, kernel.run_passive_steps, compiled=False)


def compiled_kernels() -> Kernels | None:
    """The kernels compiled by numba, or None without numba or with ``SUSPENSION_ROS_NUMBA=0``.

    Compiled lazily at the first call that gets them (then from numba's cache), once per process.
    """
    if os.environ.get(ENVIRONMENT_VARIABLE, '1') == '0':
        return None
    return _compile()


@cache
def _compile() -> Kernels | None:
    try:
        import numba  # noqa: PLC0415 - optional, and ~0.5 s to import: only where it is used
    except ImportError:
        return None
    jit: Callable[[Any], Any] = numba.njit(cache=True, nogil=True, fastmath=False)
    compiled = Kernels(jit(kernel.run_steps), jit(kernel.run_passive_steps), compiled=True)
    try:
        _warm_up(compiled)
    except Exception as exc:  # noqa: BLE001 - any failure of an optional compiler: run Python
        warnings.warn(
            f'numba {numba.__version__} could not compile the fast loop\'s kernels '
            f'({type(exc).__name__}: {exc}); the Python kernels run instead (the same results, '
            f'slower); {ENVIRONMENT_VARIABLE}=0 skips numba',
            RuntimeWarning,
            stacklevel=3,
        )
        return None
    return compiled


def _warm_up(compiled: Kernels) -> None:
    """Compile (or load from the cache) both kernels for the argument types the loop passes.

    One step each, with the types of :func:`~suspension_ros.core.offline.fast_loop.run_fast`'s
    calls (float64 arrays, int step indices, float tuples, bools), so that a numba that cannot
    compile them fails here, where the Python kernels can take over, and not in a run.
    """
    road = np.zeros(1)
    rows = [np.zeros(1) for _ in range(7)]
    plant = (0.0,) * 22 + (0.0,) * 5 + (1.0, 1.0, 0.0, 0.0)
    compiled.run_steps(
        0, 1, 0.0, 0.0, 0.0, 0.0, 0.0, road, road, *rows, kernel.PASSIVE, (0.0,) * 4,
        (0.0, False, 0.0, 0.0), plant, True,
    )  # fmt: skip
    compiled.run_passive_steps(0, 1, 0.0, 0.0, 0.0, 0.0, road, road, *rows[:4], plant, True)


def kernels() -> Kernels:
    """The compiled kernels where :func:`compiled_kernels` has them, else the Python ones."""
    return compiled_kernels() or PYTHON


def describe() -> str:
    """Which kernels the fast loop runs, and why: for benchmark headers and reports."""
    if os.environ.get(ENVIRONMENT_VARIABLE, '1') == '0':
        return f'Python kernels ({ENVIRONMENT_VARIABLE}=0)'
    if _compile() is None:
        return 'Python kernels (numba not installed)'
    import numba  # noqa: PLC0415 - imported by _compile already

    return f'kernels compiled by numba {numba.__version__}'
