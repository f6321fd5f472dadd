"""Lock-step runs of the real node graph (five processes) against the offline loop.

One model, two drivers; a lock-step run of the graph and ``suspension-sim``
on the same YAML give the same numbers, and every message of step k is stamped k*dt.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from graph_fixtures import (
    GraphRun,
    assert_records_match,
    header_stamp_ns,
    message_values,
    offline_run,
    read_raw,
    run_graph,
    short_scenario,
)

from suspension_ros.bags import (
    CUSTOM_GRAVITY,
    CUSTOM_SCENARIO_YAML,
    CUSTOM_STATIC_TIRE_LOAD,
    read_run_bag,
)
from suspension_ros.core.names import LOOP_TOPICS
from suspension_ros.core.scenario import load_scenario
from suspension_ros.core.units import step_ns
from suspension_ros.launching.graph_run import PLANT, RECORD_NODES
from suspension_ros.timing_record import (
    RUN_SCALARS,
    load_loop_span,
    load_published,
    load_timing_record,
    record_file,
)

pytestmark = pytest.mark.integration

SKYHOOK = {'/**/controller': {'type': 'skyhook'}}


@pytest.fixture(scope='module')
def passive_run(tmp_path_factory: pytest.TempPathFactory) -> GraphRun:
    """One passive lock-step run of the graph, shared by the checks that only read its bag."""
    root = tmp_path_factory.mktemp('passive')
    scenario = short_scenario(root / 'scenario.yaml')
    (root / 'records').mkdir()
    return run_graph(root / 'logs', scenario, root / 'bag', record_dir=root / 'records')


@pytest.mark.parametrize('controller', ['passive', 'skyhook'])
def test_graph_equals_offline_run(controller: str, passive_run: GraphRun, tmp_path: Path) -> None:
    if controller == 'passive':
        run = passive_run
    else:
        scenario = short_scenario(tmp_path / 'scenario.yaml', SKYHOOK)
        run = run_graph(tmp_path / 'logs', scenario, tmp_path / 'bag')
    recorded = read_run_bag(run.bag)
    expected = offline_run(run.scenario)

    assert recorded.extra['dropped_rows'] == '0'
    assert 'duplicate_stamps' not in recorded.extra
    assert_records_match(recorded, expected, rtol=1e-9)
    # Everything but the body acceleration (sent as a + g, read back as (a + g) - g) is the very
    # same float: the nodes call the same core objects in the same order as the offline loop.
    for name, values in expected.channels().items():
        if name != 'body_acceleration_m_s2':
            np.testing.assert_array_equal(
                getattr(recorded, name), values, err_msg=f'channel {name}'
            )
    # The run is not trivial: the bump moved the body, and the skyhook law did command a force.
    assert np.ptp(expected.sprung_position_m) > 1e-3
    if controller == 'skyhook':
        assert np.max(np.abs(expected.command_n)) > 10.0
    else:
        assert np.all(expected.command_n == 0.0)


def test_every_step_recorded_once_in_order(passive_run: GraphRun) -> None:
    scenario = load_scenario(passive_run.scenario)
    n = scenario.shared.step_count
    dt_ns = step_ns(scenario.shared.time_step_s)
    expected_stamps = [k * dt_ns for k in range(n)]
    messages = read_raw(passive_run.bag)

    assert sorted(messages) == sorted('/' + t.name for t in LOOP_TOPICS)
    for topic, items in messages.items():
        stamps = [header_stamp_ns(msg) for _, _, msg in items]
        assert len(stamps) == n, f'{topic}: {len(stamps)} messages, expected {n}'
        assert stamps == expected_stamps, f'{topic}: header stamps are not k*dt for k = 0..{n - 1}'
        # Lock-step bags are logged at the header stamp, so log time orders the bag the same way.
        assert [logtime for logtime, _, _ in items] == expected_stamps, f'{topic}: log times'


def test_every_loop_node_writes_its_run_record(passive_run: GraphRun) -> None:
    """Each node's own file: as many messages published as steps run, the plant's loop window."""
    n = load_scenario(passive_run.scenario).shared.step_count
    records = passive_run.record_dir
    assert sorted(p.name for p in records.iterdir()) == sorted(
        record_file(records, node).name for node in RECORD_NODES
    )  # nothing else: no temporary file left, no file shared
    for node in RECORD_NODES:
        with np.load(record_file(records, node)) as data:
            scalars = {k: int(data[k]) for k in RUN_SCALARS}
        assert scalars == {'planned_steps': n, 'steps': n, 'published': n, 'exit_code': 0}, node
        # Every step's message is in the bag, so the record's count is the bag's.
        assert load_published(record_file(records, node)) == n
    span = load_loop_span(record_file(records, PLANT))
    assert span is not None and (span.planned_steps, span.steps, span.exit_code) == (n, n, 0)
    assert span.start_ns is not None and span.end_ns > span.start_ns
    assert load_timing_record(record_file(records, PLANT)) is None  # tick arrays: real time only


def test_two_runs_record_identical_data(passive_run: GraphRun, tmp_path: Path) -> None:
    again = run_graph(tmp_path / 'logs', passive_run.scenario, tmp_path / 'bag')
    first, second = read_raw(passive_run.bag), read_raw(again.bag)
    assert sorted(first) == sorted(second)
    for topic in first:
        a = [(t, message_values(m)) for t, _, m in first[topic]]
        b = [(t, message_values(m)) for t, _, m in second[topic]]
        assert len(a) == len(b), topic
        mismatch = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), None)
        assert mismatch is None, (
            f'{topic}: runs differ first at message {mismatch}: {a[mismatch]} vs {b[mismatch]}'
        )


def test_bag_holds_the_plant_parameters(passive_run: GraphRun) -> None:
    scenario = load_scenario(passive_run.scenario)
    info = yaml.safe_load((passive_run.bag / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information'
    ]
    custom = info['custom_data']

    # The scenario's values, not the node defaults (9.80665 m/s^2, 300 kg): fetched from the plant.
    assert float(custom[CUSTOM_GRAVITY]) == scenario.plant.gravity_m_s2 == 9.81
    assert float(custom[CUSTOM_STATIC_TIRE_LOAD]) == pytest.approx(
        scenario.plant.static_tire_load_n, rel=1e-12
    )
    assert scenario.plant.static_tire_load_n == pytest.approx((320.0 + 80.0) * 9.81)
    effective = yaml.safe_load(custom[CUSTOM_SCENARIO_YAML])
    assert effective['/**/quarter_car_plant']['ros__parameters']['sprung_mass_kg'] == 320.0
    assert effective['/**/controller']['ros__parameters']['type'] == 'passive'

    recorded = read_run_bag(passive_run.bag)
    assert recorded.static_tire_load_n == pytest.approx(
        scenario.plant.static_tire_load_n, rel=1e-12
    )
    assert recorded.extra['gravity_source'] == 'bag'
