"""``suspension-benchmark --batch``: the batch simulation beside the one-by-one loop, as a ratio.

One invocation measures both, on the same machine minutes apart at most, because only their ratio
means much on a shared machine:

- **one by one**: :func:`~suspension_ros.core.closed_loop.simulate` on a subset of the variants
  (``--reference-variants``, spread over the set), before and after the batch; its aggregate
  rate is scaled per variant: (variants x duration) / wall time, in multiples of real time;
- **batch**: :func:`~suspension_ros.core.batch.simulate_batch` on all the variants
  (``--variants``, default 1000), once to warm up (its time is shown: the first run also pays
  for the first touch of the records' memory), then ``--repeat`` times, with the compiled block
  kernel (:mod:`~suspension_ros.core.batch.compiled`; its first use in the process, numba's
  import and load, is timed apart and not in any run) where numba is and
  ``SUSPENSION_ROS_NUMBA`` is not ``0``; then ``--repeat`` times with the numpy forms only,
  the reference of the kernel. The report says which ran.

The variants are the linear quarter car of the scenario (default ``config/quarter_car_bump.yaml``)
with the skyhook law, the passive damping and the skyhook gain spread over a range by a
deterministic low-discrepancy sequence (:func:`batch_variants`). The subset run one by one is
also the agreement check: every channel of its batch records against ``simulate``'s, the largest
difference relative to the channel's largest value is printed and must stay below
:data:`AGREEMENT_LIMIT` (exit status 1 otherwise). Nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from suspension_ros.benchmarking.tables import fmt, format_table
from suspension_ros.core.batch import compiled as batch_compiled
from suspension_ros.core.batch import simulate_batch
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.offline.compiled import kernel_choice
from suspension_ros.core.run_record import CHANNELS, RunRecord
from suspension_ros.core.scenario import Scenario, load_scenario
from suspension_ros.launching.share import config_path

DEFAULT_SCENARIO = 'quarter_car_bump.yaml'
DEFAULT_VARIANTS = 1000
DEFAULT_REFERENCE_VARIANTS = 8
#: Passive damping (N*s/m) and skyhook gain (N*s/m) ranges the variants cover.
DAMPING_RANGE_N_S_PER_M = (600.0, 3000.0)
SKYHOOK_RANGE_N_S_PER_M = (0.0, 4000.0)
#: Largest |batch - simulate| / max |simulate| of a channel accepted (round-off is ~1e-14).
AGREEMENT_LIMIT = 1e-9
#: The target: aggregate multiples of real time of the batch.
TARGET_X_REAL_TIME = 10_000.0
EXIT_FAILURE = 1
EXIT_USAGE = 2

#: The generalised golden ratio of the 2-D Kronecker sequence (R2): points spread evenly.
_PLASTIC = 1.32471795724474602596


def batch_variants(base: Scenario, count: int) -> list[Scenario]:
    """``count`` variants of ``base``: skyhook law, damping and skyhook gain varied.

    Variant i has ``damping_n_s_per_m`` and ``skyhook_gain_n_s_per_m`` at the point i of the R2
    sequence (``frac(0.5 + i / p)``, ``frac(0.5 + i / p^2)``, p the plastic number) mapped onto
    :data:`DAMPING_RANGE_N_S_PER_M` and :data:`SKYHOOK_RANGE_N_S_PER_M`: evenly spread, the same
    every run. The parameter groups are replaced as :func:`load_scenario` builds them from the
    overrides ``controller:type:=skyhook``, ``quarter_car_plant:damping_n_s_per_m:=...``,
    ``controller:skyhook_gain_n_s_per_m:=...`` (tested), without parsing the file a thousand
    times; the source names the variant's values.
    """
    lo_c, hi_c = DAMPING_RANGE_N_S_PER_M
    lo_g, hi_g = SKYHOOK_RANGE_N_S_PER_M
    variants = []
    for i in range(count):
        u = (0.5 + i / _PLASTIC) % 1.0
        v = (0.5 + i / _PLASTIC**2) % 1.0
        damping = round(lo_c + (hi_c - lo_c) * u, 3)
        gain = round(lo_g + (hi_g - lo_g) * v, 3)
        variants.append(
            replace(
                base,
                plant=replace(base.plant, damping_n_s_per_m=damping),
                controller=replace(base.controller, type='skyhook', skyhook_gain_n_s_per_m=gain),
                source=f'{base.source} [variant {i}: damping_n_s_per_m={damping}, '
                f'skyhook_gain_n_s_per_m={gain}]',
            )
        )
    return variants


def reference_indices(count: int, subset: int) -> list[int]:
    """``subset`` indices spread over ``range(count)`` (the variants run one by one)."""
    subset = max(1, min(subset, count))
    return sorted({round(k * (count - 1) / max(subset - 1, 1)) for k in range(subset)})


def worst_difference(got: RunRecord, want: RunRecord) -> tuple[float, str]:
    """Largest |got - want| / max |want| over the channels, and the channel it is in."""
    worst, where = 0.0, ''
    for name in CHANNELS:
        a, b = getattr(got, name), getattr(want, name)
        scale = float(np.max(np.abs(b)))
        d = float(np.max(np.abs(a - b)))
        rel = d / scale if scale > 0.0 else (math.inf if d > 0.0 else 0.0)
        if rel > worst:
            worst, where = rel, name
    return worst, where


def _one_by_one(variants: Sequence[Scenario], duration_s: float) -> tuple[float, list[RunRecord]]:
    t0 = time.perf_counter()
    records = [simulate(s, duration_s) for s in variants]
    return time.perf_counter() - t0, records


def _batch_runs(
    variants: Sequence[Scenario], duration_s: float, count: int, label: str
) -> tuple[list[float], list[RunRecord]]:
    runs: list[float] = []
    got: list[RunRecord] = []
    for k in range(count):
        got = []  # the previous run's records are freed before the next one runs
        t0 = time.perf_counter()
        got = simulate_batch(variants, duration_s)
        runs.append(time.perf_counter() - t0)
        print(
            f'[benchmark] batch ({label}) run {k + 1}/{count}: {runs[-1]:.3f} s', file=sys.stderr
        )
    return runs, got


def measure(
    variants: Sequence[Scenario], duration_s: float, reference_count: int, repeat: int
) -> dict[str, Any]:
    """Run the plan of the module docstring; the results as a dictionary (JSON-safe)."""
    picked = reference_indices(len(variants), reference_count)
    subset = [variants[i] for i in picked]
    steps = int(round(duration_s / variants[0].shared.time_step_s))
    t0 = time.perf_counter()
    kernel = batch_compiled.choice() != '0' and batch_compiled._compile() is not None
    load_s = time.perf_counter() - t0
    with kernel_choice('1' if kernel else '0'):
        path = batch_compiled.describe()
    before, want = _one_by_one(subset, duration_s)
    # The kernel for this group whatever auto would decide (the report says what it would).
    with kernel_choice('1' if kernel else '0'):
        runs, got = _batch_runs(variants, duration_s, repeat + 1, 'kernel' if kernel else 'numpy')
    numpy_runs: list[float] = []
    if kernel:
        with kernel_choice('0'):
            numpy_runs, _ = _batch_runs(variants, duration_s, repeat, 'numpy forms')
    after, _ = _one_by_one(subset, duration_s)
    differences = [worst_difference(got[i], w) for i, w in zip(picked, want)]
    worst, channel = max(differences)
    return {
        'variants': len(variants),
        'duration_s': duration_s,
        'time_step_s': variants[0].shared.time_step_s,
        'steps_per_variant': steps,
        'reference_variants': picked,
        'one_by_one_wall_s': [before, after],
        'batch_warm_up_wall_s': runs[0],
        'batch_wall_s': runs[1:],
        'batch_path': path,
        'compiled_kernel': kernel,
        'kernel_load_s': load_s if kernel else None,
        'auto_takes_kernel': kernel
        and batch_compiled.expected_saving_s(len(variants), steps) >= batch_compiled.LOAD_S,
        'numpy_forms_wall_s': numpy_runs,
        'agreement': {'worst_relative': worst, 'channel': channel},
    }


def x_real_time(variants: int, duration_s: float, wall_s: float) -> float:
    """Aggregate multiples of real time: simulated seconds of all variants per wall second."""
    return variants * duration_s / wall_s if wall_s > 0.0 else math.nan


def summary(results: dict[str, Any]) -> dict[str, float]:
    """The headline figures: aggregate x real time of both, and their ratio."""
    d = results['duration_s']
    ref = x_real_time(
        len(results['reference_variants']), d, statistics.mean(results['one_by_one_wall_s'])
    )
    batch = x_real_time(results['variants'], d, min(results['batch_wall_s']))
    return {'one_by_one_x_real_time': ref, 'batch_x_real_time': batch, 'ratio': batch / ref}


def format_report(results: dict[str, Any], source: str, markdown: bool) -> str:
    """The report: the comparison table (ratios first), the agreement, the target."""
    d, n = results['duration_s'], results['variants']
    m = len(results['reference_variants'])
    s = summary(results)
    ref = s['one_by_one_x_real_time']
    rows = []
    for label, wall in zip(('before', 'after'), results['one_by_one_wall_s']):
        xrt = x_real_time(m, d, wall)
        rows.append(
            [f'one by one (simulate), {label}', fmt(xrt / ref), fmt(xrt, 1), str(m), fmt(wall, 3)]
        )
    batch_rows = [('batch, warm-up (first run)', results['batch_warm_up_wall_s'])] + [
        (f'batch, run {k + 1}', w) for k, w in enumerate(results['batch_wall_s'])
    ]
    kernel = results.get('compiled_kernel', False)
    if kernel:
        batch_rows = [(f'{label}, compiled kernel', wall) for label, wall in batch_rows]
    batch_rows += [
        (f'batch, numpy forms, run {k + 1}', w)
        for k, w in enumerate(results.get('numpy_forms_wall_s', []))
    ]
    for label, wall in batch_rows:
        xrt = x_real_time(n, d, wall)
        rows.append([label, fmt(xrt / ref, 1), fmt(xrt, 0), str(n), fmt(wall, 3)])
    header = ['run', 'ratio to one by one', 'x real time (aggregate)', 'variants', 'wall s']
    agreement = results['agreement']
    met = s['batch_x_real_time'] >= TARGET_X_REAL_TIME
    lines = [
        f'batch simulation: {n} variants of {source} (skyhook; damping '
        f'{DAMPING_RANGE_N_S_PER_M[0]:g}-{DAMPING_RANGE_N_S_PER_M[1]:g} N*s/m, skyhook gain '
        f'{SKYHOOK_RANGE_N_S_PER_M[0]:g}-{SKYHOOK_RANGE_N_S_PER_M[1]:g} N*s/m), {d:g} s each at '
        f'dt = {results["time_step_s"] * 1e3:g} ms: {n * results["steps_per_variant"]:.3g} '
        'variant-steps',
        '',
        format_table(header, rows, markdown),
        '',
        f'ratio (best batch run / mean of the one-by-one runs): {s["ratio"]:.1f}',
        *_path_lines(results),
        f'agreement with simulate ({m} variants, every channel): largest |batch - simulate| / '
        f'max |simulate| = {agreement["worst_relative"]:.2g} ({agreement["channel"] or "-"}); '
        f'limit {AGREEMENT_LIMIT:g}',
        f'target >= {TARGET_X_REAL_TIME:g} x real time in aggregate: '
        + ('met' if met else 'missed')
        + f' ({s["batch_x_real_time"]:.0f}, {s["batch_x_real_time"] / TARGET_X_REAL_TIME:.2f} of '
        'it)',
    ]
    return '\n'.join(lines)


def _path_lines(results: dict[str, Any]) -> list[str]:
    """What ran in the batch runs: the kernel or the numpy forms, its load, auto's choice."""
    if 'batch_path' not in results:
        return []
    lines = [f'batch path: {results["batch_path"]}']
    numpy_runs = results.get('numpy_forms_wall_s', [])
    if results.get('compiled_kernel'):
        lines.append(
            f'compiled kernel: first use in this process {results["kernel_load_s"]:.2f} s (in no '
            'run); SUSPENSION_ROS_NUMBA=auto would '
            + ('' if results['auto_takes_kernel'] else 'not ')
            + 'take it for this batch in a fresh process'
        )
    if numpy_runs:
        speed_up = min(numpy_runs) / min(results['batch_wall_s'])
        lines.append(f'compiled kernel against the numpy forms (best runs): {speed_up:.2f} x')
    return lines


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The batch benchmark's options of ``suspension-benchmark`` (``--batch`` selects it)."""
    parser.add_argument(
        '--batch',
        action='store_true',
        help='benchmark the batch simulation (suspension_ros.core.batch) against simulate one '
        'by one, offline: no ROS, no processes (docs/benchmark.md#batch-simulation)',
    )
    parser.add_argument(
        '--variants',
        type=int,
        default=DEFAULT_VARIANTS,
        metavar='N',
        help=f'--batch: variants in the batch (default {DEFAULT_VARIANTS})',
    )
    parser.add_argument(
        '--reference-variants',
        type=int,
        default=DEFAULT_REFERENCE_VARIANTS,
        metavar='M',
        help='--batch: of them, run one by one as the reference and the agreement check '
        f'(default {DEFAULT_REFERENCE_VARIANTS})',
    )


