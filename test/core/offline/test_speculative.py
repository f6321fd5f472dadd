"""The passive kernel's tests on whole chunks decide as the per-step tests do.

``first_irregular`` must name the first step the tested kernel (``run_passive_steps``) would not
take, for every case of test_kernel.py's grid (signed zeros, lift-off, overflowing and non-finite
values); and the whole run, with chunks and tested stretches made small so that their edges fall
everywhere, must give the general path's floats, and its errors, bit for bit.
"""

from __future__ import annotations

import math
from array import array

import numpy as np
import pytest

from suspension_ros.core.closed_loop import DivergenceError, simulate
from suspension_ros.core.offline import compiled, kernel, speculative
from suspension_ros.core.offline.kernel import run_passive_steps
from suspension_ros.core.roads.basic import CosineBump
from suspension_ros.core.roads.sample import RoadSample

from .test_fast_loop import FAST, assert_same_record, load
from .test_kernel import LAWS, cases, loop_of


def test_the_chunk_tests_name_the_step_the_tested_kernel_stops_at() -> None:
    affine = loop_of('quarter_car_bump.yaml').plant.affine
    assert affine is not None
    constants = affine.constants
    stopped = 0
    for zs, vs, zu, vu, zr, vr, _ in cases(seed=3, random=500):
        rows = [[0.0] for _ in range(4)]
        reached = run_passive_steps(0, 1, zs, vs, zu, vu, [zr], [vr], *rows, constants, True)
        tested = reached[0]
        out = [array('d', [0.0]) for _ in range(4)]
        last = speculative.run_passive_untested(0, 1, zs, vs, zu, vu, [zr], [vr], *out, constants)
        views = tuple(np.frombuffer(r, dtype=float) for r in out)
        found = speculative.first_irregular(
            0,
            1,
            views,
            last,
            np.array([zr]),
            np.array([vr]),
            constants,
            True,  # type: ignore[arg-type]
        )
        assert found == tested, (zs, vs, zu, vu, zr, vr)
        if tested == 1:  # the same new state, bit for bit
            assert np.array(last).tobytes() == np.array(reached[1:5]).tobytes()
        stopped += tested == 0
    assert stopped > 100  # the grid reaches the exits


@pytest.mark.parametrize('law_name', sorted(LAWS))
def test_the_chunk_tests_of_a_law_name_the_step_the_tested_kernel_stops_at(law_name: str) -> None:
    name, overrides = LAWS[law_name]
    loop = loop_of(name, overrides)
    affine = loop.plant.affine
    assert affine is not None
    family, gains = kernel.law_family(loop.controller)  # type: ignore[misc]
    limits = loop.actuator.step_constants(0.001)  # type: ignore[attr-defined]
    constants = affine.constants
    stopped = 0
    for zs, vs, zu, vu, zr, vr, f in cases(seed=4, random=600)[::2]:
        rows = [[0.0] for _ in range(7)]
        reached = kernel.run_steps(
            0, 1, zs, vs, zu, vu, f, [zr], [vr], *rows, family, gains, limits, constants, True
        )
        out = [array('d', [0.0]) for _ in range(7)]
        *last, f_last = speculative.run_steps_untested(
            0, 1, zs, vs, zu, vu, f, [zr], [vr], *out, family, gains, limits, constants
        )
        views = [np.frombuffer(r, dtype=float) for r in out]
        found = speculative.first_irregular_steps(
            0,
            1,
            views,
            tuple(last),
            np.array([zr]),
            np.array([vr]),
            constants,
            True,  # type: ignore[arg-type]
        )
        assert found == reached[0], (law_name, zs, vs, zu, vu, zr, vr, f)
        if found == 1:  # the same new state, force and rows, bit for bit
            assert np.array([*last, f_last]).tobytes() == np.array(reached[1:]).tobytes()
            assert (
                np.array([r[0] for r in out]).tobytes() == np.array([r[0] for r in rows]).tobytes()
            )
        stopped += found == 0
    assert stopped > 100


