"""--grid and --random specifications: syntax, the parameter's type, the -p messages."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from suspension_ros.core.errors import ParameterError
from suspension_ros.core.names import LOOP_NODES
from suspension_ros.core.scenario import load_scenario, parse_override
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.studies.spec import (
    SpecError,
    format_value,
    parse_grid,
    parse_random,
    translate_override,
)

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml'


def test_linspace_of_a_double_is_numpy_linspace_in_floats() -> None:
    spec = parse_grid('controller:skyhook_gain_n_s_per_m=500:4000:8', NODE_PARAMS)
    assert spec.values == tuple(np.linspace(500.0, 4000.0, 8))
    assert all(type(v) is float for v in spec.values)
    assert spec.values[0] == 500.0 and spec.values[-1] == 4000.0
    assert spec.target.column == 'controller:skyhook_gain_n_s_per_m'
    assert spec.target.override(spec.values[0]) == 'controller:skyhook_gain_n_s_per_m:=500.0'


def test_whole_numbers_for_a_double_are_written_as_doubles() -> None:
    spec = parse_grid('plant:sprung_mass_kg=250,300,350', NODE_PARAMS)
    assert spec.values == (250.0, 300.0, 350.0)
    assert all(type(v) is float for v in spec.values)
    assert spec.target.column == 'quarter_car_plant:sprung_mass_kg'
    # The override load_scenario gets is accepted (-p itself refuses 300 for a double).
    scenario = load_scenario(CONFIG, overrides=[spec.target.override(300.0)])
    assert scenario.plant.sprung_mass_kg == 300.0


def test_shared_and_nodeless_names_go_to_every_declaring_node() -> None:
    shared = parse_grid('shared:duration_s=1,2', NODE_PARAMS)
    bare = parse_grid('duration_s=1,2', NODE_PARAMS)
    assert shared.target == bare.target
    assert shared.target.column == 'duration_s' and shared.values == (1.0, 2.0)
    assert {node for node, _ in shared.target.specs} == set(LOOP_NODES)
    assert shared.target.override(2.0) == 'duration_s:=2.0'


def test_text_bool_and_integer_values() -> None:
    assert parse_grid('controller:type=passive,skyhook', NODE_PARAMS).values == (
        'passive',
        'skyhook',
    )
    assert parse_grid('plant:tire_lift_off=true,false', NODE_PARAMS).values == (True, False)
    ints = parse_grid('road:iso_seed=1:5:3', NODE_PARAMS)
    assert ints.values == (1, 3, 5) and all(type(v) is int for v in ints.values)
    assert parse_grid('road:iso_seed=7', NODE_PARAMS).values == (7,)


@pytest.mark.parametrize(
    ('text', 'fragments'),
    [
        ('plant:sprung_mass_kg', ['expected [node:]name=start:stop:n']),
        ('wheel:sprung_mass_kg=1.0', ["unknown node 'wheel'", 'quarter_car_plant']),
        ('road:seed=1,2', ["no parameter 'seed'", 'did you mean', 'iso_seed']),
        ('plant:sprung_mass_kg=1:2', ['neither start:stop:n']),
        ('plant:sprung_mass_kg=1:2:0', ['n = 0 must be at least 1']),
        ('plant:sprung_mass_kg=1:x:3', ["stop 'x' is not a number"]),
        ('plant:sprung_mass_kg=300,300', ['300.0 is given twice']),
        ('plant:sprung_mass_kg=300,,350', ['empty value']),
        ('controller:type=1:2:3', ['range of numbers', 'a text parameter']),
        ('controller:type=passive,bogus', ["type = 'bogus'", 'not allowed', 'skyhook']),
        ('road:iso_seed=1:4:3', ['integer parameter', '1.5 apart', 'whole']),
        ('road:iso_seed=1.5,2', ['iso_seed = 1.5', 'expected an integer']),
        ('actuator:force_loop_gains=1.0', ['no parameter']),
    ],
)
def test_bad_grid_says_what_and_how(text: str, fragments: list[str]) -> None:
    with pytest.raises(SpecError) as info:
        parse_grid(text, NODE_PARAMS)
    message = str(info.value)
    assert message.startswith(f'--grid {text}: ')
    for fragment in fragments:
        assert fragment in message, message


def test_out_of_range_value_is_the_message_of_p() -> None:
    with pytest.raises(ParameterError) as p_error:
        load_scenario(CONFIG, overrides=['quarter_car_plant:sprung_mass_kg:=-5.0'])
    with pytest.raises(SpecError) as grid_error:
        parse_grid('plant:sprung_mass_kg=300,-5', NODE_PARAMS)
    assert str(grid_error.value) == f'--grid plant:sprung_mass_kg=300,-5: {p_error.value}'
    assert 'out of range' in str(grid_error.value)


def test_random_specs() -> None:
    normal = parse_random('plant:sprung_mass_kg=normal:300:20', NODE_PARAMS)
    assert (normal.distribution, normal.a, normal.b) == ('normal', 300.0, 20.0)
    uniform = parse_random('controller:skyhook_gain_n_s_per_m=uniform:500:4000', NODE_PARAMS)
    assert (uniform.distribution, uniform.a, uniform.b) == ('uniform', 500.0, 4000.0)
    seed = parse_random('road:iso_seed=int:1:100000', NODE_PARAMS)
    assert (seed.distribution, seed.a, seed.b) == ('int', 1, 100000)
    assert type(seed.a) is int and seed.target.column == 'road_generator:iso_seed'


@pytest.mark.parametrize(
    ('text', 'fragments'),
    [
        ('plant:sprung_mass_kg=normal:300', ['expected [node:]name=normal:mean:sd']),
        ('plant:sprung_mass_kg=gauss:300:20', ["unknown distribution 'gauss'", 'normal']),
        ('plant:sprung_mass_kg=normal:300:0', ['standard deviation 0 must be > 0']),
        ('plant:sprung_mass_kg=uniform:400:300', ['low 400 must be below high 300']),
        ('plant:sprung_mass_kg=int:250:350', ['a double parameter', 'use uniform']),
        ('road:iso_seed=normal:5:1', ['an integer parameter', 'use int:low:high']),
        ('road:iso_seed=int:9:3', ['low 9 must not exceed high 3']),
        ('road:iso_seed=int:1:2.5', ["high '2.5' is not a whole number"]),
        ('road:iso_seed=int:-1:5', ['iso_seed = -1', 'out of range']),
        ('plant:sprung_mass_kg=uniform:-1:300', ['sprung_mass_kg = -1.0', 'out of range']),
        ('controller:type=uniform:0:1', ['a text parameter', 'list its values in a --grid']),
    ],
)
def test_bad_random_says_what_and_how(text: str, fragments: list[str]) -> None:
    with pytest.raises(SpecError) as info:
        parse_random(text, NODE_PARAMS)
    message = str(info.value)
    assert message.startswith(f'--random {text}: ')
    for fragment in fragments:
        assert fragment in message, message


@pytest.mark.parametrize('value', [1e-05, 300.0, -2.5e300, 7, True, False, 'skyhook', 'true', ''])
def test_format_value_reads_back_as_the_same_value_and_type(value: object) -> None:
    parsed = parse_override(f'x:={format_value(value)}')[2]  # type: ignore[arg-type]
    assert parsed == value and type(parsed) is type(value)


def test_translate_override_knows_the_short_node_names() -> None:
    assert (
        translate_override('plant:sprung_mass_kg:=300.0')
        == 'quarter_car_plant:sprung_mass_kg:=300.0'
    )
    assert translate_override('road:iso_seed:=3') == 'road_generator:iso_seed:=3'
    assert translate_override('shared:duration_s:=1.0') == 'duration_s:=1.0'
    for unchanged in ('controller:type:=skyhook', 'time_step_s:=0.001', 'no assignment'):
        assert translate_override(unchanged) == unchanged


def test_unknown_name_without_a_node_names_the_loop_nodes() -> None:
    with pytest.raises(
        SpecError, match=r"no loop node \(road_generator, .*\) declares a parameter 'sprung_mas'"
    ) as info:
        parse_grid('sprung_mas=1.0', NODE_PARAMS)
    assert 'did you mean sprung_mass_kg' in str(info.value)
