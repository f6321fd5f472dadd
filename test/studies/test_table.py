"""The study table: columns, exact cells, failed rows."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from suspension_ros.studies.evaluate import VariantOutcome
from suspension_ros.studies.table import (
    columns,
    format_cell,
    present_metrics,
    study_rows,
    write_csv,
)
from suspension_ros.studies.variants import Variant


def _variants() -> list[Variant]:
    return [
        Variant(i, 'config/x.yaml', 'x', i % 2, (('controller:type', t), ('damping', d)), ())
        for i, (t, d) in enumerate([('passive', 1000.0), ('skyhook', 1e-05)])
    ]


def _outcomes() -> list[VariantOutcome]:
    return [
        VariantOutcome(0, True, '', {'wk_rms_m_s2': 0.1 + 0.2, 'lift_off_count': 3}),
        VariantOutcome(1, False, 'x.yaml: the run diverged at step 5 (t = 0.005 s)'),
    ]


def test_cells_read_back_exactly() -> None:
    assert float(format_cell(0.1 + 0.2)) == 0.1 + 0.2
    assert format_cell(0.1 + 0.2) == '0.30000000000000004'
    assert math.isnan(float(format_cell(math.nan)))
    assert format_cell(True) == 'true' and format_cell(None) == '' and format_cell(7) == '7'
    assert format_cell('skyhook') == 'skyhook'


def test_csv_has_one_row_per_variant_and_empty_metrics_where_it_failed(tmp_path: Path) -> None:
    rows = study_rows(_variants(), _outcomes())
    keys = present_metrics(rows, ('wk_rms_m_s2', 'air_consumed_kg', 'lift_off_count'))
    assert keys == ('wk_rms_m_s2', 'lift_off_count')
    header = columns(('controller:type', 'damping'), keys)
    path = tmp_path / 'study.csv'
    write_csv(path, rows, header)
    with path.open(newline='') as fh:
        reader = csv.DictReader(fh)
        assert tuple(reader.fieldnames or ()) == (
            'variant',
            'road',
            'scenario',
            'draw',
            'controller:type',
            'damping',
            'status',
            'error',
            'wk_rms_m_s2',
            'lift_off_count',
        )
        ok, failed = list(reader)
    assert ok['status'] == 'ok' and ok['error'] == '' and ok['controller:type'] == 'passive'
    assert float(ok['wk_rms_m_s2']) == 0.1 + 0.2 and ok['lift_off_count'] == '3'
    assert failed['status'] == 'failed' and 'diverged at step 5' in failed['error']
    assert failed['wk_rms_m_s2'] == '' and float(failed['damping']) == 1e-05
    assert (ok['variant'], failed['variant'], failed['draw']) == ('0', '1', '1')
