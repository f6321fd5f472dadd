"""The tuned parameters as a params-file overlay that the node graph and suspension-sim take.

An overlay is a ROS 2 params file given after the scenario (``suspension-sim ROAD tuned.yaml``,
``suspension-launch ... params_overlay:=tuned.yaml``, ``--params-file ROAD --params-file
tuned.yaml``). Offline, sections apply in file order and the later file wins. rcl applies a
node's sections in the order it first met their keys, and a later file changes a known section
in place (docs/scenarios.md): an overlay's value wins only under the key the scenario last set
it under, or under a key the scenario does not have. So each tuned value is written under the
section key that sets it last in the road's file (``/**/controller`` in ours), or
``/**/<node>`` when the file does not set it; roads that use different keys get each key.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import yaml

from suspension_ros.core.scenario import pattern_matches, read_sections
from suspension_ros.tuning.problem import TuningProblem

__all__ = ['overlay_sections', 'overlay_text', 'section_key']


def section_key(path: Path, node: str, name: str) -> str:
    """The key to write ``node``'s ``name`` under in an overlay of the scenario ``path``.

    The last section of the file that matches the node in the root namespace and sets the
    parameter; ``/**/<node>`` if none does.
    """
    key = f'/**/{node}'
    for section, params in read_sections(path):
        if name in params and pattern_matches(section, f'/{node}'):
            key = section
    return key


def overlay_sections(problem: TuningProblem, x: Sequence[float]) -> dict[str, dict[str, float]]:
    """Section key -> {parameter: tuned value}, for every road's keys (in first-seen order)."""
    sections: dict[str, dict[str, float]] = {}
    for path in problem.roads:
        for p, value in zip(problem.params, x):
            sections.setdefault(section_key(path, p.node, p.name), {})[p.name] = float(value)
    return sections


def overlay_text(problem: TuningProblem, x: Sequence[float], header: Sequence[str]) -> str:
    """The overlay file's text: ``header`` as comment lines, then the sections.

    Floats are written as YAML floats with all their digits (``2456.123456789``, ``1.0e-05``),
    so the file gives the tuned values exactly and every one is a double to ROS 2.
    """
    doc = {
        key: {'ros__parameters': values} for key, values in overlay_sections(problem, x).items()
    }
    comments = ''.join(f'# {line}\n' if line else '#\n' for line in header)
    return comments + yaml.safe_dump(doc, sort_keys=False)
