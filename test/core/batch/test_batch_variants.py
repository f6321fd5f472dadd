"""The batch planner: the models of each distinct parameter group built once, shared."""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Callable

import pytest

from suspension_ros.core.batch import variants as planning
from suspension_ros.core.batch.variants import Planner, Single, Variant
from suspension_ros.core.scenario import Scenario

Load = Callable[..., Scenario]
BUMP = 'quarter_car_bump.yaml'


def counting(monkeypatch: pytest.MonkeyPatch, name: str) -> list[Any]:
    """Replace ``variants.<name>`` by a wrapper that records each call's first argument."""
    calls: list[Any] = []
    build = getattr(planning, name)

    def wrapper(*args: Any) -> Any:
        calls.append(args[0])
        return build(*args)

    monkeypatch.setattr(planning, name, wrapper)
    return calls


def test_shared_and_equal_parameter_groups_build_once(
    scenario: Load, monkeypatch: pytest.MonkeyPatch
) -> None:
    roads = counting(monkeypatch, 'make_wheel_road')
    laws = counting(monkeypatch, 'make_controller')
    base = scenario(BUMP)
    # Shares every group with base but the controller (an object of its own, distinct values).
    skyhook = replace(base, controller=replace(base.controller, type='skyhook'))
    again = scenario(BUMP)  # equal to base, every group a distinct object
    assert again.road == base.road and again.road is not base.road
    planner = Planner()
    planned = [planner.plan(i, s, None) for i, s in enumerate((base, skyhook, again))]
    assert all(isinstance(p, Variant) for p in planned)
    a, b, c = planned
    assert isinstance(a, Variant) and isinstance(b, Variant) and isinstance(c, Variant)
    # One road object for equal roads: the loop samples each distinct road object once.
    assert len(roads) == 1 and a.road is b.road is c.road
    assert len(laws) == 2 and a.law is c.law and b.law is not a.law


def test_a_group_that_does_not_build_fails_every_scenario_that_shares_it(
    scenario: Load,
) -> None:
    bad = scenario(BUMP, 'road_generator:profile:=csv', 'road_generator:csv_path:=/no/such.csv')
    planner = Planner()
    first = planner.plan(0, bad, None)
    shared = planner.plan(1, replace(bad, source='shared'), None)
    equal = planner.plan(
        2,
        scenario(BUMP, 'road_generator:profile:=csv', 'road_generator:csv_path:=/no/such.csv'),
        None,
    )
    for p in (first, shared, equal):
        assert isinstance(p, Single) and 'do not build' in p.reason
