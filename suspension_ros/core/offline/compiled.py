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

numba is optional at run time (``requirements.txt`` installs it; without it the Python kernels
run, with the same results). Its first use in a process costs a one-off import (~0.5 s) and a
compilation of the two kernels (~2 s), or their load from numba's on-disk cache (``cache=True``:
next to this package's sources in ``__pycache__``, else in numba's user cache directory;
``NUMBA_CACHE_DIR`` moves it), some 0.6-0.9 s. Per simulated second the compiled kernels save
about 1 ms, so by default (``SUSPENSION_ROS_NUMBA`` unset or ``auto``) a run takes them only when
it pays that back: from :data:`COMPILED_FROM_STEPS` steps on, or at once when an earlier run of the
process has compiled them. ``SUSPENSION_ROS_NUMBA=1`` takes them for every run (the benchmark,
a study of many short runs), ``0`` never.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import cache
from typing import Any, NamedTuple

import numpy as np

from suspension_ros.core.errors import ParameterError
from suspension_ros.core.offline import kernel

#: ``auto`` (default), ``1`` (compiled kernels for every run) or ``0`` (the Python kernels only).
ENVIRONMENT_VARIABLE = 'SUSPENSION_ROS_NUMBA'
_CHOICES = ('auto', '1', '0')

#: Under ``auto``, the steps from which a run takes the compiled kernels when this process has not
#: compiled them yet: their one-off load (~0.7 s) against the ~1 ms they save per simulated
#: second at 1 kHz (about 2,000 against 500 ns a step, passive).
COMPILED_FROM_STEPS = 500_000


class Kernels(NamedTuple):
    """The two kernels of :mod:`~suspension_ros.core.offline.kernel`, compiled or not."""

    run_steps: Callable[..., kernel.Reached]
    run_passive_steps: Callable[..., kernel.Reached]
    #: True: they index numpy arrays (compiled); False: Python lists are faster for them.
    compiled: bool


PYTHON = Kernels(kernel.run_steps, kernel.run_passive_steps, compiled=False)


def _choice() -> str:
    value = os.environ.get(ENVIRONMENT_VARIABLE, 'auto').strip().lower() or 'auto'
    if value not in _CHOICES:
        raise ParameterError(
            f'environment variable {ENVIRONMENT_VARIABLE}={value!r}: expected one of '
            f'{", ".join(_CHOICES)} (auto: the compiled kernels where they pay their load; 1: '
            'always; 0: never); unset it for auto'
        )
    return value


def choice() -> str:
    """``SUSPENSION_ROS_NUMBA`` as read now: ``auto``, ``1`` or ``0`` (ValueError otherwise).

    Shared by every numba-compiled kernel of the package (the batch's too).
    """
    return _choice()


def prefer_compiled() -> None:
    """``auto`` (or unset) becomes ``1`` for this process and the ones it starts; 0 or 1 stay.

    For a command that runs many batches or runs in one process (``suspension-tune``): from the
    second on, the compiled kernels' one-off load has paid, which ``auto`` cannot know at first.
    """
    if choice() == 'auto':
        os.environ[ENVIRONMENT_VARIABLE] = '1'


def compiled_kernels() -> Kernels | None:
    """The kernels compiled by numba, or None without numba or with ``SUSPENSION_ROS_NUMBA=0``.

    Compiled lazily at the first call that gets them (then from numba's cache), once per process.
    """
    if _choice() == '0':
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


def kernels(steps: int) -> Kernels:
    """The kernels for a run of ``steps`` steps: compiled where they pay (module docstring).

    ``SUSPENSION_ROS_NUMBA=1``: compiled wherever numba is; ``0``: Python; ``auto``: compiled
    from :data:`COMPILED_FROM_STEPS` steps on or once this process has them, else Python.
    """
    choice = _choice()
    if choice == '0':
        return PYTHON
    if choice == 'auto' and steps < COMPILED_FROM_STEPS and _compile.cache_info().currsize == 0:
        return PYTHON
    return _compile() or PYTHON


def describe() -> str:
    """Which kernels the fast loop runs, and why: for benchmark headers and reports."""
    choice = _choice()
    if choice == '0':
        return f'Python kernels ({ENVIRONMENT_VARIABLE}=0)'
    if _compile() is None:
        return 'Python kernels (numba not installed)'
    import numba  # noqa: PLC0415 - imported by _compile already

    if choice == 'auto':
        return (
            f'kernels compiled by numba {numba.__version__} from {COMPILED_FROM_STEPS} steps '
            f'on or once compiled ({ENVIRONMENT_VARIABLE}=auto), else Python'
        )
    return f'kernels compiled by numba {numba.__version__}'


@contextmanager
def kernel_choice(choice: str) -> Iterator[None]:
    """Run the block with ``SUSPENSION_ROS_NUMBA=choice`` (``auto``, ``1``, ``0``), then restore.

    For measurements and tests that compare the two kernels in one process.
    """
    if choice not in _CHOICES:
        raise ValueError(f'kernel_choice({choice!r}): expected one of {", ".join(_CHOICES)}')
    before = os.environ.get(ENVIRONMENT_VARIABLE)
    os.environ[ENVIRONMENT_VARIABLE] = choice
    try:
        yield
    finally:
        if before is None:
            del os.environ[ENVIRONMENT_VARIABLE]
        else:
            os.environ[ENVIRONMENT_VARIABLE] = before
