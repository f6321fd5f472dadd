"""The reproduction's graph runner gives a tuned overlay to the nodes as their second params file.

The base params file it writes keeps seed 002's on/off valves; the overlay
(config/seed002_tuned_proportional.yaml) switches to the proportional valve and sets the tuned
gains. Only if every node read the overlay after the scenario does the graph's bag equal the
offline run of both files. Starts the five node processes (a few seconds): an integration test.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from suspension_ros.core.scenario import read_sections
from suspension_ros.reproduction import seed002
from suspension_ros.reproduction.runner import GraphRunner

pytestmark = pytest.mark.integration


def test_graph_runner_reads_the_overlay_after_the_scenario(tmp_path: Path) -> None:
    runner = GraphRunner(tmp_path)
    overlay = seed002.OVERLAYS['tuned_proportional']
    record = runner.record(seed002.SCENARIO, ['duration_s:=1.4'], 'seed002 tuned', overlay)
    (log,) = runner.log
    assert log.overlay == f'config/{overlay}' and log.rows == (1400, 1400)
    # The hump starts at 1.0 s: the valve has worked by the end, so a graph that ran the on/off
    # valves of the base file would differ.
    assert record.actuator_channels['valve_opening'][-300:].any()
    assert log.graph_offline_max_diff_m is not None and log.graph_offline_max_diff_m < 1e-12
    # The base file the nodes got first still says on_off: the proportional valve came from the
    # overlay.
    (params,) = tmp_path.glob('*.yaml')
    actuator = dict(read_sections(params))['/**/actuator']
    assert actuator['pneumatic_valve_type'] == 'on_off'
