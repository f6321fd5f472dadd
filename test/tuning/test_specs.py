"""The three grammars of suspension-tune: tuned parameters, objective terms, constraints."""

from __future__ import annotations

import pytest

from suspension_ros.core.scenario import load_scenario
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.tuning.specs import (
    Constraint,
    ObjectiveTerm,
    TunedParam,
    TuningError,
    parse_constraint,
    parse_objective_term,
    parse_tuned_param,
)


def test_a_tuned_parameter_with_its_bounds_and_unit() -> None:
    p = parse_tuned_param('controller:skyhook_gain_n_s_per_m=0:6000')
    assert p == TunedParam('controller', 'skyhook_gain_n_s_per_m', 0.0, 6000.0, 'N*s/m')
    assert parse_tuned_param('quarter_car_plant:damping_n_s_per_m=2.5e2:4e3').lower == 250.0


@pytest.mark.parametrize('value', [2456.123456789, 3000.0, 1e-05, 0.1])
def test_the_override_reads_back_exactly_as_a_double(value: float) -> None:
    p = parse_tuned_param('controller:skyhook_gain_n_s_per_m=0:6000')
    scenario = load_scenario(None, overrides=[p.override(value)], node_params=NODE_PARAMS)
    got = scenario.controller.skyhook_gain_n_s_per_m
    assert type(got) is float and got == value


@pytest.mark.parametrize(
    ('text', 'words'),
    [
        ('controller:skyhook_gain_n_s_per_m', 'expected NODE:NAME=LOWER:UPPER'),
        ('controller:skyhook_gain_n_s_per_m=0-6000', 'expected NODE:NAME=LOWER:UPPER'),
        ('skyhook_gain_n_s_per_m=0:6000', 'expected NODE:NAME=LOWER:UPPER'),
        ('controler:skyhook_gain_n_s_per_m=0:1', 'did you mean controller'),
        ('road_generator:bump_height_m=0:0.1', 'the road is what a tuning runs over'),
        ('bag_recorder:flush_interval_s=0.1:1', 'tunable nodes: controller, actuator'),
        ('controller:sky_damping_n_s_per_m=0:6000', 'did you mean'),
        ('controller:type=0:1', 'not a float parameter'),
        ('quarter_car_plant:gravity_m_s2=9:10', 'shared by several nodes'),
        ('controller:skyhook_gain_n_s_per_m=0:x', "upper bound 'x' is not a number"),
        ('controller:skyhook_gain_n_s_per_m=0:inf', 'is not a number'),
        ('controller:skyhook_gain_n_s_per_m=6000:10', 'must be below the upper'),
        ('controller:skyhook_gain_n_s_per_m=-1:10', 'leave the range'),
        ('controller:hybrid_alpha=0:2', '[0, 1]'),
    ],
)
def test_a_bad_tuned_parameter_says_what_to_change(text: str, words: str) -> None:
    with pytest.raises(TuningError) as info:
        parse_tuned_param(text)
    message = str(info.value)
    assert words in message and repr(text) in message and '\n' not in message


def test_the_suggestion_names_the_declared_parameter() -> None:
    with pytest.raises(TuningError, match='skyhook_gain_n_s_per_m'):
        parse_tuned_param('controller:skyhook_gain=0:6000')


def test_objective_terms_and_their_directions() -> None:
    assert parse_objective_term('wk_rms_m_s2') == ObjectiveTerm('wk_rms_m_s2', 1.0)
    assert parse_objective_term('0.5*dynamic_tire_load_ratio').weight == 0.5
    assert parse_objective_term('-1*min_tire_load_n') == ObjectiveTerm('min_tire_load_n', -1.0)
    # No direction: either sign.
    assert parse_objective_term('mean_actuator_power_w').weight == 1.0
    assert parse_objective_term('2*wk_rms_m_s2').text == '2*wk_rms_m_s2'


@pytest.mark.parametrize(
    ('text', 'words'),
    [
        ('wk_rms', 'did you mean wk_rms_m_s2'),
        ('comfort_category', 'a label, not a number'),
        ('min_tire_load_n', 'give a negative weight'),
        ('-2*wk_rms_m_s2', 'give a positive weight'),
        ('0*wk_rms_m_s2', 'a weight of 0'),
        ('x*wk_rms_m_s2', "weight 'x' is not a number"),
        ('rms_heave_m', 'not a metric of a quarter-car run'),
    ],
)
def test_a_bad_objective_term_says_what_to_change(text: str, words: str) -> None:
    with pytest.raises(TuningError, match=words.replace('*', r'\*')):
        parse_objective_term(text)


def test_constraints_both_ways() -> None:
    c = parse_constraint('max_suspension_travel_m<=0.08')
    assert c == Constraint('max_suspension_travel_m', '<=', 0.08)
    assert c.satisfied(0.08) and not c.satisfied(0.0801) and not c.satisfied(float('nan'))
    # Within 1e-6 of the bound: where SLSQP ends on an active constraint.
    assert c.satisfied(0.08 * (1 + 1e-8)) and not c.satisfied(0.08 * (1 + 1e-5))
    assert c.scale == 0.08
    low = parse_constraint(' min_tire_load_n >= 100 ')
    assert low.op == '>=' and low.satisfied(100.0) and not low.satisfied(99.0)
    assert parse_constraint('lift_off_count<=0').scale == 1.0


@pytest.mark.parametrize(
    ('text', 'words'),
    [
        ('max_suspension_travel_m<0.08', 'expected KEY<=BOUND or KEY>=BOUND'),
        ('max_suspension_travel_m=0.08', 'expected KEY<=BOUND or KEY>=BOUND'),
        ('rms_dynamic_tire_load_ratio<=0.3', 'did you mean'),
        ('max_suspension_travel_m<=a lot', 'expected KEY<=BOUND'),
        ('max_suspension_travel_m<=8cm', "bound '8cm' is not a number"),
    ],
)
def test_a_bad_constraint_says_what_to_change(text: str, words: str) -> None:
    with pytest.raises(TuningError, match=words):
        parse_constraint(text)
