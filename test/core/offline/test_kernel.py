"""The fast loop's kernels: a regular step gives the models' floats bit for bit, the rest exit.

Per step, from states and roads chosen to reach every branch (signed zeros, values near and past
lift-off, overflowing and non-finite inputs), a kernel's one step is compared with the models'
methods (the law's ``state_feedback``, ``IdealActuator.advance``, ``AffineRk4Step.advance``): when
the kernel takes the step, the new state, demand, force and saturated demand must have the same
bits (signed zeros told apart) and the plant must have taken its affine branch; when it exits, the
models must have done something a kernel leaves to them (raised, taken the stage-by-stage RK4, or
met a non-finite sum). The same cases run through the compiled kernels in test_compiled.py.
"""

from __future__ import annotations

import itertools
import math
import struct
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from suspension_ros.core.actuators.ideal import IdealActuator
from suspension_ros.core.actuators.params import ActuatorParams
from suspension_ros.core.closed_loop import ClosedLoop
from suspension_ros.core.controllers.base import StateFeedbackLaw
from suspension_ros.core.controllers.skyhook import SkyhookController
from suspension_ros.core.offline import kernel
from suspension_ros.core.offline.compiled import PYTHON, Kernels
from suspension_ros.core.plant.quarter_car import QuarterCar
from suspension_ros.core.scenario import load_scenario

CONFIG = Path(__file__).resolve().parents[3] / 'config'
DT = 0.001

#: (scenario file, overrides) of each law family a kernel writes out.
LAWS = {
    'passive': ('quarter_car_bump.yaml', ()),
    'skyhook': ('quarter_car_bump.yaml', ('controller:type:=skyhook',)),
    'groundhook': ('groundhook.yaml', ()),
    'hybrid': ('hybrid.yaml', ()),
    'clipped_skyhook': ('quarter_car_bump.yaml', ('controller:type:=skyhook_clipped',)),
    'on_off_skyhook': ('quarter_car_bump.yaml', ('controller:type:=skyhook_on_off',)),
    'lqr': ('lqr.yaml', ()),
}
FAMILY = {
    'passive': kernel.PASSIVE,
    'skyhook': kernel.SKYHOOK,
    'groundhook': kernel.GROUNDHOOK,
    'hybrid': kernel.HYBRID,
    'clipped_skyhook': kernel.CLIPPED_SKYHOOK,
    'on_off_skyhook': kernel.ON_OFF_SKYHOOK,
    'lqr': kernel.LQR,
}

#: State and road values that reach the branches: signed zeros, small and plain motion, a
#: compression that lifts the tire off (the wheel 5 cm above the road), huge and non-finite values.
STATE_VALUES = (0.0, -0.0, 5e-324, 1e-3, -2e-2, 0.05, -0.3, 1e300, -1e300)
ROAD_VALUES = (0.0, -0.0, 0.01, -0.05, 1e308, math.nan, math.inf)
#: Sums that overflow while every term is finite (the plant goes on): the new state's (z_s and z_u
#: at 1e308), and the inputs' as well (z_r + v_r).
OVERFLOWING_SUMS = (
    (1e308, 0.0, 1e308, 0.0, 1e308, 0.0, 0.0),
    (1e308, 1e308, 1e308, 1e308, 1e308, 1e308, 0.0),
)


def bits(values: Any) -> bytes:
    """The IEEE bits of floats (so -0.0 and 0.0 differ, and NaN equals itself)."""
    return struct.pack(f'{len(values)}d', *values)


def loop_of(name: str, overrides: tuple[str, ...] = ()) -> ClosedLoop:
    return ClosedLoop(load_scenario(CONFIG / name, list(overrides)))


