"""The block kernel's step against the numpy forms' step, as source and compiled by numba."""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np
import pytest

from suspension_ros.core.actuators.params import ActuatorParams
from suspension_ros.core.batch import block_kernel, compiled
from suspension_ros.core.batch import frame as fr
from suspension_ros.core.batch.actuators import BatchIdealActuator
from suspension_ros.core.batch.controllers import (
    BatchClippedSkyhook,
    BatchController,
    BatchLinearLaw,
    BatchOnOffSkyhook,
)
from suspension_ros.core.batch.frame import frames_of
from suspension_ros.core.batch.plant import BatchQuarterCar
from suspension_ros.core.controllers.factory import make_controller
from suspension_ros.core.controllers.params import ControllerParams
from suspension_ros.core.plant.params import QuarterCarParams

H = 0.001
N = 24
RNG = np.random.default_rng(5)


@pytest.fixture(params=['source', 'compiled'])
def run_block(request: pytest.FixtureRequest) -> Callable[..., int]:
    """The kernel as Python source, then as numba compiles it (where numba is)."""
    if request.param == 'source':
        return block_kernel.run_block
    kernel = compiled._compile()
    if kernel is None:
        pytest.fail('numba (requirements.txt) missing or cannot compile the block kernel')
    return kernel


def plants(lift_off: bool) -> list[QuarterCarParams]:
    return [
        replace(
            QuarterCarParams(),
            sprung_mass_kg=float(RNG.uniform(200.0, 500.0)),
            damping_n_s_per_m=float(RNG.uniform(300.0, 4000.0)),
            tire_damping_n_s_per_m=float(RNG.uniform(0.0, 300.0)),
            tire_lift_off=lift_off,
        )
        for _ in range(N)
    ]


def laws(kind: str) -> BatchController:
    if kind == 'linear':
        types = ['passive', 'skyhook', 'groundhook', 'hybrid', 'lqr', 'pressure_control']
        params = [ControllerParams(type=types[i % len(types)]) for i in range(N)]
        return BatchLinearLaw(params, [make_controller(p) for p in params])
    params = [
        ControllerParams(type=kind, skyhook_gain_n_s_per_m=float(g))
        for g in RNG.uniform(500.0, 3000.0, N)
    ]
    return BatchClippedSkyhook(params) if kind == 'skyhook_clipped' else BatchOnOffSkyhook(params)


def actuators() -> BatchIdealActuator:
    """N ideal actuators, fresh (force 0), the same parameters at every call."""
    rng = np.random.default_rng(9)
    params = [
        replace(
            ActuatorParams(type='ideal'),
            max_force_n=float(rng.uniform(200.0, 2000.0)),
            time_constant_s=float(rng.choice([0.0, 0.005, 0.02])),
            max_force_rate_n_per_s=float(rng.uniform(1e5, 1e6)),
        )
        for _ in range(N)
    ]
    return BatchIdealActuator(params, H)


def random_frames(steps: int, airborne: bool = False) -> np.ndarray:
    """A buffer of ``steps + 1`` frames: state of frame 0 and every road row random.

    Small enough that the tire stays on the road, unless ``airborne``: wheel thrown up.
    """
    buffer = np.zeros((steps + 1, fr.ROWS, N))
    buffer[:, fr.ONE] = 1.0
    buffer[0, fr.ZS : fr.VU + 1] = RNG.normal(0.0, 1.0, (4, N)) * [[0.01], [0.1], [0.002], [0.1]]
    buffer[:, fr.ZR] = RNG.normal(0.0, 0.002, (steps + 1, N))
    buffer[:, fr.VR] = RNG.normal(0.0, 0.05, (steps + 1, N))
    if airborne:
        buffer[0, fr.ZU], buffer[0, fr.VU] = 0.03, 1.5
        buffer[0, fr.ZR], buffer[0, fr.VR] = -0.01, -0.8
    return buffer


def numpy_steps(
    buffer: np.ndarray,
    steps: int,
    law: BatchController,
    actuator: BatchIdealActuator,
    plant: BatchQuarterCar,
) -> None:
    frames = frames_of(buffer)
    for j in range(steps):
        law.command(j * H, frames[j])
        actuator.step(frames[j])
        plant.step(frames[j], frames[j + 1])


