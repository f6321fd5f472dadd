"""A whole study: check its scenario files, make its variants, run them, pair the outcomes.

What ``suspension-study`` does between parsing its arguments and writing its files, for any
caller: :func:`check_scenarios` refuses what cannot run before anything is shipped,
:func:`run_study` runs every variant where it is asked to and returns the rows.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from suspension_ros.core.errors import ParameterError
from suspension_ros.core.scenario import Scenario, load_scenario
from suspension_ros.core.vehicle_scenario import is_vehicle_scenario
from suspension_ros.node_params import NODE_PARAMS
from suspension_ros.studies.evaluate import VariantOutcome, VariantTask
from suspension_ros.studies.execution import Execution, Progress, run_dask, run_local
from suspension_ros.studies.spec import SpecError
from suspension_ros.studies.table import StudyRow, present_metrics, study_rows
from suspension_ros.studies.variants import Study, Variant


@dataclass(frozen=True)
class StudyResult:
    """A study that ran: its variants' rows, the metrics they report, how it ran."""

    study: Study
    rows: list[StudyRow]
    metric_keys: tuple[str, ...]
    execution: Execution

    @property
    def failed(self) -> list[StudyRow]:
        """The rows of the variants that failed."""
        return [r for r in self.rows if not r.ok]


def check_scenarios(study: Study, duration_s: float | None = None) -> list[Scenario]:
    """Load every scenario file with the study's ``-p`` overrides, as ``suspension-sim`` would.

    Returns the loaded scenarios (their ``warnings`` are for the user).

    Raises
    ------
    SpecError
        A whole vehicle's scenario (a study runs quarter cars).
    ScenarioError, ParameterError
        A file or an override that ``suspension-sim`` refuses, with its message
        (:class:`~suspension_ros.core.scenario.EmptyScenarioError` for an empty file).
    ParameterError
        ``duration_s`` not positive or shorter than a scenario's time step.
    """
    loaded = []
    for path in study.scenarios:
        if is_vehicle_scenario(path):
            raise SpecError(
                f'{path}: a whole vehicle (full_car_plant section); a study runs quarter-car '
                'scenarios (e.g. config/quarter_car_bump.yaml); run a vehicle with suspension-sim'
            )
        scenario = load_scenario(
            path, overrides=study.base_overrides, allow_empty=False, node_params=NODE_PARAMS
        )
        if duration_s is not None and not duration_s >= scenario.shared.time_step_s:
            raise ParameterError(
                f'--duration {duration_s!r}: must be at least one time step of {path} '
                f'({scenario.shared.time_step_s} s)'
            )
        loaded.append(scenario)
    return loaded


def tasks_of(variants: Sequence[Variant]) -> list[VariantTask]:
    """The workers' tasks: each variant's scenario as an absolute path, and its overrides."""
    return [VariantTask(v.index, str(Path(v.scenario).resolve()), v.overrides) for v in variants]


def _as_given(outcome: VariantOutcome, task: VariantTask, variant: Variant) -> VariantOutcome:
    """The outcome with the scenario's path in its error as the user gave it, not absolute."""
    if outcome.ok or task.scenario_path == variant.scenario:
        return outcome
    # The workers load the absolute path; messages name the file as they loaded it.
    return dataclasses.replace(
        outcome, error=outcome.error.replace(task.scenario_path, variant.scenario)
    )


def run_study(
    study: Study,
    metric_keys: Sequence[str],
    duration_s: float | None = None,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    chunk_size: int | None = None,
    progress: Progress | None = None,
    connect_timeout_s: float = 10.0,
) -> StudyResult:
    """Run every variant of ``study``: on ``workers`` local processes, or at ``scheduler``.

    Parameters
    ----------
    study : Study
        The study (its scenario files checked with :func:`check_scenarios`).
    metric_keys : sequence of str
        Registry keys to report; the result keeps those some variant reports.
    duration_s : float, optional
        Simulated seconds of every variant (default: each scenario's ``duration_s``).
    workers : int
        Local processes (1: this process); ignored with ``scheduler``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``).
    chunk_size : int, optional
        Variants per chunk (default: about four chunks per worker).
    progress : callable, optional
        Called with (variants done, variants in all) after each chunk.
    connect_timeout_s : float
        Dask: how long to wait for the scheduler and for its first worker, s.

    Raises
    ------
    ExecutionError
        The variants could not be run there (no scheduler, no worker, a worker lost).
    """
    variants = study.variants()
    tasks = tasks_of(variants)
    if scheduler is not None:
        outcomes, execution = run_dask(
            tasks,
            metric_keys,
            duration_s,
            scheduler=scheduler,
            chunk_size=chunk_size,
            progress=progress,
            connect_timeout_s=connect_timeout_s,
        )
    else:
        outcomes, execution = run_local(
            tasks,
            metric_keys,
            duration_s,
            workers=workers,
            chunk_size=chunk_size,
            progress=progress,
        )
    rows = study_rows(variants, [_as_given(o, t, v) for o, t, v in zip(outcomes, tasks, variants)])
    return StudyResult(study, rows, present_metrics(rows, metric_keys), execution)
