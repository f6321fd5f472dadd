"""The fast loop's kernels compiled by numba, where numba is installed (optional).

:mod:`~suspension_ros.core.offline.kernel` writes the regular steps out on plain floats; the same
Python source, compiled by ``numba.njit``, runs them about a hundred times faster (some 13 ns a
step against some 1.5 us, passive). The float operations stay those of the source, in its order:
numba compiles without ``fastmath``, so LLVM neither reassociates nor contracts a multiply and an
add into one fused operation (which would round once instead of twice);
``test/core/offline/test_compiled.py`` checks the compiled kernels against the Python ones bit for
bit on every law family, a lift-off run, a random road and non-finite inputs.

numba is not a dependency of the package: without it (or with the environment variable
``SUSPENSION_ROS_NUMBA=0``) :func:`compiled_kernels` returns None and the Python kernels run, with
the same results. With it, the first use in a process imports numba (~0.5 s) and compiles the two
kernels (~2 s), or loads them from numba's on-disk cache (``cache=True``: next to this package's
sources in ``__pycache__``, else in numba's user cache directory; ``NUMBA_CACHE_DIR`` moves it).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from functools import cache
from typing import Any, NamedTuple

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
    return Kernels(jit(kernel.run_steps), jit(kernel.run_passive_steps), compiled=True)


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
