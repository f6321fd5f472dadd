"""A variant that diverges or fails: named by its index, the others' records kept."""

from __future__ import annotations

from typing import Callable

import numpy as np
import pytest

from suspension_ros.core.batch import (
    VariantDivergenceError,
    simulate_batch,
    simulate_batch_outcomes,
)
from suspension_ros.core.batch.loop import run_group
from suspension_ros.core.batch.variants import Planner, Variant
from suspension_ros.core.closed_loop import DivergenceError, simulate
from suspension_ros.core.elements.springs import GasSpringError
from suspension_ros.core.errors import ParameterError
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import Scenario

#: Every test with the numpy forms only and with the compiled block kernel (conftest).
pytestmark = pytest.mark.usefixtures('batch_kernels')
Load = Callable[..., Scenario]
BUMP = 'quarter_car_bump.yaml'
#: A stiff tire at 4 ms: the wheel hop (178 Hz) is beyond RK4's limit, the run blows up at 2.1 s.
UNSTABLE = (
    'time_step_s:=0.004',
    'quarter_car_plant:tire_stiffness_n_per_m:=1.0e8',
    'quarter_car_plant:tire_lift_off:=false',
)
#: A gas spring of 12 mm travel over a 30 cm bump: compressed to zero volume.
BOTTOMING = (
    'quarter_car_plant:spring_type:=gas',
    'quarter_car_plant:gas_spring_volume_m3:=3.0e-5',
    'quarter_car_plant:damping_n_s_per_m:=100.0',
    'road_generator:bump_height_m:=0.3',
    'road_generator:bump_length_m:=1.0',
    'road_generator:vehicle_speed_m_s:=10.0',
    'road_generator:start_time_s:=0.2',
)


def test_a_diverging_variant_is_named_with_simulates_step(scenario: Load) -> None:
    variants = [
        scenario(BUMP, 'time_step_s:=0.004'),
        scenario(BUMP, *UNSTABLE),
        scenario(BUMP, 'time_step_s:=0.004', 'controller:type:=skyhook'),
    ]
    with pytest.raises(DivergenceError) as alone:
        simulate(variants[1])
    with pytest.raises(VariantDivergenceError) as batch:
        simulate_batch(variants)
    e = batch.value
    assert (e.variant, e.source) == (1, variants[1].source)
    assert (e.step, e.time_s, e.variables) == (
        alone.value.step,
        alone.value.time_s,
        alone.value.variables,
    )
    assert str(e) == f'variant 1 of 3 in the batch: {alone.value}'
    assert variants[1].source in str(e) and 'time_step_s' in str(e)


def test_the_other_records_are_kept(
    scenario: Load, same_run: Callable[[RunRecord, RunRecord], None]
) -> None:
    variants = [scenario(BUMP, *UNSTABLE), scenario(BUMP, 'time_step_s:=0.004')]
    outcomes = simulate_batch_outcomes(variants)
    assert isinstance(outcomes[0], VariantDivergenceError) and outcomes[0].variant == 0
    assert isinstance(outcomes[1], RunRecord)
    same_run(outcomes[1], simulate(variants[1]))


def test_the_first_failing_variant_in_order_is_raised(scenario: Load) -> None:
    """As a loop of simulate calls would: the lowest index, whichever diverges first in time."""
    variants = [
        scenario(BUMP, 'time_step_s:=0.004'),
        scenario(BUMP, *UNSTABLE, 'road_generator:start_time_s:=3.0'),
        scenario(BUMP, *UNSTABLE),
    ]
    outcomes = simulate_batch_outcomes(variants)
    assert outcomes[1].step > outcomes[2].step  # type: ignore[union-attr]
    with pytest.raises(VariantDivergenceError) as raised:
        simulate_batch(variants)
    assert raised.value.variant == 1


def test_the_vectorised_loop_flags_the_variant_it_cannot_finish(scenario: Load) -> None:
    planner = Planner()
    planned = [
        planner.plan(0, scenario(BUMP, *UNSTABLE), None),
        planner.plan(1, scenario(BUMP, 'time_step_s:=0.004'), None),
    ]
    assert all(isinstance(p, Variant) for p in planned)
    result = run_group(planned)  # type: ignore[arg-type]
    assert result.flagged.tolist() == [True, False]
    assert result.records[0] is None and result.records[1] is not None
    assert np.all(np.isfinite(result.records[1].sprung_position_m))


def test_a_gas_spring_at_zero_volume_raises_simulates_error(scenario: Load) -> None:
    variants = [scenario(BUMP, *BOTTOMING), scenario(BUMP, *BOTTOMING[:2])]
    outcomes = simulate_batch_outcomes(variants, 1.0)
    assert isinstance(outcomes[0], GasSpringError)
    assert outcomes[0].__notes__ == [f'variant 0 of 2 in the batch ({variants[0].source})']
    assert isinstance(outcomes[1], RunRecord)
    with pytest.raises(GasSpringError, match='zero volume'):
        simulate_batch(variants, 1.0)


def test_an_error_before_the_run_is_simulates_too(scenario: Load) -> None:
    with pytest.raises(ParameterError, match='duration_s') as raised:
        simulate_batch([scenario(BUMP)], 0.0)
    assert raised.value.__notes__ == [f'variant 0 of 1 in the batch ({scenario(BUMP).source})']
