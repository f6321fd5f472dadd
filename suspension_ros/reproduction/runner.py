"""How a reproduction runs a scenario: the offline loop, or the node graph in lock-step.

Both take a scenario file of the package's ``config/`` (looked up where the package is
installed, :func:`~suspension_ros.launching.share.config_path`), optionally a params-file overlay
of ``config/`` read after it (a tuned overlay of ``suspension-tune``), and ``node:name:=value``
overrides, and return a :class:`RunRecord`, so a seed module does not know which one ran its
experiment. Offline, the overlay is the second file of
:func:`~suspension_ros.core.scenario.load_scenario` (``suspension-sim SCENARIO OVERLAY -p ...``);
through the graph it is the launch file's ``params_overlay``, a second params file every node
reads after the scenario.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import Scenario, load_scenario, scenario_to_yaml
from suspension_ros.launching.share import config_path
from suspension_ros.node_params import NODE_PARAMS

__all__ = ['GraphRunner', 'OfflineRunner', 'Runner', 'RunLog']


@dataclass
class RunLog:
    """One run: label, scenario file, overrides; for a graph run its agreement with offline."""

    label: str
    scenario: str
    overrides: tuple[str, ...]
    #: Largest |z_s(graph) - z_s(offline)| over the run, m (graph runs only).
    graph_offline_max_diff_m: float | None = None
    #: Rows of the graph's bag and of the offline record (graph runs only).
    rows: tuple[int, int] | None = None
    #: The params-file overlay read after the scenario (``config/<name>``), if any.
    overlay: str | None = None

    def describe(self) -> str:
        """One line: ``label: file [overlay] -p override ...`` (suspension-sim's arguments)."""
        files = self.scenario + (f' {self.overlay}' if self.overlay else '')
        ps = ''.join(f' -p {o}' for o in self.overrides)
        return f'{self.label}: {files}{ps}'


class Runner(Protocol):
    """Runs one scenario with overrides and returns its record."""

    mode: str
    log: list[RunLog]

    def record(
        self, scenario: str, overrides: Sequence[str], label: str, overlay: str | None = None
    ) -> RunRecord:
        """Run ``config/<scenario>``, then ``config/<overlay>`` if given, with ``overrides``.

        ``overrides`` are ``[node:]name:=value`` items applied after both files.
        """
        ...


def _load(scenario: str, overrides: Sequence[str], overlay: str | None = None) -> Scenario:
    files = [config_path(scenario)] + ([config_path(overlay)] if overlay else [])
    loaded = load_scenario(files, overrides=list(overrides), node_params=NODE_PARAMS)
    for warning in loaded.warnings:
        print(f'warning: {warning}', file=sys.stderr)
    return loaded


def _config(name: str | None) -> str | None:
    return None if name is None else f'config/{name}'


@dataclass
class OfflineRunner:
    """The offline loop (:func:`simulate`), no ROS."""

    mode: str = 'offline'
    log: list[RunLog] = field(default_factory=list)

    def record(
        self, scenario: str, overrides: Sequence[str], label: str, overlay: str | None = None
    ) -> RunRecord:
        """Simulate ``config/<scenario>`` [+ ``config/<overlay>``] with ``overrides``."""
        self.log.append(
            RunLog(label, f'config/{scenario}', tuple(overrides), overlay=_config(overlay))
        )
        return simulate(_load(scenario, overrides, overlay))


def _slug(label: str) -> str:
    return re.sub(r'[^A-Za-z0-9_.-]+', '_', label).strip('_') or 'run'


@dataclass
class GraphRunner:
    """The five-process node graph in lock-step, started from the launch file.

    The effective parameters (file plus overrides) are written as one params file per run under
    ``out_dir``, so the nodes read exactly what the offline loop reads; an overlay is passed as
    the launch file's ``params_overlay``, the second params file every node reads (so the graph
    runs the overlay file itself, as a user would). The bag is read back with
    :func:`read_run_bag`. Each run is also simulated offline and the largest body-displacement
    difference is kept in the log (the two must agree to round-off).
    """

    out_dir: Path
    mode: str = 'graph'
    log: list[RunLog] = field(default_factory=list)

    def record(
        self, scenario: str, overrides: Sequence[str], label: str, overlay: str | None = None
    ) -> RunRecord:
        """Run ``config/<scenario>`` [+ ``config/<overlay>``] with ``overrides`` through the graph.

        Returns the bag as read.

        Raises
        ------
        SuspensionError
            An override sets a parameter the overlay sets too: offline the override comes after
            the overlay, through the graph before it, so the two runs would differ.
        """
        # Imported here: the offline path must not need the launcher or a bag reader.
        from suspension_ros.bags import read_run_bag
        from suspension_ros.launching.graph_run import run_launch_file

        loaded = _load(scenario, overrides, overlay)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        stem = _slug(f'{len(self.log):02d}_{label}')
        params = self.out_dir / f'{stem}.yaml'
        arguments: dict[str, str] = {}
        if overlay is None:
            params.write_text(scenario_to_yaml(loaded))
        else:
            params.write_text(scenario_to_yaml(_load(scenario, overrides)))
            overlay_file = config_path(overlay)
            _check_overlay_order(params, overlay_file, loaded, overrides)
            arguments['params_overlay'] = str(overlay_file.resolve())
        bag = self.out_dir / stem
        # The controller type is passed explicitly (the same value as in the files): the launch
        # file's controller:= argument then sets it, as it does for the demo.
        run_launch_file(
            self.out_dir / f'{stem}.log',
            scenario=str(params.resolve()),
            controller=loaded.controller.type,
            bag=str(bag.resolve()),
            **arguments,
        )
        graph = read_run_bag(bag)
        offline = simulate(loaded)
        n = min(len(graph), len(offline))
        diff = (
            float(np.max(np.abs(graph.sprung_position_m[:n] - offline.sprung_position_m[:n])))
            if n
            else float('nan')
        )
        self.log.append(
            RunLog(
                label,
                f'config/{scenario}',
                tuple(overrides),
                diff,
                (len(graph), len(offline)),
                _config(overlay),
            )
        )
        return graph


def _check_overlay_order(
    params: Path, overlay: Path, expected: Scenario, overrides: Sequence[str]
) -> None:
    """Raise unless the graph's files (``params``, then ``overlay``) give ``expected``'s values.

    ``params`` holds the scenario with the overrides; the nodes read the overlay after it, so an
    override of a parameter the overlay sets would lose there and win offline.
    """
    graph = load_scenario([params, overlay], node_params=NODE_PARAMS).values
    differ = sorted(
        f'{node}:{name}'
        for node, values in expected.values.items()
        for name, value in values.items()
        if graph[node][name] != value
    )
    if differ:
        raise SuspensionError(
            f'{overlay}: the overrides {" ".join(overrides)} set {", ".join(differ)}, which the '
            'overlay sets too; the graph reads the overlay after them: leave them out or put '
            'them in the overlay'
        )
