"""The ROS-free packages never import rclpy: offline simulation and bag analysis work without ROS.

Checked twice: dynamically (a clean interpreter imports every module and rclpy must not be loaded
afterwards, which also catches indirect imports through third-party code) and statically (no
source file of those packages names rclpy in an import, which also catches imports inside
functions that the first check never runs).
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import suspension_ros

#: Packages and modules that must stay importable without ROS.
ROS_FREE = (
    'suspension_ros.core',
    'suspension_ros.contract',
    'suspension_ros.node_params',
    'suspension_ros.timing_record',
    'suspension_ros.cdr',
    'suspension_ros.metrics',
    'suspension_ros.analysis',
    'suspension_ros.bags',
    'suspension_ros.analysis',
    # Parameter studies: their workers (local processes, Dask) need no ROS either.
    'suspension_ros.studies',
    'suspension_ros.tuning',
)

#: Rank of each part of the package: a module imports its own part or parts of lower rank only
#: (core < contract < bags, metrics < analysis < nodes, launching
#: < reproduction, benchmarking, studies, tuning < cli).
LAYERS = {
    'core': 0,
    'contract': 1,
    'node_params': 1,
    'timing_record': 1,
    'cdr': 1,
    'bags': 2,
    'metrics': 2,
    'analysis': 3,
    'nodes': 4,
    'launching': 4,
    'reproduction': 5,
    'benchmarking': 5,
    'studies': 5,
    'tuning': 5,
    'cli': 6,
}

#: The only modules at the top of core/: what every model and the offline loop share. Roads,
#: plant, actuators, controllers and elements are subpackages; analysis lives above core.
CORE_TOP_MODULES = {
    'closed_loop',
    'errors',
    'failsafe',
    'health',
    'names',
    'parameters',
    'run_record',
    'scenario',
    'units',
    # The whole vehicle's loader sits beside scenario.py, whose loads it combines: it reads the
    # sections of every node (plant, roads, actuators, controllers): no model subpackage owns it.
    'vehicle_scenario',
    # The offline vehicle loop, beside the quarter car's closed_loop: it wires every subpackage.
    'vehicle_loop',
}

PACKAGE_DIR = Path(suspension_ros.__file__).parent

CHILD = """
import importlib, pkgutil, sys
names = []
for root in sys.argv[1:]:
    module = importlib.import_module(root)
    names.append(root)
    if hasattr(module, '__path__'):
        for info in pkgutil.walk_packages(module.__path__, root + '.'):
            importlib.import_module(info.name)
            names.append(info.name)
print('\\n'.join(names))
loaded = sorted(m for m in sys.modules if m == 'rclpy' or m.startswith('rclpy.'))
sys.exit(f'rclpy loaded: {loaded}' if loaded else 0)
"""


def test_clean_interpreter_imports_everything_without_rclpy() -> None:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    result = subprocess.run(
        [sys.executable, '-I', '-c', CHILD, *ROS_FREE],
        capture_output=True,
        text=True,
        env=env,
        cwd=PACKAGE_DIR.parent,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    imported = set(result.stdout.split())
    # The walk reached the modules (a silent no-op walk would prove nothing).
    for name in (
        'suspension_ros.core.closed_loop',
        'suspension_ros.metrics.ride',
        'suspension_ros.analysis.streaming',
        'suspension_ros.bags.reader',
        'suspension_ros.analysis',
        'suspension_ros.tuning.optimise',
    ):
        assert name in imported


def _source_files() -> list[Path]:
    files = []
    for name in ROS_FREE:
        path = PACKAGE_DIR.joinpath(*name.split('.')[1:])
        files.extend(sorted(path.rglob('*.py')) if path.is_dir() else [path.with_suffix('.py')])
    return files


def _imports_rclpy(tree: ast.AST) -> list[int]:
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names = [node.module or '']
        else:
            continue
        if any(n == 'rclpy' or n.startswith('rclpy.') for n in names):
            lines.append(node.lineno)
    return lines


def test_no_source_file_imports_rclpy() -> None:
    files = _source_files()
    assert PACKAGE_DIR / 'contract.py' in files and PACKAGE_DIR / 'bags' / 'reader.py' in files
    offenders = {
        str(path.relative_to(PACKAGE_DIR.parent)): lines
        for path in files
        if (lines := _imports_rclpy(ast.parse(path.read_text(), filename=str(path))))
    }
    assert not offenders, f'rclpy imported in ROS-free code (file: lines): {offenders}'


def test_static_check_detects_an_import() -> None:
    assert _imports_rclpy(ast.parse('def f():\n    from rclpy.node import Node\n')) == [2]
    assert _imports_rclpy(ast.parse('import numpy, rclpy\n')) == [1]
    assert _imports_rclpy(ast.parse('import rclpyx\n')) == []


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE_DIR.parent).with_suffix('').parts)
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


def _runtime_imports(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, imported module or ``module.name``) of every import outside ``if TYPE_CHECKING``."""
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and 'TYPE_CHECKING' in ast.unparse(node.test):
            skip.update(id(n) for n in ast.walk(node))
    found = []
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found += [(node.lineno, f'{node.module}.{a.name}') for a in node.names]
    return found


