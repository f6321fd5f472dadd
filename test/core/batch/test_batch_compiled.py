"""Which groups the compiled block kernel does, when ``auto`` takes it, and its runs' records."""

from __future__ import annotations

from typing import Callable

import numpy as np
import pytest

from suspension_ros.core.batch import compiled
from suspension_ros.core.batch.loop import GroupResult, run_group
from suspension_ros.core.batch.variants import Planner, Variant
from suspension_ros.core.offline.compiled import kernel_choice
from suspension_ros.core.scenario import Scenario

Load = Callable[..., Scenario]
BUMP = 'quarter_car_bump.yaml'
SHARP = (
    'road_generator:bump_height_m:=0.15',
    'road_generator:bump_length_m:=1.0',
    'road_generator:vehicle_speed_m_s:=15.0',
    'road_generator:start_time_s:=0.2',
)


@pytest.fixture(autouse=True)
def _numba() -> None:
    if compiled._compile() is None:
        pytest.fail('numba (requirements.txt) missing or cannot compile the block kernel')


def planned(scenarios: list[Scenario], duration_s: float) -> list[Variant]:
    planner = Planner()
    variants = [planner.plan(i, s, duration_s) for i, s in enumerate(scenarios)]
    assert all(isinstance(v, Variant) for v in variants)
    assert len({v.group for v in variants}) == 1  # type: ignore[union-attr]
    return variants  # type: ignore[return-value]


def both_paths(variants: list[Variant]) -> tuple[GroupResult, GroupResult]:
    """run_group with the numpy forms only, then with the kernel wherever it can."""
    with kernel_choice('0'):
        numpy_result = run_group(variants)
    with kernel_choice('1'):
        kernel_result = run_group(variants)
    return numpy_result, kernel_result


@pytest.mark.parametrize(
    'laws',
    [
        ('passive', 'skyhook', 'groundhook', 'hybrid', 'lqr', 'pressure_control'),
        ('skyhook_clipped',),
        ('skyhook_on_off',),
    ],
    ids=['linear', 'clipped', 'on_off'],
)
def test_the_kernel_does_state_feedback_groups_as_the_numpy_forms(
    scenario: Load, same_run: Callable[..., None], laws: tuple[str, ...]
) -> None:
    scenarios = [
        scenario(
            BUMP, *SHARP, f'controller:type:={law}', f'quarter_car_plant:damping_n_s_per_m:={c}'
        )
        for law in laws
        for c in (500.0, 2500.0)
    ] + [scenario(BUMP, *SHARP, f'controller:type:={laws[0]}', 'tire_lift_off:=false')]
    numpy_result, kernel_result = both_paths(planned(scenarios, 1.0))
    assert kernel_result.compiled and not numpy_result.compiled
    # The tire left the road: those steps went through the numpy stage path on both.
    assert kernel_result.clamped_steps == numpy_result.clamped_steps > 10
    assert not kernel_result.flagged.any()
    for got, want in zip(kernel_result.records, numpy_result.records):
        assert got is not None and want is not None
        same_run(got, want, rtol=1e-12)
    assert np.count_nonzero(kernel_result.records[0].tire_force_n == 0.0) > 10


@pytest.mark.parametrize(
    'overrides',
    [
        ('semi_active_skyhook.yaml',),
        ('pid_seed003_like.yaml',),
        ('nonlinear_elements.yaml',),
        (BUMP, 'controller:type:=mass_flow_sinusoidal'),
    ],
    ids=lambda o: o[-1],
)
def test_other_groups_keep_the_numpy_forms(scenario: Load, overrides: tuple[str, ...]) -> None:
    with kernel_choice('1'):
        result = run_group(planned([scenario(*overrides)], 0.05))
    assert not result.compiled


def test_auto_takes_the_kernel_for_large_groups_or_once_loaded(
    scenario: Load, monkeypatch: pytest.MonkeyPatch
) -> None:
    variants = planned([scenario(BUMP), scenario(BUMP, 'controller:type:=skyhook')], 0.2)
    saving = compiled.expected_saving_s(len(variants), variants[0].n_steps)
    assert 0.0 < saving < compiled.expected_saving_s(len(variants) + 1, variants[0].n_steps)
    compiled._compile.cache_clear()
    try:
        with kernel_choice('auto'):
            monkeypatch.setattr(compiled, 'LOAD_S', saving * 1.01)
            assert not run_group(variants).compiled
            assert compiled._compile.cache_info().currsize == 0  # not loaded for a small one
            monkeypatch.setattr(compiled, 'LOAD_S', saving)
            assert run_group(variants).compiled
            monkeypatch.setattr(compiled, 'LOAD_S', saving * 1.01)
            assert run_group(variants).compiled  # loaded: small groups take it too
        with kernel_choice('0'):
            assert not run_group(variants).compiled
    finally:
        compiled._compile()
    assert 'numba' in compiled.describe()