def cases(seed: int, random: int) -> list[tuple[float, ...]]:
    """(z_s, v_s, z_u, v_u, z_r, v_r, F) per case: a grid of special values and random ones."""
    grid = [
        (zs, vs, zu, vu, zr, vr, f)
        for (zs, vs, zu, vu), (zr, vr), f in zip(
            itertools.product(STATE_VALUES, repeat=4),
            itertools.cycle(itertools.product(ROAD_VALUES, repeat=2)),
            itertools.cycle((0.0, -0.0, 300.0, -4999.0, 5000.0)),
        )
    ]
    rng = np.random.default_rng(seed)
    scale = np.array([0.05, 0.5, 0.05, 1.0, 0.05, 1.0, 2000.0])
    drawn = rng.normal(size=(random, 7)) * scale
    return grid + list(OVERFLOWING_SUMS) + [tuple(float(x) for x in row) for row in drawn]


def models_step(
    law: Callable[..., float] | None,
    actuator: IdealActuator | None,
    plant: QuarterCar,
    case: tuple[float, ...],
) -> tuple[str, tuple[float, ...]]:
    """One step through the models' methods: (path, values).

    ``path``: 'affine', 'stages' (the lift-off test failed), 'raised' (a model refused a value)
    or 'non-finite sum' (the inputs' sum or the new state's overflowed, the plant went on).
    ``values``: the new state, then (demand, force, saturated demand) where there is an actuator.
    ``law`` None and ``actuator`` None: the passive law from an idle actuator (F_a = 0.0).
    """
    zs, vs, zu, vu, zr, vr, f = case
    affine = plant.affine
    assert affine is not None
    before = affine.stage_steps
    try:
        if actuator is None:
            cmd = fa = target = 0.0
        else:
            actuator.set_force(f)
            cmd = 0.0 if law is None else law(zs, vs, zu, vu, zr)
            fa, target = actuator.advance(DT, cmd)
        new = affine.advance(zs, vs, zu, vu, fa, zr, vr)
    except (ArithmeticError, ValueError):
        return 'raised', ()
    path = 'stages' if affine.stage_steps > before else 'affine'
    if not (math.isfinite(zr + vr + fa) and math.isfinite(sum(new))):
        path = 'non-finite sum'  # of the inputs (finite, overflowing) or of the new state
    return path, tuple(new) + (() if actuator is None else (cmd, fa, target))


def kernel_step(
    kernels: Kernels,
    family: int | None,
    gains: kernel.Gains,
    limits: tuple[float, bool, float, float],
    plant: QuarterCar,
    case: tuple[float, ...],
) -> tuple[bool, tuple[float, ...]]:
    """One step of a kernel: (whether it took it, its values in :func:`models_step`'s order)."""
    zs, vs, zu, vu, zr, vr, f = case
    affine = plant.affine
    assert affine is not None
    rows = [np.zeros(1) for _ in range(7)]
    road = np.array([zr]), np.array([vr])
    if not kernels.compiled:
        rows = [[0.0] for _ in range(7)]  # type: ignore[misc]
        road = [zr], [vr]  # type: ignore[assignment]
    if family is None:
        reached = kernels.run_passive_steps(
            0, 1, zs, vs, zu, vu, *road, *rows[:4], affine.constants, affine.lift_off
        )
        return reached[0] == 1, reached[1:5]
    reached = kernels.run_steps(
        0, 1, zs, vs, zu, vu, f, *road, *rows, family, gains, limits,
        affine.constants, affine.lift_off,
    )  # fmt: skip
    taken = reached[0] == 1
    return taken, reached[1:5] + ((rows[4][0], rows[5][0], rows[6][0]) if taken else ())


