"""The batch benchmark: its variants, subset, agreement, figures and report; no timed assertion."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from suspension_ros.benchmarking.batch import (
    DAMPING_RANGE_N_S_PER_M,
    SKYHOOK_RANGE_N_S_PER_M,
    batch_variants,
    format_report,
    reference_indices,
    summary,
    worst_difference,
    x_real_time,
)
from suspension_ros.cli import benchmark as cli
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import load_scenario

BUMP = Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml'


def test_variants_are_what_load_scenario_builds_from_the_overrides() -> None:
    variants = batch_variants(load_scenario(BUMP), 50)
    for i in (0, 7, 49):
        v = variants[i]
        loaded = load_scenario(
            BUMP,
            overrides=[
                'controller:type:=skyhook',
                f'quarter_car_plant:damping_n_s_per_m:={v.plant.damping_n_s_per_m!r}',
                f'controller:skyhook_gain_n_s_per_m:={v.controller.skyhook_gain_n_s_per_m!r}',
            ],
        )
        assert (v.plant, v.controller, v.actuator, v.road, v.shared) == (
            loaded.plant,
            loaded.controller,
            loaded.actuator,
            loaded.road,
            loaded.shared,
        )
        assert f'variant {i}:' in v.source


def test_variants_cover_both_ranges_evenly_and_repeatably() -> None:
    base = load_scenario(BUMP)
    variants = batch_variants(base, 400)
    damping = np.array([v.plant.damping_n_s_per_m for v in variants])
    gain = np.array([v.controller.skyhook_gain_n_s_per_m for v in variants])
    assert (
        DAMPING_RANGE_N_S_PER_M[0] <= damping.min() and damping.max() <= DAMPING_RANGE_N_S_PER_M[1]
    )
    assert SKYHOOK_RANGE_N_S_PER_M[0] <= gain.min() and gain.max() <= SKYHOOK_RANGE_N_S_PER_M[1]
    # Every tenth of each range holds about a tenth of the points (a low-discrepancy sequence).
    for values, (lo, hi) in ((damping, DAMPING_RANGE_N_S_PER_M), (gain, SKYHOOK_RANGE_N_S_PER_M)):
        counts = np.histogram(values, bins=10, range=(lo, hi))[0]
        assert counts.min() >= 35 and counts.max() <= 45
    assert [v.plant for v in batch_variants(base, 400)] == [v.plant for v in variants]


def test_reference_subset_is_spread_over_the_set() -> None:
    assert reference_indices(1000, 8) == [0, 143, 285, 428, 571, 714, 856, 999]
    assert reference_indices(3, 8) == [0, 1, 2]
    assert reference_indices(10, 1) == [0]


def _record(**channels: np.ndarray) -> RunRecord:
    rec = RunRecord.empty(4)
    for name, values in channels.items():
        setattr(rec, name, np.asarray(values, dtype=float))
    return rec


def test_worst_difference_is_relative_to_each_channels_scale() -> None:
    want = _record(sprung_position_m=[0.0, 0.1, -0.2, 0.0], command_n=[0.0, 1000.0, 0.0, 0.0])
    got = _record(sprung_position_m=[0.0, 0.1, -0.2002, 0.0], command_n=[0.0, 1000.5, 0.0, 0.0])
    worst, channel = worst_difference(got, want)
    assert channel == 'sprung_position_m' and worst == pytest.approx(0.0002 / 0.2)
    assert worst_difference(want, want) == (0.0, '')


RESULTS = {
    'variants': 1000,
    'duration_s': 10.0,
    'time_step_s': 0.001,
    'steps_per_variant': 10000,
    'reference_variants': list(range(8)),
    'one_by_one_wall_s': [2.0, 2.0],
    'batch_warm_up_wall_s': 2.5,
    'batch_wall_s': [1.25, 1.0],
    'agreement': {'worst_relative': 1e-14, 'channel': 'tire_force_n'},
}


def test_summary_scales_both_per_variant() -> None:
    assert x_real_time(8, 10.0, 2.0) == 40.0
    s = summary(RESULTS)
    assert s == {'one_by_one_x_real_time': 40.0, 'batch_x_real_time': 10000.0, 'ratio': 250.0}


def test_report_puts_the_ratio_before_the_absolute_figure() -> None:
    text = format_report(RESULTS, 'config/quarter_car_bump.yaml', markdown=True)
    header = next(line for line in text.splitlines() if line.startswith('| run'))
    assert header.index('ratio') < header.index('x real time')
    assert '| batch, run 2 | 250.0 | 10000 | 1000 | 1.000 |' in text
    assert 'target >= 10000 x real time in aggregate: met' in text
    assert '1e+07 variant-steps' in text


def test_report_says_which_path_ran() -> None:
    results = {
        **RESULTS,
        'batch_path': 'block kernel compiled by numba 0.68.1',
        'compiled_kernel': True,
        'kernel_load_s': 1.04,
        'auto_takes_kernel': False,
        'numpy_forms_wall_s': [2.0, 1.5],
    }
    text = format_report(results, 'config/quarter_car_bump.yaml', markdown=True)
    assert '| batch, run 2, compiled kernel | 250.0 | 10000 | 1000 | 1.000 |' in text
    assert '| batch, numpy forms, run 2 | 166.7 | 6667 | 1000 | 1.500 |' in text
    assert 'batch path: block kernel compiled by numba 0.68.1' in text
    assert 'first use in this process 1.04 s' in text and 'would not take it' in text
    assert 'against the numpy forms (best runs): 1.50 x' in text


def test_the_command_runs_a_small_batch(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ['--batch', '--scenario', str(BUMP), '--variants', '5', '--duration', '0.2']
    assert cli.main([*argv, '--reference-variants', '2', '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc['variants'] == 5 and doc['reference_variants'] == [0, 4]
    assert len(doc['batch_wall_s']) == 1 and doc['agreement']['worst_relative'] < 1e-9
    # Which path ran is said; with the kernel, the numpy forms ran too, as its reference.
    assert doc['batch_path']
    assert len(doc['numpy_forms_wall_s']) == (1 if doc['compiled_kernel'] else 0)
    assert cli.main([*argv, '--variants', '0']) == 2
