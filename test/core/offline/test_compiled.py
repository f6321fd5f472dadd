"""The numba-compiled kernels give the Python kernels' floats bit for bit (where numba is).

Compiled without fastmath, LLVM must keep every multiplication and addition of the source as
its own rounded operation. A fused multiply-add (one rounding for ``a * b + c``) would change the
last bit of many steps: the cases here are shown to be sensitive to it (an exact fused evaluation
of the increments differs from the source's on some of them), and the compiled kernels must
still equal the models' methods on every one (test_kernel.py's comparison).
"""

from __future__ import annotations

from decimal import Decimal, localcontext

import pytest

from suspension_ros.core.offline import compiled

from .test_kernel import LAWS, cases, check_kernel_against_models, loop_of

KERNELS = compiled.compiled_kernels()


@pytest.fixture(autouse=True)
def _numba() -> None:
    if KERNELS is None:
        pytest.fail('numba (requirements.txt) missing or cannot compile the kernels')


@pytest.mark.parametrize('law_name', sorted(LAWS))
def test_a_compiled_kernel_step_is_the_models_step_or_an_exit(law_name: str) -> None:
    assert KERNELS is not None and KERNELS.compiled
    taken = check_kernel_against_models(KERNELS, law_name, random=2000)
    assert taken > 1000  # most steps regular: the comparison was not vacuous


def fused(a: float, b: float, c: float) -> float:
    """``a * b + c`` rounded once, as a fused multiply-add gives it (exact in 80 digits)."""
    with localcontext() as ctx:
        ctx.prec = 80
        return float(Decimal(a) * Decimal(b) + Decimal(c))


def test_the_cases_would_show_a_fused_multiply_add() -> None:
    # The z_s increment of the affine step, a0 v_u + a1 d + ..., as the source rounds it and as
    # a contraction into fused multiply-adds would: they differ on some of the random cases.
    affine = loop_of('quarter_car_bump.yaml').plant.affine
    assert affine is not None
    a0, a1, a2, a3, a4 = affine.constants[:5]
    differ = 0
    # The random cases the passive comparison runs (its seed is the law's name's length).
    for zs, vs, zu, vu, zr, vr, _ in cases(seed=len('passive'), random=2000)[-2000:]:
        d, dv, e, ev = zs - zu, vs - vu, zr - zu, vr - vu
        rounded = a0 * vu + a1 * d + a2 * dv + a3 * e + a4 * ev
        contracted = a0 * vu
        for coefficient, x in ((a1, d), (a2, dv), (a3, e), (a4, ev)):
            contracted = fused(coefficient, x, contracted)
        differ += rounded != contracted
    assert differ > 100


def test_the_environment_variable_chooses(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(compiled.ENVIRONMENT_VARIABLE, '0')
    assert compiled.compiled_kernels() is None
    assert compiled.kernels(10**9) is compiled.PYTHON
    assert compiled.describe() == 'Python kernels (SUSPENSION_ROS_NUMBA=0)'
    monkeypatch.setenv(compiled.ENVIRONMENT_VARIABLE, '1')
    assert compiled.kernels(1).compiled and compiled.describe().startswith('kernels compiled')
    monkeypatch.setenv(compiled.ENVIRONMENT_VARIABLE, 'sometimes')
    with pytest.raises(ValueError, match="SUSPENSION_ROS_NUMBA='sometimes': expected one of"):
        compiled.kernels(1)


def test_auto_compiles_only_for_a_long_run_then_keeps_them(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv(compiled.ENVIRONMENT_VARIABLE, raising=False)
    compiled._compile.cache_clear()
    try:
        short = compiled.COMPILED_FROM_STEPS - 1
        assert compiled.kernels(short) is compiled.PYTHON
        assert compiled._compile.cache_info().currsize == 0  # numba not even asked
        long = compiled.kernels(compiled.COMPILED_FROM_STEPS)
        assert long.compiled
        assert compiled.kernels(1) is long  # compiled once: every later run takes them
    finally:
        compiled._compile.cache_clear()
        compiled.compiled_kernels()


def test_kernel_choice_sets_and_restores(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(compiled.ENVIRONMENT_VARIABLE, 'auto')
    with compiled.kernel_choice('0'):
        assert compiled.kernels(10**9) is compiled.PYTHON
    assert compiled.kernels(10**9).compiled
    with pytest.raises(ValueError, match='kernel_choice'):
        with compiled.kernel_choice('yes'):
            pass


def test_prefer_compiled_turns_auto_to_1_and_keeps_a_choice(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    for given, after in ((None, '1'), ('auto', '1'), ('0', '0'), ('1', '1')):
        if given is None:
            monkeypatch.delenv(compiled.ENVIRONMENT_VARIABLE, raising=False)
        else:
            monkeypatch.setenv(compiled.ENVIRONMENT_VARIABLE, given)
        compiled.prefer_compiled()
        assert compiled.choice() == after, given