def _package_graph() -> dict[str, set[str]]:
    """Map each module to the modules of the package it imports.

    ``from pkg import name`` counts as an import of ``pkg.name`` when that is a module, else of
    ``pkg``.
    """
    modules = {_module_name(p): p for p in PACKAGE_DIR.rglob('*.py')}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        targets = set()
        for _, imported in _runtime_imports(ast.parse(path.read_text(), filename=str(path))):
            if not imported.startswith('suspension_ros'):
                continue
            if imported not in modules:
                imported = imported.rpartition('.')[0]
            if imported in modules and imported != name:
                targets.add(imported)
        graph[name] = targets
    return graph


def _part(module: str) -> str:
    return module.split('.')[1] if '.' in module else ''


def test_every_import_goes_down_the_layers() -> None:
    graph = _package_graph()
    parts = {_part(m) for m in graph} - {''}
    assert parts == set(LAYERS), (
        f'parts without a layer or layers without a part: {parts ^ set(LAYERS)}'
    )
    upward = sorted(
        f'{module} imports {target}'
        for module, targets in graph.items()
        for target in targets
        if _part(module)
        and _part(target)
        and _part(target) != _part(module)
        and LAYERS[_part(target)] >= LAYERS[_part(module)]
    )
    assert not upward, 'imports that do not go down the layers:\n' + '\n'.join(upward)


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_no_import_cycle_between_modules() -> None:
    cycles = _cycles(_package_graph())
    assert not cycles, f'modules that import each other (directly or around a loop): {cycles}'


def test_cycle_check_finds_a_cycle() -> None:
    assert _cycles({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': {'a'}}) == [['a', 'b', 'c']]
    assert _cycles({'a': {'b'}, 'b': set()}) == []


def test_core_top_level_holds_only_shared_modules() -> None:
    core = PACKAGE_DIR / 'core'
    loose = {p.stem for p in core.glob('*.py')} - {'__init__'}
    assert loose <= CORE_TOP_MODULES, (
        f'modules at the top of core/ that belong in a subpackage: {loose - CORE_TOP_MODULES}'
    )
    subpackages = {p.parent.name for p in core.glob('*/__init__.py')}
    assert {'plant', 'roads', 'actuators', 'controllers', 'elements'} <= subpackages
    for sub in ('plant', 'roads', 'actuators', 'controllers'):
        assert (core / sub / 'params.py').is_file() and (core / sub / 'factory.py').is_file(), sub


def test_params_modules_import_no_model_of_their_subpackage() -> None:
    """A subpackage's params.py is a leaf within it: its models import it, never the reverse."""
    graph = _package_graph()
    for sub in ('plant', 'roads', 'actuators', 'controllers'):
        own = f'suspension_ros.core.{sub}.'
        targets = graph[f'{own}params']
        assert not {t for t in targets if t.startswith(own)}, (sub, targets)
