"""Evaluating a population of parameter vectors: one variant per vector per road, its metrics.

:class:`Evaluator` takes a population X of shape (S, N) (S parameter vectors of the N tuned
parameters), builds the S variants of every road, runs them and returns, for each vector and
road, the run's metrics (:class:`Outcome`). Runs are grouped per road, since the variants of one
road differ only in their parameters: each group goes to :func:`run_records` in one call, the
single place where the loop is run: the batch simulator
(:func:`~suspension_ros.core.batch.simulate_batch`), vectorised over the variants. With
``workers`` > 1 each road's group is split into one chunk per worker process, each chunk again
one :func:`run_records` call.

The metrics are :func:`~suspension_ros.metrics.ride.full_metrics` of the record (the registry's
keys), after the first ``settle_s`` seconds are left out, with the plant's bump stop clearances
when it has bump stops. A variant the models refuse (a cross-check) or whose run diverges gives
an :class:`Outcome` with the error instead of metrics: the optimiser treats it as infeasible, and
a batch that raises is rerun one scenario at a time so that only the bad variant is lost.

Every vector evaluated is kept (:attr:`Evaluator.history`, in order) and answered again from
memory: the global search asks for the same population's constraints and then its objective.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, replace
from types import TracebackType

import numpy as np

from suspension_ros.core.batch import simulate_batch
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.run_record import CHANNELS, RunRecord
from suspension_ros.core.scenario import Scenario
from suspension_ros.metrics.ride import full_metrics
from suspension_ros.tuning.problem import TuningProblem

__all__ = [
    'EvaluatedPoint',
    'Evaluator',
    'Outcome',
    'record_metrics',
    'run_outcomes',
    'run_records',
    'tail_record',
]


@dataclass(frozen=True)
class Outcome:
    """One run's result: its metrics (registry key -> value), or why there are none.

    Attributes
    ----------
    metrics : dict of str to float, or None
        The numeric entries of ``full_metrics`` (the comfort label left out); None on error.
    error : str or None
        Why the variant has no metrics (refused by the models, or its run diverged).
    """

    metrics: dict[str, float] | None
    error: str | None = None

    def value(self, key: str) -> float:
        """The metric ``key``; NaN when the run failed or the metric is absent."""
        if self.metrics is None:
            return math.nan
        return float(self.metrics.get(key, math.nan))


@dataclass(frozen=True)
class EvaluatedPoint:
    """A parameter vector x (N,) and its outcome on each road (R,)."""

    x: np.ndarray
    outcomes: tuple[Outcome, ...]


def run_records(scenarios: Sequence[Scenario], duration_s: float | None) -> list[RunRecord]:
    """Run every scenario of one road's batch; one record each, in order.

    The batch simulator (:func:`~suspension_ros.core.batch.simulate_batch`), vectorised over
    the variants, records equal to ``simulate``'s to round-off (docs/batch.md). ``duration_s``
    None: each scenario's own.

    Raises
    ------
    SuspensionError
        A run diverged (:class:`~suspension_ros.core.closed_loop.DivergenceError`) or a scenario
        cannot run.
    """
    return simulate_batch(scenarios, duration_s)


def tail_record(record: RunRecord, start_s: float) -> RunRecord:
    """The rows of ``record`` from time ``start_s`` on (the whole record for 0), a new record.

    Every channel and actuator channel is cut at the first row with ``time_s >= start_s``
    (within half a step); the static load, label and extras are kept.
    """
    if start_s <= 0.0:
        return record
    t = record.time_s
    half_step = 0.5 * float(t[1] - t[0]) if len(t) > 1 else 0.0
    k = int(np.searchsorted(t, start_s - half_step))
    cut = {name: getattr(record, name)[k:] for name in CHANNELS}
    return replace(
        record,
        **cut,
        extra=dict(record.extra),
        actuator_channels={n: v[k:] for n, v in record.actuator_channels.items()},
    )


def record_metrics(record: RunRecord, scenario: Scenario, settle_s: float) -> dict[str, float]:
    """``full_metrics`` of the record after ``settle_s`` s: the numeric entries only."""
    plant = scenario.plant
    clearances = (
        (plant.bump_stop_compression_clearance_m, plant.bump_stop_rebound_clearance_m)
        if plant.bump_stop
        else (None, None)
    )
    metrics = full_metrics(
        tail_record(record, settle_s),
        compression_clearance_m=clearances[0],
        rebound_clearance_m=clearances[1],
    )
    return {k: float(v) for k, v in metrics.items() if not isinstance(v, str)}


def run_outcomes(
    scenarios: Sequence[Scenario], duration_s: float | None, settle_s: float
) -> list[Outcome]:
    """Run one batch (:func:`run_records`) and take each record's metrics.

    A batch that raises is rerun one scenario at a time, so only the failing ones carry the
    error. Top-level, so that a worker process can run it.
    """
    try:
        records = run_records(scenarios, duration_s)
    except SuspensionError as exc:
        if len(scenarios) == 1:
            return [Outcome(None, str(exc))]
        return [o for s in scenarios for o in run_outcomes([s], duration_s, settle_s)]
    out = []
    for record, scenario in zip(records, scenarios):
        try:
            out.append(Outcome(record_metrics(record, scenario, settle_s)))
        except ValueError as exc:  # a record the metrics cannot take (non-finite, too short)
            out.append(Outcome(None, str(exc)))
    return out


def _chunks(n: int, parts: int) -> list[slice]:
    """``parts`` contiguous slices of nearly equal length covering range(n), none empty."""
    bounds = np.linspace(0, n, min(parts, n) + 1).round().astype(int)
    return [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]


class Evaluator:
    """Evaluates populations of parameter vectors on every road of a problem, with memory.

    Parameters
    ----------
    problem : TuningProblem
        The roads, parameters and run settings.
    workers : int
        Processes to run the simulations in; 1 runs them in this process.

    Use as a context manager when ``workers`` > 1 (the pool is shut down at exit).
    """

    def __init__(self, problem: TuningProblem, workers: int = 1) -> None:
        if workers < 1:
            raise ValueError(f'workers = {workers!r}: need at least 1')
        self.problem = problem
        self.workers = workers
        self._pool: Executor | None = None
        self._memory: dict[tuple[float, ...], tuple[Outcome, ...]] = {}
        #: Every distinct vector evaluated, in order.
        self.history: list[EvaluatedPoint] = []
        #: Runs simulated so far (variants times roads, failed ones included).
        self.simulations = 0

    def __enter__(self) -> 'Evaluator':
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Shut the worker pool down (if one was started)."""
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None

    def evaluate(self, population: np.ndarray) -> list[tuple[Outcome, ...]]:
        """The outcome on every road of each vector of ``population`` (S, N): S tuples of R.

        Vectors seen before are answered from memory; the new ones are run together.
        """
        population = np.atleast_2d(np.asarray(population, dtype=float))
        keys = [tuple(float(v) for v in x) for x in population]
        new = list(dict.fromkeys(k for k in keys if k not in self._memory))
        if new:
            for key, outcomes in zip(new, self._run_vectors(new)):
                self._memory[key] = outcomes
                self.history.append(EvaluatedPoint(np.array(key), outcomes))
        return [self._memory[k] for k in keys]

    def run_scenarios(self, per_road: Sequence[Sequence[Scenario]]) -> list[list[Outcome]]:
        """Run road r's scenarios ``per_road[r]`` (each list a batch); outcomes in the same shape.

        Not remembered: for the reference runs (starting point, passive).
        """
        return self._run(per_road)

    def _run_vectors(self, vectors: list[tuple[float, ...]]) -> list[tuple[Outcome, ...]]:
        problem = self.problem
        refused: dict[int, str] = {}
        per_road: list[list[Scenario]] = [[] for _ in problem.roads]
        where: list[list[int]] = [[] for _ in problem.roads]
        for i, x in enumerate(vectors):
            built = []
            for r in range(len(problem.roads)):
                try:
                    built.append(problem.scenario(r, x))
                except SuspensionError as exc:
                    refused[i] = str(exc)
                    break
            if i in refused:
                continue
            for r, scenario in enumerate(built):
                per_road[r].append(scenario)
                where[r].append(i)
        results = self._run(per_road)
        table: list[list[Outcome]] = [
            [Outcome(None, refused[i])] * len(problem.roads) if i in refused else []
            for i in range(len(vectors))
        ]
        for r, outcomes in enumerate(results):
            for i, outcome in zip(where[r], outcomes):
                table[i].append(outcome)
        return [tuple(row) for row in table]

    def _run(self, per_road: Sequence[Sequence[Scenario]]) -> list[list[Outcome]]:
        duration, settle = self.problem.duration_s, self.problem.settle_s
        self.simulations += sum(len(batch) for batch in per_road)
        if self.workers == 1:
            return [run_outcomes(batch, duration, settle) if batch else [] for batch in per_road]
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers)
        jobs = [
            (r, self._pool.submit(run_outcomes, list(batch[part]), duration, settle))
            for r, batch in enumerate(per_road)
            for part in _chunks(len(batch), self.workers)
        ]
        out: list[list[Outcome]] = [[] for _ in per_road]
        for r, job in jobs:
            out[r].extend(job.result())
        return out
