"""The unit of work of a study: :func:`evaluate_chunk`, a chunk of variants, pure data in and out.

This is the function shipped to the workers, a local process pool's or a Dask cluster's. In: one
:class:`VariantTask` per variant (its scenario file as an absolute path and its overrides) and
the metric keys; out: one :class:`VariantOutcome` per variant (ok, or the error text of a
variant that could not be loaded, diverged or could not be measured, and its metrics). A
variant that fails fails alone: its outcome says why and the others run on.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from suspension_ros.core.batch import simulate_batch_outcomes
from suspension_ros.core.batch.errors import VariantDivergenceError
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import Scenario, load_scenario
from suspension_ros.metrics.registry import MetricValue
from suspension_ros.metrics.ride import full_metrics
from suspension_ros.node_params import NODE_PARAMS


@dataclass(frozen=True)
class VariantTask:
    """What a worker needs to run one variant.

    Attributes
    ----------
    index : int
        The variant's row in the table.
    scenario_path : str
        Absolute path of its scenario file (a worker on another machine reads the same path).
    overrides : tuple of str
        ``[node:]name:=value`` overrides applied after the file, in order.
    """

    index: int
    scenario_path: str
    overrides: tuple[str, ...]


@dataclass(frozen=True)
class VariantOutcome:
    """What came of one variant.

    Attributes
    ----------
    index : int
        The variant's row in the table.
    ok : bool
        Whether it ran and was measured.
    error : str
        Why not (one line), empty when ``ok``.
    metrics : dict of str to float, int or str
        The requested metrics ``full_metrics`` reported (empty when not ``ok``); plain Python
        numbers, so that a table written from them is the same whichever worker ran them.
    """

    index: int
    ok: bool
    error: str = ''
    metrics: dict[str, MetricValue] = field(default_factory=dict)


def _plain(value: MetricValue | np.generic) -> MetricValue:
    """A metric value as a plain ``int``, ``float`` or ``str`` (numpy scalars converted)."""
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, int, np.integer)):
        return int(value)
    return float(value)


def _error_text(exc: BaseException) -> str:
    """One line: the message of our own errors, ``Type: message`` of anything else."""
    text = str(exc) if isinstance(exc, SuspensionError) else f'{type(exc).__name__}: {exc}'
    return ' '.join(text.split())


def load_variant(task: VariantTask) -> Scenario:
    """The variant's scenario, loaded and validated as ``suspension-sim`` loads one."""
    return load_scenario(
        task.scenario_path, overrides=task.overrides, allow_empty=False, node_params=NODE_PARAMS
    )


def simulate_variants(
    scenarios: Sequence[Scenario], duration_s: float | None = None
) -> list[RunRecord | Exception]:
    """Run every scenario offline: its record, or the error that stopped it, in order.

    The one place a study simulates: :func:`~suspension_ros.core.batch.simulate_batch_outcomes`,
    vectorised over the variants (records equal to ``simulate``'s to round-off; docs/batch.md),
    where a failing variant gives its own error in its place. An error the batch does not
    attribute to one variant sends the chunk through ``simulate`` one by one, so that the
    variant that caused it fails alone.
    """
    try:
        outcomes = simulate_batch_outcomes(scenarios, duration_s)
    except Exception:  # noqa: BLE001 - found again below, variant by variant
        pass
    else:
        # A row names its scenario, not its place in a chunk: simulate's own error.
        return [o.cause if isinstance(o, VariantDivergenceError) else o for o in outcomes]
    out: list[RunRecord | Exception] = []
    for scenario in scenarios:
        try:
            out.append(simulate(scenario, duration_s))
        except Exception as exc:  # noqa: BLE001 - a failing variant fails alone, named in its row
            out.append(exc)
    return out


def measure(record: RunRecord, metric_keys: Sequence[str]) -> dict[str, MetricValue]:
    """The requested metrics of one record (:func:`full_metrics`), those it reports, in order."""
    everything = full_metrics(record)
    return {key: _plain(everything[key]) for key in metric_keys if key in everything}


def evaluate_chunk(
    tasks: Sequence[VariantTask], metric_keys: Sequence[str], duration_s: float | None = None
) -> list[VariantOutcome]:
    """Load, simulate and measure a chunk of variants; one outcome per task, in task order.

    Parameters
    ----------
    tasks : sequence of VariantTask
        The variants (any number; the caller sizes chunks).
    metric_keys : sequence of str
        Metric registry keys to report (those ``full_metrics`` gives for a variant; the
        consumption of an actuator without a flow is left out).
    duration_s : float, optional
        Simulated seconds of every variant (default: each scenario's ``duration_s``).

    Returns
    -------
    list of VariantOutcome
        ``ok`` with the metrics, or not ``ok`` with one line saying why: the scenario or an
        override refused (the ``suspension-sim`` message), the run diverged (step, time,
        variable), or the record could not be measured.
    """
    outcomes: dict[int, VariantOutcome] = {}
    loaded: list[tuple[VariantTask, Scenario]] = []
    for task in tasks:
        try:
            loaded.append((task, load_variant(task)))
        except Exception as exc:  # noqa: BLE001 - a failing variant fails alone
            outcomes[task.index] = VariantOutcome(task.index, False, _error_text(exc))
    records = simulate_variants([scenario for _, scenario in loaded], duration_s)
    for (task, _), record in zip(loaded, records):
        if isinstance(record, Exception):
            outcomes[task.index] = VariantOutcome(task.index, False, _error_text(record))
            continue
        try:
            metrics = measure(record, metric_keys)
        except Exception as exc:  # noqa: BLE001 - e.g. a record too short for full_metrics
            outcomes[task.index] = VariantOutcome(
                task.index, False, f'metrics: {_error_text(exc)}'
            )
            continue
        outcomes[task.index] = VariantOutcome(task.index, True, '', metrics)
    return [outcomes[task.index] for task in tasks]
