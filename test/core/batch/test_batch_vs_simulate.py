"""Every vectorised model in the loop: the batch's records equal simulate's, variant by variant.

Each test runs a few variants together and compares every channel of every record with the
one-by-one run (tolerance: round-off, ``conftest.RTOL``). The variants differ in the values a
sweep would vary, and each test also asserts that the feature it covers was exercised (a
saturated actuator, a tire off the road, a bump stop touched), so that the equality of two idle
runs cannot pass for it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
import pytest

from suspension_ros.core.batch.variants import Planner, Single, Variant
from suspension_ros.core.scenario import Scenario

#: Every test with the numpy forms only and with the compiled block kernel (conftest).
pytestmark = pytest.mark.usefixtures('batch_kernels')
Load = Callable[..., Scenario]
Check = Callable[..., list]

BUMP = 'quarter_car_bump.yaml'
CSV = Path(__file__).resolve().parents[3] / 'config' / 'roads' / 'example_profile.csv'


def groups_of(scenarios: list[Scenario]) -> list[tuple]:
    """The group of each scenario (None: one by one), as the batch plans them."""
    planner = Planner()
    planned = [planner.plan(i, s, None) for i, s in enumerate(scenarios)]
    return [p.group if isinstance(p, Variant) else None for p in planned]


def test_linear_quarter_car_variants(check_batch: Check, scenario: Load) -> None:
    variants = [
        scenario(BUMP, f'quarter_car_plant:damping_n_s_per_m:={c}', f'controller:type:={law}')
        for c in (600.0, 1200.0, 3000.0)
        for law in ('passive', 'skyhook')
    ] + [
        scenario(
            BUMP,
            'quarter_car_plant:sprung_mass_kg:=350.0',
            'quarter_car_plant:tire_damping_n_s_per_m:=150.0',
            'quarter_car_plant:initial_sprung_displacement_m:=0.02',
            'quarter_car_plant:initial_unsprung_displacement_m:=-0.01',
            'quarter_car_plant:tire_lift_off:=false',
            'controller:type:=skyhook',
        )
    ]
    assert len(set(groups_of(variants))) == 1
    records = check_batch(variants)
    assert np.ptp(records[0].sprung_position_m) > 0.01
    assert np.any(records[1].command_n != 0.0)
    assert records[-1].sprung_position_m[0] == 0.02


def test_tire_lift_off_takes_the_stage_path(check_batch: Check, scenario: Load) -> None:
    """A sharp bump throws the wheel off the road: the clamp, and variants with no lift-off."""
    sharp = (
        'road_generator:bump_height_m:=0.15',
        'road_generator:bump_length_m:=1.0',
        'road_generator:vehicle_speed_m_s:=15.0',
        'road_generator:start_time_s:=0.2',
    )
    variants = [
        scenario(BUMP, *sharp, f'quarter_car_plant:damping_n_s_per_m:={c}')
        for c in (400.0, 1200.0, 4000.0)
    ] + [scenario(BUMP, *sharp, 'quarter_car_plant:tire_lift_off:=false')]
    records = check_batch(variants, 1.0)
    airborne = [int(np.count_nonzero(r.tire_force_n == 0.0)) for r in records]
    assert all(a > 10 for a in airborne[:3]), airborne
    assert airborne[3] == 0 and records[3].tire_force_n.min() < 0.0


@pytest.mark.parametrize(
    'overrides',
    [
        ('road_generator:profile:=flat', 'quarter_car_plant:initial_sprung_displacement_m:=0.03'),
        ('road_generator:profile:=step', 'road_generator:step_rise_time_s:=0.05'),
        ('road_generator:profile:=step', 'road_generator:step_rise_time_s:=0.0'),
        ('road_generator:profile:=sine', 'road_generator:sine_frequency_hz:=2.0'),
        (
            'road_generator:profile:=sine',
            'road_generator:sine_ramp_cycles:=2.0',
            'road_generator:sine_frequency_hz:=9.0',
        ),
        ('road_generator:profile:=swept_sine', 'road_generator:sweep_duration_s:=1.0'),
        (
            'road_generator:profile:=swept_sine',
            'road_generator:sweep_type:=exponential',
            'road_generator:sweep_duration_s:=1.0',
        ),
        ('road_generator:profile:=iso8608', 'road_generator:iso_length_m:=200.0'),
        ('road_generator:profile:=speed_hump', 'road_generator:hump_shape:=circular'),
        ('road_generator:profile:=pothole', 'road_generator:pothole_edge_shape:=sinusoidal'),
        ('road_generator:profile:=csv', f'road_generator:csv_path:={CSV}'),
        ('road_generator:noise_rms_m:=0.002', 'road_generator:noise_seed:=5'),
        ('road_generator:axle:=rear',),
        (
            'road_generator:speed_source:=profile',
            'road_generator:speed_profile_times_s:=[0.0, 1.0]',
            'road_generator:speed_profile_m_s:=[4.0, 12.0]',
        ),
    ],
    ids=lambda o: ' '.join(x.split(':')[1] + '=' + x.split(':=')[1][:12] for x in o),
)
def test_every_road(check_batch: Check, scenario: Load, overrides: tuple[str, ...]) -> None:
    variants = [
        scenario(BUMP, 'road_generator:start_time_s:=0.2', *overrides, f'controller:type:={law}')
        for law in ('passive', 'skyhook')
    ]
    records = check_batch(variants)
    assert np.ptp(records[0].sprung_position_m) > 1e-4


def test_different_roads_in_one_group(check_batch: Check, scenario: Load) -> None:
    """Each variant reads its own road (the group samples each distinct road once)."""
    variants = [
        scenario(BUMP, 'road_generator:start_time_s:=0.2', f'road_generator:bump_height_m:={h}')
        for h in (0.02, 0.05, 0.08)
    ] + [scenario(BUMP, 'road_generator:profile:=sine', 'road_generator:start_time_s:=0.2')]
    assert len(set(groups_of(variants))) == 1
    records = check_batch(variants)
    assert [r.road_height_m.max() for r in records[:3]] == pytest.approx([0.02, 0.05, 0.08], 1e-3)


def test_linear_laws_mixed_in_one_group(check_batch: Check, scenario: Load) -> None:
    laws = [
        ('controller:type:=passive',),
        ('controller:type:=skyhook', 'controller:skyhook_gain_n_s_per_m:=2000.0'),
        ('controller:type:=groundhook',),
        ('controller:type:=hybrid', 'controller:hybrid_alpha:=0.3'),
        ('controller:type:=lqr',),
        ('controller:type:=lqr', 'controller:lqr_force_weight:=1.0e-6'),
        ('controller:type:=pressure_control',),
        ('controller:type:=mass_flow_velocity', 'controller:mass_flow_gain_kg_per_m:=-100.0'),
        (
            'controller:type:=mass_flow_velocity',
            'controller:mass_flow_base:=road',
            'controller:mass_flow_gain_kg_per_m:=-50.0',
        ),
    ]
    variants = [scenario(BUMP, 'road_generator:start_time_s:=0.2', *law) for law in laws]
    assert len(set(groups_of(variants))) == 1
    records = check_batch(variants)
    assert all(np.ptp(r.command_n) > 1.0 for r in records[1:])
    # The two LQR designs differ: the gains come from each variant's own Riccati solution.
    assert not np.allclose(records[4].command_n, records[5].command_n)


@pytest.mark.parametrize('law', ['skyhook_clipped', 'skyhook_on_off'])
def test_semi_active_laws_on_the_semi_active_damper(
    check_batch: Check, scenario: Load, law: str
) -> None:
    base = (
        'semi_active_skyhook.yaml',
        'road_generator:start_time_s:=0.2',
        f'controller:type:={law}',
    )
    variants = [
        scenario(*base),
        scenario(*base, 'controller:skyhook_gain_n_s_per_m:=1500.0'),
        scenario(*base, 'actuator:damping_time_constant_s:=0.0'),
        scenario(*base, 'controller:on_off_high_damping_n_s_per_m:=2500.0'),
        # The command read as the coefficient itself, in the same group as the force mode.
        scenario(*base, 'actuator:command_mode:=damping_coefficient'),
    ]
    assert len(set(groups_of(variants))) == 1
    records = check_batch(variants)
    for r in records:
        # A damper: the force never pushes along the relative velocity.
        v_rel = r.sprung_velocity_m_s - r.unsprung_velocity_m_s
        assert np.all(r.actuator_force_n * v_rel <= 1e-12)
        assert np.ptp(r.actuator_force_n) > 10.0


def test_pid_every_feedback_saturating(check_batch: Check, scenario: Load) -> None:
    base = ('pid_seed003_like.yaml', 'road_generator:start_time_s:=0.2')
    variants = [
        scenario(*base),
        scenario(*base, 'controller:pid_feedback:=body_displacement'),
        scenario(
            *base, 'controller:pid_feedback:=deflection', 'controller:pid_kp_n_per_m:=40000.0'
        ),
        scenario(
            *base,
            'controller:pid_output_limit_n:=800.0',
            'controller:pid_ki_n_per_m_s:=200000.0',
            'controller:pid_derivative_filter_time_constant_s:=0.01',
        ),
    ]
    records = check_batch(variants)
    assert np.max(np.abs(records[3].command_n)) == 800.0
    assert np.count_nonzero(np.abs(records[3].command_n) == 800.0) > 50


def test_mass_flow_sine_law(check_batch: Check, scenario: Load) -> None:
    variants = [
        scenario(
            BUMP,
            'controller:type:=mass_flow_sinusoidal',
            f'controller:mass_flow_amplitude_kg_s:={a}',
            'controller:mass_flow_start_time_s:=0.3',
        )
        for a in (40.0, 100.0)
    ]
    records = check_batch(variants)
    assert records[0].command_n[0] == 0.0 and np.max(records[1].command_n) > 99.0


def test_ideal_actuator_lag_saturation_rate_limit(check_batch: Check, scenario: Load) -> None:
    base = (BUMP, 'road_generator:start_time_s:=0.2', 'controller:type:=skyhook')
    variants = [
        scenario(*base, 'actuator:time_constant_s:=0.0'),
        scenario(*base, 'actuator:max_force_n:=400.0'),
        scenario(
            *base, 'actuator:max_force_rate_n_per_s:=5000.0', 'actuator:time_constant_s:=0.0'
        ),
        scenario(*base, 'actuator:time_constant_s:=0.05'),
    ]
    records = check_batch(variants)
    assert np.max(np.abs(records[1].actuator_force_n)) == pytest.approx(400.0)
    steps = np.abs(np.diff(records[2].actuator_force_n))
    assert np.max(steps) == pytest.approx(5000.0 * 0.001)
    # No lag: the force is the demand (f + (u - f), to round-off).
    np.testing.assert_allclose(
        records[0].actuator_force_n, records[0].actuator_demand_n, 1e-12, 1e-9
    )


@pytest.mark.parametrize(
    'overrides',
    [
        ('quarter_car_plant:spring_type:=tabulated',),
        (
            'quarter_car_plant:spring_type:=tabulated',
            'quarter_car_plant:spring_table_deflection_m:=[-0.1, -0.02, 0.0, 0.03, 0.1]',
            'quarter_car_plant:spring_table_force_n:=[-2500.0, -300.0, 0.0, 500.0, 2200.0]',
        ),
        ('quarter_car_plant:spring_type:=gas', 'quarter_car_plant:gas_spring_volume_m3:=0.002'),
        ('quarter_car_plant:damper_type:=bilinear',),
        ('quarter_car_plant:damper_type:=tabulated',),
        (
            'quarter_car_plant:bump_stop:=true',
            'quarter_car_plant:bump_stop_compression_clearance_m:=0.02',
            'quarter_car_plant:bump_stop_rebound_clearance_m:=0.02',
            'quarter_car_plant:bump_stop_damping_n_s_per_m:=800.0',
        ),
        ('quarter_car_plant:friction_n:=40.0',),
    ],
    ids=[
        'tabulated spring',
        'tabulated spring 5 points',
        'gas',
        'bilinear',
        'tabulated damper',
        'bump stops',
        'friction',
    ],
)
def test_each_nonlinear_element(check_batch: Check, scenario: Load, overrides: tuple) -> None:
    variants = [
        scenario(
            BUMP,
            'road_generator:start_time_s:=0.2',
            *overrides,
            f'controller:type:={law}',
            f'quarter_car_plant:damper_rebound_n_s_per_m:={c}',
            f'quarter_car_plant:damping_n_s_per_m:={c}',
        )
        for law, c in (('passive', 1500.0), ('skyhook', 900.0))
    ]
    assert groups_of(variants)[0][2][0] == 'elements'
    records = check_batch(variants)
    if 'quarter_car_plant:bump_stop:=true' in overrides:
        travel = records[0].deflection_m
        assert travel.min() < -0.02 or travel.max() > 0.02


def test_every_element_at_once_with_per_variant_tables(check_batch: Check, scenario: Load) -> None:
    """config/nonlinear_elements.yaml, and tabulated dampers whose tables differ per variant."""
    variants = [
        scenario('nonlinear_elements.yaml', 'road_generator:start_time_s:=0.2'),
        scenario(
            'nonlinear_elements.yaml',
            'road_generator:start_time_s:=0.2',
            'quarter_car_plant:friction_n:=20.0',
            'quarter_car_plant:bump_stop_compression_clearance_m:=0.03',
        ),
    ]
    check_batch(variants)
    tables = [
        scenario('tabulated_damper.yaml', 'road_generator:start_time_s:=0.2'),
        scenario(
            'tabulated_damper.yaml',
            'road_generator:start_time_s:=0.2',
            'quarter_car_plant:damper_table_velocity_m_s:=[-1.0, 0.0, 0.5, 1.0]',
            'quarter_car_plant:damper_table_force_n:=[-3000.0, 0.0, 1000.0, 4000.0]',
        ),
    ]
    assert len(set(groups_of(tables))) == 1
    records = check_batch(tables)
    assert not np.allclose(records[0].sprung_position_m, records[1].sprung_position_m)


def test_fluid_actuators_run_one_by_one_in_place(check_batch: Check, scenario: Load) -> None:
    """Hydraulic and pneumatic scenarios among batched ones: each record at its own index."""
    variants = [
        scenario(BUMP),
        scenario('seed003_hydraulic_truck.yaml'),
        scenario(BUMP, 'controller:type:=skyhook'),
        scenario('seed000_mass_flow.yaml'),
    ]
    groups = groups_of(variants)
    assert groups[1] is None and groups[3] is None and groups[0] is not None
    records = check_batch(variants, 0.6)
    assert records[1].label.endswith('seed003_hydraulic_truck.yaml')


def test_time_steps_and_durations_apart(check_batch: Check, scenario: Load) -> None:
    variants = [
        scenario(BUMP, 'time_step_s:=0.002', 'road_generator:start_time_s:=0.2'),
        scenario(BUMP, 'road_generator:start_time_s:=0.2'),
        scenario(
            BUMP, 'time_step_s:=0.002', 'duration_s:=0.9', 'road_generator:start_time_s:=0.2'
        ),
    ]
    assert len(set(groups_of(variants))) == 3
    records = check_batch(variants, None)
    assert [len(r) for r in records] == [2500, 5000, 450]


def test_what_runs_one_by_one_and_why(scenario: Load) -> None:
    planner = Planner()
    hydraulic = planner.plan(0, scenario('seed003_hydraulic_truck.yaml'), None)
    assert isinstance(hydraulic, Single) and 'hydraulic' in hydraulic.reason
    zero = planner.plan(1, scenario(BUMP), 0.0)
    assert isinstance(zero, Single) and 'duration_s' in zero.reason


def test_a_group_larger_than_a_chunk(
    check_batch: Check, scenario: Load, monkeypatch: pytest.MonkeyPatch
) -> None:
    from suspension_ros.core.batch import run

    monkeypatch.setattr(run, 'MAX_GROUP_VARIANTS', 2)
    variants = [
        scenario(
            BUMP, 'road_generator:start_time_s:=0.2', f'quarter_car_plant:damping_n_s_per_m:={c}'
        )
        for c in (500.0, 900.0, 1300.0, 1700.0, 2100.0)
    ]
    records = check_batch(variants, 0.8)
    assert len({float(r.sprung_position_m.max()) for r in records}) == 5