@pytest.fixture
def small_chunks(monkeypatch: pytest.MonkeyPatch) -> None:
    """Python kernels, 7-step chunks and 3 tested steps after an irregular one."""
    monkeypatch.setenv(compiled.ENVIRONMENT_VARIABLE, '0')
    monkeypatch.setattr(speculative, 'CHUNK', 7)
    monkeypatch.setattr(speculative, 'TESTED_AFTER', 3)


@pytest.mark.parametrize(
    'overrides',
    [
        (),
        ('bump_height_m:=0.15', 'bump_length_m:=1.0', 'vehicle_speed_m_s:=20.0'),  # lift-off
        ('tire_lift_off:=false',),
    ],
)
def test_small_chunks_give_the_general_paths_floats(
    small_chunks: None, overrides: tuple[str, ...]
) -> None:
    scenario = load('quarter_car_bump.yaml', overrides)
    fast = simulate(scenario, 2.0)
    assert_same_record(fast, simulate(scenario, 2.0, fast=False))
    if overrides[:1] == ('bump_height_m:=0.15',):
        assert np.min(fast.tire_force_n) == 0.0


@pytest.mark.parametrize('case', sorted(FAST))
def test_small_chunks_give_the_general_paths_floats_for_every_fast_case(
    small_chunks: None, case: str
) -> None:
    name, overrides = FAST[case]
    scenario = load(name, overrides)
    assert_same_record(simulate(scenario, 1.5), simulate(scenario, 1.5, fast=False))


def test_small_chunks_meet_the_errors_at_their_steps(
    small_chunks: None, monkeypatch: pytest.MonkeyPatch
) -> None:
    unstable = load('quarter_car_bump.yaml', ('time_step_s:=0.1', 'tire_lift_off:=false'))
    original = CosineBump.sample

    def nan_at_1_2(self: CosineBump, time_s: float) -> RoadSample:
        return RoadSample(math.nan, 0.0) if time_s == 1.2 else original(self, time_s)

    for scenario, duration, patch in (
        (unstable, 200.0, False),
        (load('quarter_car_bump.yaml'), 2.0, True),
    ):
        if patch:
            monkeypatch.setattr(CosineBump, 'sample', nan_at_1_2)
        errors = []
        for fast in (True, False):
            with pytest.raises(DivergenceError) as info:
                simulate(scenario, duration, fast=fast)
            errors.append((str(info.value), info.value.step, info.value.variables))
        assert errors[0] == errors[1]


def test_the_chunk_lift_off_test_counts_the_actuator_force() -> None:
    # A tire force T_1 between the bound without the force's term and the bound with it: only the
    # n_F |F_a| term makes the step irregular. The state at rest on the road, the road below it
    # by e; the law an LQR whose one gain makes the demand 4000 N, the actuator passing it on.
    affine = loop_of('quarter_car_bump.yaml').plant.affine
    assert affine is not None
    constants = affine.constants
    n_e, n_fa, w, kt, margin = constants[24], constants[26], *constants[27:29], constants[30]
    fa = 4000.0
    e = (margin + 0.5 * n_fa * fa - w) / (kt + n_e)
    limits = (1e7, False, 0.0, 1e12)
    verdicts = []
    for demand in (0.0, fa):
        gains = (0.0, 0.0, demand / e, 0.0)  # demand = -(k3 (z_u - z_r)) = k3 e
        rows = [[0.0] for _ in range(7)]
        reached = kernel.run_steps(
            0, 1, 0.0, 0.0, 0.0, 0.0, 0.0, [e], [0.0], *rows, kernel.LQR, gains, limits,
            constants, True,
        )  # fmt: skip
        out = [array('d', [0.0]) for _ in range(7)]
        *last, _ = speculative.run_steps_untested(
            0, 1, 0.0, 0.0, 0.0, 0.0, 0.0, [e], [0.0], *out, kernel.LQR, gains, limits, constants
        )
        views = [np.frombuffer(r, dtype=float) for r in out]
        found = speculative.first_irregular_steps(
            0,
            1,
            views,
            tuple(last),
            np.array([e]),
            np.array([0.0]),
            constants,
            True,  # type: ignore[arg-type]
        )
        assert math.isclose(out[5][0], demand, rel_tol=1e-12, abs_tol=1e-12)
        verdicts.append((found, reached[0]))
    assert verdicts == [(1, 1), (0, 0)]
