"""The seeds' tuned runs: the overlays of suspension-tune, the runner reading them, short runs.

The overlays (config/seed002_tuned_*.yaml, config/seed003_tuned_pid.yaml) must say how they were
made and hold only tuned values; both runners read an overlay after the scenario; the graph
runner refuses an override the overlay would win over in the graph. The short runs check what is
robust in a few seconds: the tuned seed 002 law improves the RMS body acceleration on the
untuned one (the tuning's own objective), the tuned seed 003 PID does not raise the peak body
acceleration above the seed's gains (the peak comes from the step, in the first second).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.scenario import load_scenario, read_sections, scenario_to_yaml
from suspension_ros.metrics.ride import full_metrics
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.reproduction import OfflineRunner, seed002, seed003
from suspension_ros.reproduction.runner import RunLog, _check_overlay_order

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / 'config'

#: overlay -> (scenario it tunes, the nodes whose parameters it may set)
OVERLAYS = {
    seed002.OVERLAYS['tuned']: (seed002.SCENARIO, {'controller', 'actuator'}),
    seed002.OVERLAYS['tuned_proportional']: (seed002.SCENARIO, {'controller', 'actuator'}),
    seed003.OVERLAYS['tuned']: (seed003.RUNS['tuned'][1], {'controller'}),
}


@pytest.mark.parametrize('overlay', sorted(OVERLAYS))
def test_overlay_names_its_command_and_changes_only_tuned_values(overlay: str) -> None:
    scenario, nodes = OVERLAYS[overlay]
    text = (CONFIG / overlay).read_text()
    header = '\n'.join(line for line in text.splitlines() if line.startswith('#'))
    # How it was made: the command, the date, the objective and constraints.
    assert f'suspension-tune config/{scenario}' in header
    assert re.search(r'\b20\d\d-\d\d-\d\d\b', header)
    assert '--objective' in header and 'objective:' in header and '--constraint' in header
    base = load_scenario(CONFIG / scenario, node_params=NODE_PARAMS)
    tuned = load_scenario([CONFIG / scenario, CONFIG / overlay], node_params=NODE_PARAMS)
    assert tuned.warnings == ()
    sections = read_sections(CONFIG / overlay)
    assert {key.rsplit('/', 1)[-1] for key, _ in sections} <= nodes
    changed = {
        (node, name)
        for node, values in tuned.values.items()
        for name, value in values.items()
        if base.values[node][name] != value
    }
    given = {(key.rsplit('/', 1)[-1], name) for key, params in sections for name in params}
    # Every value the overlay gives is one the scenario did not have: it tuned something.
    assert changed == given and changed


def test_offline_runner_reads_the_overlay_after_the_scenario() -> None:
    runner = OfflineRunner()
    overlay = seed003.OVERLAYS['tuned']
    record = runner.record(
        'seed003_hydraulic_truck.yaml', ['duration_s:=0.8'], 'seed003 tuned', overlay
    )
    expected = simulate(
        load_scenario(
            [CONFIG / 'seed003_hydraulic_truck.yaml', CONFIG / overlay],
            overrides=['duration_s:=0.8'],
            node_params=NODE_PARAMS,
        )
    )
    assert (record.sprung_position_m == expected.sprung_position_m).all()
    (log,) = runner.log
    assert log.overlay == f'config/{overlay}'
    assert log.describe() == (
        f'seed003 tuned: config/seed003_hydraulic_truck.yaml config/{overlay} -p duration_s:=0.8'
    )
    assert RunLog('x', 'config/a.yaml', ()).describe() == 'x: config/a.yaml'


def test_graph_runner_refuses_an_override_the_overlay_sets_too(tmp_path: Path) -> None:
    """The graph reads the overlay after the scenario with its overrides: the overlay would win."""
    scenario, overlay = CONFIG / seed002.SCENARIO, CONFIG / seed002.OVERLAYS['tuned']
    params = tmp_path / 'params.yaml'

    def check(overrides: list[str]) -> None:
        expected = load_scenario([scenario, overlay], overrides, node_params=NODE_PARAMS)
        params.write_text(
            scenario_to_yaml(load_scenario(scenario, overrides, node_params=NODE_PARAMS))
        )
        _check_overlay_order(params, overlay, expected, overrides)

    check(['duration_s:=2.0', 'actuator:pneumatic_solenoid_delay_s:=0.02'])  # not in the overlay
    with pytest.raises(SuspensionError, match='controller:pressure_control_skyhook_n_s_per_m'):
        check(['controller:pressure_control_skyhook_n_s_per_m:=100.0'])


def test_seed002_tuned_runs_beside_the_file_and_better_in_their_objective() -> None:
    runner = OfflineRunner()
    r = seed002.run(runner, duration_s=3.0)
    assert [x.overlay for x in runner.log] == [
        None,
        None,
        None,
        f'config/{seed002.OVERLAYS["tuned"]}',
        f'config/{seed002.OVERLAYS["tuned_proportional"]}',
    ]
    by_name = {c.quantity: c for c in r.comparisons}
    for tuned, untuned in (('tuned', 'active'), ('tuned_proportional', 'active_proportional')):
        # Beside the file's rows, against the same thesis numbers.
        for column in ('simulation', 'experiment'):
            row = by_name[f'RMS body acceleration, {seed002.RUN_NAMES[tuned]} ({column})']
            assert row.paper == seed002.PAPER['body_acceleration'][column][1]
        t = by_name[f'RMS body acceleration, {seed002.RUN_NAMES[tuned]} (simulation)'].ours
        u = by_name[f'RMS body acceleration, {seed002.RUN_NAMES[untuned]} (simulation)'].ours
        # The objective tuned, over the hump (1 s to 1.6 s) and 1.4 s after it: 10 % and more
        # lower in the 6 s tuning; a short run keeps the sign.
        assert t < u, tuned
    (table,) = r.tables
    rows = {row[0]: row for row in table.rows}
    assert set(rows) == set(seed002.RUN_NAMES.values())
    # The valve costs: the passive run keeps the valves shut, the on/off runs open them.
    assert rows[seed002.RUN_NAMES['passive']][-3:] == ('0.00', '0', '0.0')
    assert float(rows[seed002.RUN_NAMES['tuned']][-2]) > 0
    assert any(n.startswith('Tuned, over our hump and noise') for n in r.notes)


def test_seed002_other_numbers_come_from_the_valve_channel() -> None:
    s = load_scenario(
        [CONFIG / seed002.SCENARIO, CONFIG / seed002.OVERLAYS['tuned']],
        overrides=['duration_s:=2.0'],
        node_params=NODE_PARAMS,
    )
    record = simulate(s)
    o = seed002.other_numbers(record)
    u = record.actuator_channels['valve_opening']
    assert o.valve_openings == sum(1 for a, b in zip([0.0, *u[:-1]], u) if a == 0.0 and b != 0.0)
    assert o.valve_open_fraction == pytest.approx(float((u != 0.0).mean()))
    assert o.air_consumed_kg == full_metrics(record)['air_consumed_kg'] > 0.0


def test_seed003_tuned_pid_beside_the_seeds_gains() -> None:
    runner = OfflineRunner()
    r = seed003.run(runner, duration_s=3.0)
    assert runner.log[-1].overlay == f'config/{seed003.OVERLAYS["tuned"]}'
    by_name = {c.quantity: c for c in r.comparisons}
    label, seeds = seed003.RUNS['tuned'][0], seed003.RUNS['cylinder'][0]
    a1 = by_name[f'{label}: body acceleration peak a_1']
    assert a1.paper == seed003.PAPER['a_active'][0]
    steps, costs = r.tables
    peak = {row[0]: float(row[1]) for row in costs.rows}
    # The tuned objective: the peak is set by the step at 0.5 s, inside the short run.
    assert peak[label] <= peak[seeds]
    assert seed003.pid_gains('tuned') != seed003.pid_gains('cylinder')
    assert any(n.startswith('Tuned (suspension-tune') for n in r.notes)
    assert {row[0] for row in steps.rows} == {v[0] for v in seed003.RUNS.values()}