def check_kernel_against_models(kernels: Kernels, law_name: str, random: int) -> int:
    """Every case of :func:`cases` through both; the number of steps the kernel took."""
    name, overrides = LAWS[law_name]
    loop = loop_of(name, overrides)
    family, gains = kernel.law_family(loop.controller)  # type: ignore[misc]
    assert family == FAMILY[law_name]
    actuator = loop.actuator
    assert isinstance(actuator, IdealActuator)
    limits = actuator.step_constants(DT)
    taken_steps = 0
    for case in cases(seed=len(law_name), random=random):
        # The general kernel for this law, and for the passive law the folded one as well.
        variants: list[tuple[int | None, Callable[..., float] | None, IdealActuator | None]] = [
            (family, loop.controller.state_feedback, actuator)  # type: ignore[attr-defined]
        ]
        if family == kernel.PASSIVE:
            variants.append((None, None, None))
        for fam, law, act in variants:
            if fam is None and not (case[6] == 0.0 and math.copysign(1.0, case[6]) > 0.0):
                continue  # the folded kernel runs from an idle actuator only
            path, expected = models_step(law, act, loop.plant, case)
            taken, got = kernel_step(kernels, fam, gains, limits, loop.plant, case)
            assert taken == (path == 'affine'), (law_name, fam, case, path)
            if taken:
                assert bits(got) == bits(expected), (law_name, fam, case, got, expected)
                taken_steps += 1
    return taken_steps


@pytest.mark.parametrize('law_name', sorted(LAWS))
def test_a_kernel_step_is_the_models_step_or_an_exit(law_name: str) -> None:
    taken = check_kernel_against_models(PYTHON, law_name, random=300)
    assert taken > 300  # most steps regular: the comparison was not vacuous


def test_the_cases_reach_every_path_of_the_plants_step() -> None:
    loop = loop_of('quarter_car_bump.yaml')
    paths = {models_step(None, None, loop.plant, c)[0] for c in cases(0, 50)}
    assert paths == {'affine', 'stages', 'raised', 'non-finite sum'}


def test_the_passive_fold_at_signed_zeros() -> None:
    # At rest with every value -0.0: the products a5 * 0.0 are signed zeros, and the state's own
    # -0.0 meets them. The folded kernel must give the bits the plant's step gives.
    loop = loop_of('quarter_car_bump.yaml')
    case = (-0.0, -0.0, -0.0, -0.0, -0.0, -0.0, 0.0)
    path, expected = models_step(None, None, loop.plant, case)
    taken, got = kernel_step(PYTHON, None, (0.0,) * 4, (0.0, False, 0.0, 0.0), loop.plant, case)
    assert path == 'affine' and taken and bits(got) == bits(expected)


def test_law_family_names_the_laws_written_out_and_nothing_else() -> None:
    for law_name, (name, overrides) in LAWS.items():
        found = kernel.law_family(loop_of(name, overrides).controller)
        assert found is not None and found[0] == FAMILY[law_name]
    sky = SkyhookController(1500.0)
    assert kernel.law_family(sky) == (kernel.SKYHOOK, (1500.0, 0.0, 0.0, 0.0))
    sky.state_feedback = lambda *a: 0.0  # type: ignore[method-assign]
    assert kernel.law_family(sky) is None  # replaced on the instance

    class Stiffer(SkyhookController):
        def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
            return -2.0 * self.gain_n_s_per_m * vs

    assert kernel.law_family(Stiffer(1500.0)) is None

    class Other(StateFeedbackLaw):
        def state_feedback(self, zs: float, vs: float, zu: float, vu: float, zr: float) -> float:
            return 1.0

    assert kernel.law_family(Other()) is None


def test_law_family_refuses_a_class_whose_method_was_replaced(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(SkyhookController, 'state_feedback', lambda self, *a: 0.0)
    assert kernel.law_family(SkyhookController(1500.0)) is None


def test_step_constants_are_the_advance_floats() -> None:
    for tau in (0.0, 0.005):
        act = IdealActuator(
            ActuatorParams(time_constant_s=tau, max_force_n=900.0, max_force_rate_n_per_s=2e5)
        )
        f_max, lag, decay, move = act.step_constants(DT)
        assert (f_max, lag, move) == (900.0, tau > 0.0, 2e5 * DT)
        assert decay == (math.exp(-DT / tau) if tau > 0.0 else 0.0)
        act.set_force(100.0)
        assert act.force_n == 100.0
        assert act.step_constants(DT) == (f_max, lag, decay, move)  # unchanged by advance