def run(args: argparse.Namespace) -> int:
    """``suspension-benchmark --batch``: measure, print, exit status (1: disagreement)."""
    if args.variants < 1 or args.reference_variants < 1 or args.repeat < 1:
        print(
            'suspension-benchmark: --variants, --reference-variants and --repeat must be >= 1',
            file=sys.stderr,
        )
        return EXIT_USAGE
    if not args.duration > 0.0:
        print('suspension-benchmark: --duration must be > 0', file=sys.stderr)
        return EXIT_USAGE
    path: Path = args.scenario if args.scenario is not None else config_path(DEFAULT_SCENARIO)
    try:
        base = load_scenario(path)
        variants = batch_variants(base, args.variants)
        results = measure(variants, args.duration, args.reference_variants, args.repeat)
    except (SuspensionError, FileNotFoundError) as exc:
        print(f'suspension-benchmark: {exc}', file=sys.stderr)
        return EXIT_FAILURE
    results['scenario'] = str(path)
    results['summary'] = summary(results)
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        print(format_report(results, str(path), args.markdown))
    worst = results['agreement']['worst_relative']
    if not worst <= AGREEMENT_LIMIT:
        print(
            f'problem: the batch differs from simulate by {worst:.3g} of a channel '
            f'({results["agreement"]["channel"]}), above {AGREEMENT_LIMIT:g}',
            file=sys.stderr,
        )
        return EXIT_FAILURE
    return 0
