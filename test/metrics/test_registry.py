"""The metric registry: every metric the analysis reports has one entry; every entry is used."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.scenario import load_scenario
from suspension_ros.metrics import full_metrics, ride_metrics
from suspension_ros.metrics.actuator_metrics import ActuatorEnergy, ValveActivity
from suspension_ros.metrics.iso2631 import comfort_metrics
from suspension_ros.metrics.registry import (
    ACTUATOR,
    BODY,
    COMFORT,
    GROUPS,
    HIGHER,
    LOWER,
    METRICS,
    ROAD_HOLDING,
    SPECTRA,
    SUMMARY_KEYS,
    TRANSIENT,
    TRAVEL,
    metric,
)
from suspension_ros.metrics.ride import (
    FLOW_METRICS,
    VALVE_CHANNEL,
    actuator_entries,
    body_motion_entries,
    comfort_entries,
    road_holding_entries,
    spectral_entries,
    transient_entries,
    travel_entries,
    valve_entries,
)
from suspension_ros.metrics.road_holding import LiftOff, TravelMetrics

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml'


@pytest.fixture(scope='module')
def runs() -> list[dict[str, object]]:
    """full_metrics of one run in every variant: both weightings, clearances, each flow channel."""
    record = simulate(load_scenario(CONFIG, ['duration_s:=2.0']))
    out = [full_metrics(record, compression_clearance_m=0.05, rebound_clearance_m=0.05)]
    out.append(full_metrics(record, weighting='wd'))
    for channel, _ in FLOW_METRICS:
        record.actuator_channels = {channel: np.full(len(record), 1e-3)}
        out.append(full_metrics(record))
    record.actuator_channels = {VALVE_CHANNEL: np.zeros(len(record))}
    out.append(full_metrics(record))
    return out


def test_every_reported_key_has_an_entry_and_every_entry_is_reported(
    runs: list[dict[str, object]],
) -> None:
    reported = set().union(*(set(m) for m in runs))
    assert reported - set(METRICS) == set()
    assert set(METRICS) - reported == set()
    # full_metrics reports in registry order (groups as the registry lists them).
    order = list(METRICS)
    for m in runs:
        positions = [order.index(k) for k in m]
        assert positions == sorted(positions)


def test_each_group_is_the_keys_of_its_entry_builder() -> None:
    iso = comfort_metrics(np.sin(np.arange(4000) * 0.01), 1000.0)
    t = np.arange(2000) * 1e-3
    body = 0.05 * np.exp(-t) * np.cos(2 * np.pi * 1.2 * t)
    f = np.linspace(0.0, 50.0, 101)
    built = {
        BODY: body_motion_entries(body, body),
        COMFORT: {
            **comfort_entries(iso),
            **comfort_entries(comfort_metrics(np.sin(np.arange(4000) * 0.01), 1000.0, 'wd')),
        },
        ROAD_HOLDING: road_holding_entries(1.0, 2.0, 0.5, LiftOff(0, 0, 0.0, 0.0, 0.0)),
        TRAVEL: travel_entries(TravelMetrics(1.0, 2.0, 1.0, 1.0, 1.0), 0.0, 0.0),
        TRANSIENT: transient_entries(t, body, body, 0.0),
        ACTUATOR: {
            **actuator_entries((1.0, 2.0), ActuatorEnergy(1.0, -1.0, 0.0, 0.0, 1.0)),
            **{key: 0.0 for _, key in FLOW_METRICS},
            **valve_entries(ValveActivity(0, 0.0)),
        },
        SPECTRA: spectral_entries(f, np.ones_like(f), None, segments=4),
    }
    assert set(built) == set(GROUPS)
    for group, entries in built.items():
        assert set(entries) == {k for k, m in METRICS.items() if m.group == group}, group


def test_entries_are_complete() -> None:
    for key, m in METRICS.items():
        assert m.key == key
        assert m.direction in (LOWER, HIGHER, None), key
        assert m.unit and '[' not in m.label and m.label == m.label.strip(), key
        assert m.heading == f'{m.label} [{m.unit}]'
    # Two metrics may not print alike: a table row names exactly one.
    headings = [m.heading for m in METRICS.values()]
    assert len(headings) == len(set(headings))


def test_actuator_effort_is_a_cost() -> None:
    """The rms actuator force is lower-is-better, and its entry says why."""
    entry = metric('rms_actuator_force_n')
    assert entry.direction == LOWER and 'cost' in entry.why
    assert metric('peak_actuator_force_n').direction == LOWER
    assert metric('actuator_energy_net_j').direction is None  # signed bookkeeping


def test_summary_keys_are_what_ride_metrics_returns() -> None:
    record = simulate(load_scenario(CONFIG, ['duration_s:=0.5']))
    assert tuple(ride_metrics(record)) == SUMMARY_KEYS
    assert set(SUMMARY_KEYS) <= set(METRICS)


def test_an_unknown_key_is_an_error_naming_the_registry() -> None:
    with pytest.raises(KeyError, match='rms_x_m.*suspension_ros/metrics/registry.py'):
        metric('rms_x_m')
