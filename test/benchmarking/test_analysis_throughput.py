"""``suspension-benchmark --analysis``: its bag is write_run_bag's, its check of agreement bites.

No timing is asserted: the figures depend on the machine; only that each run is measured and
reported, and that the two analyses are compared.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from suspension_ros.bags import write_run_bag
from suspension_ros.benchmarking import analysis_throughput as at
from suspension_ros.cli import benchmark
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parents[2] / 'config' / at.DEFAULT_SCENARIO


def _messages(bag: Path) -> tuple[list[tuple[str, int, bytes]], dict[str, str]]:
    with AnyReader([bag]) as reader:
        custom = dict(reader.readers[0].storage.metadata.custom or {})
        return [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()], custom


def test_the_benchmark_bag_is_what_write_run_bag_writes(tmp_path: Path) -> None:
    bag, count = at.write_benchmark_bag(tmp_path / 'fast', SCENARIO, 0.3)
    assert count == 1500
    scenario = load_scenario(SCENARIO)
    record = simulate(scenario, 0.3)
    reference = write_run_bag(tmp_path / 'ref', record, gravity_m_s2=scenario.plant.gravity_m_s2)
    got, custom = _messages(bag)
    want, want_custom = _messages(reference)
    assert got == want and len(got) == 1500
    for key in ('suspension_ros.gravity_m_s2', 'suspension_ros.static_tire_load_n'):
        assert custom[key] == want_custom[key]


def _result(**metrics: object) -> dict:
    return {
        'metrics': {'a': 1.0, 'b': 'nan', 'c': 'label', **metrics},
        'loss': {'plant_state': {'count': 5}},
        'info': {'rows': 5},
        'notes': [],
    }


def test_agreement_is_round_off_only() -> None:
    ok, line = at.agreement(_result(), _result(a=1.0 + 1e-15))
    assert ok and 'agree: 3 metrics' in line
    ok, line = at.agreement(_result(), _result(a=1.0 + 1e-6))
    assert not ok and 'a: 1.0 and 1.000001' in line
    assert not at.agreement(_result(), _result(c='other'))[0]
    other = _result()
    other['loss'] = {'plant_state': {'count': 4}}
    assert not at.agreement(_result(), other)[0]
    other = _result()
    other['info'] = {'rows': 4}
    assert not at.agreement(_result(), other)[0]


def test_suspension_benchmark_analysis_writes_measures_and_compares(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = benchmark.main(
        ['--analysis', '--duration', '0.4', '--scenario', str(SCENARIO), '--out', str(tmp_path)]
    )
    out = capsys.readouterr().out
    assert code == 0, out
    lines = out.splitlines()
    assert '2,000 loop messages, 0.4 s at 1 kHz' in lines[0]
    header = re.split(r'\s{2,}', lines[2])
    assert header == [
        'path',
        'x rosbags',
        'x per message',
        'messages/s',
        'time [s]',
        'peak RSS [MB]',
    ]
    rows = {cells[0]: cells for cells in (re.split(r'\s{2,}', line) for line in lines[3:6])}
    assert list(rows) == list(at.MODES.values())
    assert rows['rosbags read + deserialise'][1] == '1.00'  # the reference: ratio 1
    assert rows['analysis, per message'][2] == '1.00'
    for cells in rows.values():
        assert float(cells[1]) > 0 and float(cells[4]) > 0 and float(cells[5]) > 0
    assert 'the analyses agree: ' in out
    (bag,) = tmp_path.iterdir()  # kept with --out
    assert sum(1 for _ in bag.glob('*.mcap')) == 1


def test_bad_usage_is_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert at.main(['--bag', str(tmp_path / 'missing')]) == at.EXIT_USAGE
    assert at.main(['--duration', '0']) == at.EXIT_USAGE
    assert 'no such bag' in capsys.readouterr().err


def test_measure_reads_peak_memory_of_the_child(tmp_path: Path) -> None:
    scenario = load_scenario(None, ['duration_s:=0.2'])
    bag = write_run_bag(tmp_path / 'b', simulate(scenario), gravity_m_s2=9.80665)
    run = at.measure('rosbags', bag)
    assert run.messages == 1000 and run.seconds > 0 and math.isfinite(run.rate)
    assert 20 < run.peak_rss_mb < 4000  # a Python with numpy and rosbags: tens of MB