def kernel_steps(
    run_block: Callable[..., int],
    buffer: np.ndarray,
    steps: int,
    law: BatchController,
    actuator: BatchIdealActuator,
    plant: BatchQuarterCar,
) -> int:
    form = compiled.kernel_law(law)
    affine = plant.affine_form
    assert form is not None and affine is not None
    coefficients, floor, mass, check = affine
    return run_block(
        buffer, 0, steps, actuator.force, *form, actuator.step_constants, coefficients, floor,
        mass, check,
    )  # fmt: skip


@pytest.mark.parametrize('kind', ['linear', 'skyhook_clipped', 'skyhook_on_off'])
@pytest.mark.parametrize('lift_off', [True, False])
def test_the_kernels_steps_are_the_numpy_forms(
    run_block: Callable[..., int], kind: str, lift_off: bool
) -> None:
    """Law, actuator bit for bit; the affine rows to round-off (the einsum's sum)."""
    steps = 20
    params = plants(lift_off)
    want = random_frames(steps)
    got = want.copy()
    law = laws(kind)
    numpy_steps(want, steps, law, actuators(), BatchQuarterCar(params, H))
    reached = kernel_steps(run_block, got, steps, law, actuators(), BatchQuarterCar(params, H))
    assert reached == steps
    assert np.ptp(want[:steps, fr.COMMAND]) > 1.0 and np.ptp(want[:, fr.ZS]) > 1e-4
    rows = [fr.COMMAND, fr.DEMAND, fr.FA, fr.ZS, fr.VS, fr.ZU, fr.VU, fr.F_SUSP, fr.F_TIRE]
    scale = np.max(np.abs(want[:, rows]), axis=(0, 2), keepdims=True)
    worst = np.max(np.abs(got[:, rows] - want[:, rows]) / scale, axis=(0, 2))
    assert np.all(worst <= 1e-12), dict(zip(rows, worst))
    # The first step's law and actuator read the same inputs: the same bits.
    assert np.array_equal(got[0, fr.COMMAND : fr.DEMAND + 1], want[0, fr.COMMAND : fr.DEMAND + 1])
    assert np.array_equal(got[0, fr.FA], want[0, fr.FA])


def test_the_kernel_stops_at_a_step_that_needs_the_stage_path(
    run_block: Callable[..., int],
) -> None:
    """A wheel thrown off the road: with lift-off the kernel returns; without, it goes on."""
    buffer = random_frames(5, airborne=True)
    law = laws('linear')
    plant = BatchQuarterCar(plants(True), H)
    assert kernel_steps(run_block, buffer, 5, law, actuators(), plant) == 0
    # The numpy plant takes the stage path at that step: it is the step it clamps.
    numpy_steps(buffer, 1, law, actuators(), plant)
    assert plant.clamped_steps == 1
    grounded = BatchQuarterCar(plants(False), H)
    assert (
        kernel_steps(run_block, random_frames(5, airborne=True), 5, law, actuators(), grounded)
        == 5
    )


def test_nan_goes_on_as_in_the_numpy_forms(run_block: Callable[..., int]) -> None:
    """A NaN state in one variant: NaN on, the others as the numpy forms, no early return."""
    steps = 10
    params = plants(True)
    want = random_frames(steps)
    want[0, fr.VS, 3] = np.nan
    got = want.copy()
    law = laws('skyhook_clipped')
    numpy_steps(want, steps, law, actuators(), BatchQuarterCar(params, H))
    reached = kernel_steps(run_block, got, steps, law, actuators(), BatchQuarterCar(params, H))
    assert reached == steps
    assert np.all(np.isnan(got[1:, fr.ZS : fr.VU + 1, 3]))
    ok = np.arange(N) != 3
    np.testing.assert_allclose(
        got[:, fr.ZS : fr.VU + 1][..., ok],
        want[:, fr.ZS : fr.VU + 1][..., ok],
        rtol=1e-12,
        atol=1e-15,
    )
