"""A node process imports what its node uses, and nothing of the offline tools.

Each node module is imported in a clean interpreter (the node executables import just that
module), and the modules it must not pull in are looked up in ``sys.modules``: the offline closed
loop and its fast path (the nodes only needed ``step_ns``, now in ``core/units.py``), scipy and
dask, and ``decimal`` except in the plants that build the affine RK4 step from it
(``core/plant/affine_rk4.py``). Every module avoided is import time, and objects on the heap,
before the loop starts (``docs/realtime.md``, "Start-up stalls").
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import suspension_ros

PACKAGE_PARENT = Path(suspension_ros.__file__).parent.parent

#: Never in a node process: the offline tools and the heavy optional libraries.
NEVER = (
    'suspension_ros.core.closed_loop',
    'suspension_ros.core.offline',
    'suspension_ros.core.batch',
    'suspension_ros.studies',
    'scipy',
    'dask',
)
#: The node modules whose step needs no decimal arithmetic.
WITHOUT_DECIMAL = (
    'actuator',
    'controller',
    'road_generator',
    'vehicle_controller',
    'full_car_plant',
    'bag_recorder',
    'bag_player',
)
#: The quarter-car plants build their affine RK4 step in decimals when they are constructed.
WITH_DECIMAL = ('quarter_car_plant', 'suspension_loop')

CHILD = """
import importlib, json, sys
importlib.import_module(sys.argv[1])
print(json.dumps(sorted(sys.modules)))
"""


def _modules_after_import(module: str) -> set[str]:
    result = subprocess.run(
        [sys.executable, '-c', CHILD, module],
        capture_output=True,
        text=True,
        cwd=PACKAGE_PARENT,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    modules = set(json.loads(result.stdout))
    assert module in modules and 'rclpy' in modules  # the import ran, with its node shell
    return modules


def _loaded(modules: set[str], names: tuple[str, ...]) -> list[str]:
    return sorted(m for m in modules for n in names if m == n or m.startswith(n + '.'))


@pytest.mark.parametrize('node', WITHOUT_DECIMAL + WITH_DECIMAL)
def test_a_node_module_imports_none_of_the_offline_tools(node: str) -> None:
    modules = _modules_after_import(f'suspension_ros.nodes.{node}')
    never = NEVER + (() if node in WITH_DECIMAL else ('decimal',))
    assert _loaded(modules, never) == []


@pytest.mark.parametrize('node', WITH_DECIMAL)
def test_the_quarter_car_plants_do_import_their_affine_step(node: str) -> None:
    # The other half of the check above: decimal is there where the plant needs it, so the
    # exception for these two is not a blanket one.
    modules = _modules_after_import(f'suspension_ros.nodes.{node}')
    assert {'decimal', 'suspension_ros.core.plant.affine_rk4'} <= modules
