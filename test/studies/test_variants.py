"""Variants of a study: full factorial order, draws reproducible and shared by grid points."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.studies.spec import GridSpec, RandomSpec, SpecError, parse_grid, parse_random
from suspension_ros.studies.variants import Study, draw_values, road_labels


def _grid(text: str) -> GridSpec:
    return parse_grid(text, NODE_PARAMS)


def _random(text: str) -> RandomSpec:
    return parse_random(text, NODE_PARAMS)


def test_full_factorial_in_table_order() -> None:
    study = Study(
        scenarios=('config/quarter_car_bump.yaml', 'config/pothole.yaml'),
        grids=(
            _grid('plant:sprung_mass_kg=250,300'),
            _grid('controller:type=passive,skyhook,lqr'),
        ),
        base_overrides=('controller:skyhook_gain_n_s_per_m:=2000.0',),
    )
    variants = study.variants()
    assert study.count == len(variants) == 2 * 2 * 3
    assert [v.index for v in variants] == list(range(12))
    assert [v.road for v in variants] == ['quarter_car_bump'] * 6 + ['pothole'] * 6
    # The last grid varies fastest.
    assert [dict(v.values)['controller:type'] for v in variants[:3]] == [
        'passive',
        'skyhook',
        'lqr',
    ]
    assert [dict(v.values)['quarter_car_plant:sprung_mass_kg'] for v in variants[:6]] == (
        [250.0] * 3 + [300.0] * 3
    )
    assert variants[4].overrides == (
        'controller:skyhook_gain_n_s_per_m:=2000.0',
        'quarter_car_plant:sprung_mass_kg:=300.0',
        'controller:type:=skyhook',
    )
    assert study.columns == ('quarter_car_plant:sprung_mass_kg', 'controller:type')
    assert {v.draw for v in variants} == {0}


def test_no_grid_is_one_variant_per_scenario() -> None:
    study = Study(scenarios=('config/quarter_car_bump.yaml',))
    (only,) = study.variants()
    assert only.values == () and only.overrides == () and study.grid_points == 1


def test_every_grid_point_gets_the_same_draws() -> None:
    study = Study(
        scenarios=('config/iso8608_class_c.yaml',),
        grids=(_grid('plant:damping_n_s_per_m=800,1600'),),
        randoms=(
            _random('road:iso_seed=int:1:100000'),
            _random('plant:sprung_mass_kg=normal:300:20'),
        ),
        samples=5,
        seed=3,
    )
    variants = study.variants()
    assert len(variants) == 10 and [v.draw for v in variants] == [0, 1, 2, 3, 4] * 2
    first = [dict(v.values) for v in variants[:5]]
    second = [dict(v.values) for v in variants[5:]]
    for a, b in zip(first, second):
        assert a['road_generator:iso_seed'] == b['road_generator:iso_seed']
        assert a['quarter_car_plant:sprung_mass_kg'] == b['quarter_car_plant:sprung_mass_kg']
        assert a['quarter_car_plant:damping_n_s_per_m'] == 800.0
        assert b['quarter_car_plant:damping_n_s_per_m'] == 1600.0
    seeds = [a['road_generator:iso_seed'] for a in first]
    assert len(set(seeds)) == 5 and all(type(s) is int for s in seeds)


def test_draws_are_reproducible_and_keyed_by_seed_and_parameter() -> None:
    mass = _random('plant:sprung_mass_kg=normal:300:20')
    seed = _random('road:iso_seed=int:1:100000')
    base = Study(scenarios=('config/iso8608_class_c.yaml',), randoms=(mass,), samples=6, seed=11)
    again = Study(scenarios=('config/iso8608_class_c.yaml',), randoms=(mass,), samples=6, seed=11)
    other_seed = Study(
        scenarios=('config/iso8608_class_c.yaml',), randoms=(mass,), samples=6, seed=12
    )
    both = Study(
        scenarios=('config/iso8608_class_c.yaml',), randoms=(seed, mass), samples=6, seed=11
    )
    column = 'quarter_car_plant:sprung_mass_kg'
    assert base.draws() == again.draws()
    assert base.draws()[column] != other_seed.draws()[column]
    # Another random parameter, before it, leaves this one's draws as they were.
    assert both.draws()[column] == base.draws()[column]
    # The generator is numpy's PCG64, seeded from (seed, crc32 of the column).
    rng = np.random.default_rng(
        np.random.SeedSequence(11, spawn_key=(zlib.crc32(column.encode()),))
    )
    assert base.draws()[column] == tuple(rng.normal(300.0, 20.0, 6))


def test_distributions_use_their_arguments() -> None:
    n = 4000
    normal = np.array(draw_values(_random('plant:sprung_mass_kg=normal:300:20'), n, 0))
    # Mean within 5 standard errors, standard deviation within 5 %.
    assert abs(normal.mean() - 300.0) < 5 * 20.0 / np.sqrt(n)
    assert normal.std(ddof=1) == pytest.approx(20.0, rel=0.05)
    uniform = np.array(draw_values(_random('plant:sprung_mass_kg=uniform:250:350'), n, 0))
    assert uniform.min() >= 250.0 and uniform.max() < 350.0
    assert abs(uniform.mean() - 300.0) < 5 * (100.0 / np.sqrt(12.0)) / np.sqrt(n)
    # int: both ends included.
    ints = draw_values(_random('road:iso_seed=int:1:3'), 300, 0)
    assert set(ints) == {1, 2, 3}


@pytest.mark.parametrize(
    ('kwargs', 'fragment'),
    [
        ({'samples': 3}, 'draws of what?'),
        ({'samples': 0}, '--samples 0: must be at least 1'),
        ({'seed': -1}, '--seed -1: must be >= 0'),
        ({'scenarios': ()}, 'at least one scenario'),
        (
            {
                'grids': (_grid('plant:sprung_mass_kg=250,300'),),
                'randoms': (_random('plant:sprung_mass_kg=normal:300:20'),),
            },
            'quarter_car_plant:sprung_mass_kg is varied twice',
        ),
    ],
)
def test_bad_study(kwargs: dict[str, object], fragment: str) -> None:
    arguments: dict[str, object] = {'scenarios': ('config/quarter_car_bump.yaml',), **kwargs}
    with pytest.raises(SpecError, match=fragment.replace('?', r'\?')):
        Study(**arguments)  # type: ignore[arg-type]


def test_road_labels_are_short_and_unique() -> None:
    assert road_labels(['config/quarter_car_bump.yaml', 'config/pothole.yaml']) == (
        'quarter_car_bump',
        'pothole',
    )
    assert road_labels(['a/x.yaml', 'b/x.yaml', 'c/y.yaml']) == ('a/x', 'b/x', 'y')
    with pytest.raises(SpecError, match='given twice'):
        road_labels(['config/pothole.yaml', 'config/../config/pothole.yaml'])
