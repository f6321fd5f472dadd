"""The tuned overlay: the scenario's section keys, read back by the loader, rcl's rule and sim."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from suspension_ros.cli.sim import main as sim_main
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.scenario import load_scenario, pattern_matches, read_sections
from suspension_ros.metrics import ride_metrics
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.tuning.overlay import overlay_sections, overlay_text, section_key
from suspension_ros.tuning.problem import TuningProblem
from suspension_ros.tuning.specs import parse_tuned_param

CONFIG = Path(__file__).resolve().parents[2] / 'config'
BUMP = CONFIG / 'quarter_car_bump.yaml'
PARAMS = (
    parse_tuned_param('controller:skyhook_gain_n_s_per_m=0:6000'),
    parse_tuned_param('quarter_car_plant:damping_n_s_per_m=200:3000'),
)
TUNED = (2456.123456789, 1.0e-05 + 987.0)

#: The same parameters set under other keys than /**/<node>: a root-relative node key, a node
#: parameter under /**, and a later /**/controller section that does not set the gain.
OTHER_KEYS = """
/**:
  ros__parameters:
    duration_s: 1.0
    damping_n_s_per_m: 1500.0
controller:
  ros__parameters:
    type: skyhook
    skyhook_gain_n_s_per_m: 1000.0
/**/controller:
  ros__parameters:
    hybrid_alpha: 0.3
"""

#: Neither parameter set: the overlay adds /**/<node> sections.
UNSET = """
/**:
  ros__parameters:
    duration_s: 1.0
"""


def rcl_value(files: list[Path], node: str, name: str) -> object:
    """The value rcl gives the node ``/<node>`` for ``name`` from these params files, in order.

    rcl keeps one section per key in the order the keys were first met; a later file's known key
    changes that section in place; a node then applies every matching section in that order, so
    the last one that sets ``name`` wins (docs/scenarios.md).
    """
    sections: dict[str, dict[str, object]] = {}
    for path in files:
        for key, params in read_sections(path):
            sections.setdefault(key, {}).update(params)
    value = None
    for key, params in sections.items():
        if pattern_matches(key, f'/{node}') and name in params:
            value = params[name]
    return value


@pytest.fixture
def roads(tmp_path: Path) -> dict[str, Path]:
    other, unset = tmp_path / 'other_keys.yaml', tmp_path / 'unset.yaml'
    other.write_text(OTHER_KEYS)
    unset.write_text(UNSET)
    return {'bump': BUMP, 'other': other, 'unset': unset}


def test_each_value_goes_under_the_key_that_sets_it_last(roads: dict[str, Path]) -> None:
    assert section_key(roads['bump'], 'controller', 'skyhook_gain_n_s_per_m') == '/**/controller'
    assert section_key(roads['other'], 'controller', 'skyhook_gain_n_s_per_m') == 'controller'
    assert section_key(roads['other'], 'quarter_car_plant', 'damping_n_s_per_m') == '/**'
    assert section_key(roads['unset'], 'controller', 'skyhook_gain_n_s_per_m') == '/**/controller'
    # Roads that use different keys: every key is written.
    problem = TuningProblem(roads=(roads['bump'], roads['other']), params=PARAMS)
    assert overlay_sections(problem, TUNED) == {
        '/**/controller': {'skyhook_gain_n_s_per_m': TUNED[0]},
        '/**/quarter_car_plant': {'damping_n_s_per_m': TUNED[1]},
        'controller': {'skyhook_gain_n_s_per_m': TUNED[0]},
        '/**': {'damping_n_s_per_m': TUNED[1]},
    }


@pytest.mark.parametrize('road', ['bump', 'other', 'unset'])
def test_the_overlay_gives_the_tuned_values_offline_and_by_rcl_rule(
    roads: dict[str, Path], road: str, tmp_path: Path
) -> None:
    problem = TuningProblem(roads=(roads[road],), params=PARAMS)
    overlay = tmp_path / 'tuned.yaml'
    overlay.write_text(overlay_text(problem, TUNED, ['tuned', '', 'by a test']))
    assert overlay.read_text().startswith('# tuned\n#\n# by a test\n')
    scenario = load_scenario([roads[road], overlay], node_params=NODE_PARAMS)
    assert scenario.warnings == ()
    for p, value in zip(PARAMS, TUNED):
        assert scenario.values[p.node][p.name] == value
        assert type(scenario.values[p.node][p.name]) is float
        assert rcl_value([roads[road], overlay], p.node, p.name) == value
    # Only the tuned parameters.
    sections = read_sections(overlay)
    assert sorted(n for _, params in sections for n in params) == sorted(p.name for p in PARAMS)


def test_suspension_sim_runs_the_overlay(
    roads: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    problem = TuningProblem(roads=(roads['other'],), params=PARAMS)
    overlay = tmp_path / 'tuned.yaml'
    overlay.write_text(overlay_text(problem, TUNED, []))
    assert sim_main([str(roads['other']), str(overlay), '--json']) == 0
    got = json.loads(capsys.readouterr().out)['metrics']
    tuned = load_scenario(roads['other'], overrides=problem.tuned_overrides(TUNED))
    assert got == pytest.approx(ride_metrics(simulate(tuned)), nan_ok=True)
