"""The results of a study as a table: one row per variant, written as CSV.

Columns, in order: ``variant`` (row index), ``road`` (the scenario's short label), ``scenario``
(the file as given), ``draw`` (random draw index), one column per varied parameter
(``node:name`` as in an override, ``name`` for a shared one), ``status`` (``ok`` or
``failed``), ``error`` (why a variant failed, one line; empty when ok), then one column per
metric (registry keys, SI units in the names). A metric no variant reports (the air consumed of
an ideal actuator) has no column.

Cells: floats as ``repr`` (they read back as the same double; ``nan`` where a metric is
undefined), ints as digits, bools ``true``/``false``, text as it is; a failed variant's metric
cells are empty.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from suspension_ros.core.parameters import ParamValue
from suspension_ros.metrics.registry import MetricValue
from suspension_ros.studies.evaluate import VariantOutcome
from suspension_ros.studies.variants import Variant

#: The columns before the varied parameters, and the two after them.
LEAD_COLUMNS = ('variant', 'road', 'scenario', 'draw')
STATUS_COLUMNS = ('status', 'error')
OK, FAILED = 'ok', 'failed'

Cell = ParamValue | MetricValue | None


@dataclass(frozen=True)
class StudyRow:
    """One variant and what came of it."""

    variant: Variant
    outcome: VariantOutcome

    @property
    def ok(self) -> bool:
        """Whether the variant ran and was measured."""
        return self.outcome.ok

    def value(self, column: str) -> Cell:
        """The cell of ``column``: a lead or status column, a parameter or a metric (or None)."""
        v, o = self.variant, self.outcome
        lead: Mapping[str, Cell] = {
            'variant': v.index,
            'road': v.road,
            'scenario': v.scenario,
            'draw': v.draw,
            'status': OK if o.ok else FAILED,
            'error': o.error,
        }
        if column in lead:
            return lead[column]
        params = dict(v.values)
        if column in params:
            return params[column]
        return o.metrics.get(column)


def study_rows(variants: Sequence[Variant], outcomes: Sequence[VariantOutcome]) -> list[StudyRow]:
    """Pair each variant with its outcome (both in variant order)."""
    if [v.index for v in variants] != [o.index for o in outcomes]:
        raise ValueError('study_rows: variants and outcomes are not in the same order')
    return [StudyRow(v, o) for v, o in zip(variants, outcomes)]


def present_metrics(rows: Sequence[StudyRow], metric_keys: Sequence[str]) -> tuple[str, ...]:
    """The metric keys that at least one row reports, in the order asked."""
    return tuple(k for k in metric_keys if any(k in r.outcome.metrics for r in rows))


def columns(parameter_columns: Sequence[str], metric_keys: Sequence[str]) -> tuple[str, ...]:
    """Every column of the table, in order (module docstring)."""
    return (*LEAD_COLUMNS, *parameter_columns, *STATUS_COLUMNS, *metric_keys)


def format_cell(value: Cell) -> str:
    """A cell as text (module docstring): exact floats, ``true``/``false``, empty for None."""
    if value is None:
        return ''
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    return str(value)


def write_csv(path: Path, rows: Sequence[StudyRow], header: Sequence[str]) -> None:
    """Write ``rows`` as CSV with the columns ``header`` (:func:`columns`)."""
    with path.open('w', newline='', encoding='utf-8') as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for row in rows:
            writer.writerow([format_cell(row.value(c)) for c in header])
