"""``suspension-analyze`` on any rosbag2 bag: sqlite3, renamed topics, loss, streaming.

A bag written by ``suspension-sim --bag`` has the topics, types and stamps of the node graph;
that the graph's lock-step bag equals the offline loop is tested in
test/integration/test_graph_lockstep.py, so here a sim bag stands for a graph bag.
"""

from __future__ import annotations

import json
import math
import struct
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml
from rosbags.rosbag2 import Reader, Writer

from suspension_ros.analysis.bag import analyze_bag
from suspension_ros.analysis.in_memory import analyze_bag_in_memory
from suspension_ros.analysis.streaming import analyze_bag_streaming
from suspension_ros.bags import BAG_VERSION, read_run_bag, write_run_bag
from suspension_ros.bags.loss import has_loss
from suspension_ros.bags.reader import RunBagStream, StreamJoiner, probe_join
from suspension_ros.cli import sim
from suspension_ros.cli.analyze import main
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.scenario import load_scenario
from suspension_ros.metrics import full_metrics

RENAMED = {
    '/road/profile': '/car/fl/road',
    '/plant/state': '/car/fl/state',
    '/plant/body_imu': '/car/fl/imu',
    '/controller/command': '/car/fl/cmd',
    '/actuator/state': '/car/fl/act',
}
RENAME_FLAGS = [
    '--topic',
    'road=/car/fl/road',
    '--topic',
    'plant_state=/car/fl/state',
    '--topic',
    'body_imu=/car/fl/imu',
    '--topic',
    'command=/car/fl/cmd',
    '--topic',
    'actuator_state=/car/fl/act',
]


def _same(a: dict[str, object], b: dict[str, object], rel: float) -> None:
    assert list(a) == list(b)
    for key, x in a.items():
        y = b[key]
        if isinstance(x, str) or isinstance(y, str):
            assert x == y, key
        elif math.isnan(float(x)):  # type: ignore[arg-type]
            assert math.isnan(float(y)), key  # type: ignore[arg-type]
        else:
            assert float(y) == pytest.approx(float(x), rel=rel, abs=1e-12), key  # type: ignore[arg-type]


@pytest.fixture(scope='module')
def sim_bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The default scenario written by ``suspension-sim --bag``, MCAP and sqlite3."""
    root = tmp_path_factory.mktemp('simbags')
    out = {}
    for storage in ('mcap', 'sqlite3'):
        out[storage] = root / storage
        assert (
            sim.main(
                [
                    'config/quarter_car_bump.yaml',
                    '--bag',
                    str(out[storage]),
                    '--storage',
                    storage,
                    '--json',
                ]
            )
            == 0
        )
    return out


def _rewrite(
    src: Path,
    dst: Path,
    rename: dict[str, str],
    keep: Callable[[str, int], bool] = lambda t, i: True,
    shift_ns: Callable[[str, int], int] = lambda t, i: 0,
) -> Path:
    """Copy a bag's raw messages with topics renamed, some left out, header stamps shifted.

    ``keep(topic, i)`` decides on message i of a topic; the stamp is the 8 bytes after the CDR
    header, little endian.
    """
    with Reader(src) as reader:
        writer = Writer(dst, version=BAG_VERSION)
        info = yaml.safe_load((src / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        for key, value in (info.get('custom_data') or {}).items():
            writer.set_custom_data(key, value)
        writer.open()
        conns = {
            c.id: writer.add_connection(
                rename.get(c.topic, c.topic), c.msgtype, msgdef=c.msgdef.data, rihs01=c.digest
            )
            for c in reader.connections
        }
        counts: dict[str, int] = {}
        for conn, t, raw in reader.messages():
            i = counts.get(conn.topic, 0)
            counts[conn.topic] = i + 1
            if keep(conn.topic, i):
                shift = shift_ns(conn.topic, i)
                if shift:
                    sec, nsec = struct.unpack_from('<iI', raw, 4)
                    total = sec * 1_000_000_000 + nsec + shift
                    raw = bytearray(raw)
                    struct.pack_into('<iI', raw, 4, total // 1_000_000_000, total % 1_000_000_000)
                    raw = bytes(raw)
                writer.write(conns[conn.id], t, raw)
        writer.close()
    return dst


def test_sim_bag_gives_the_metrics_of_the_in_memory_run(sim_bags: dict[str, Path]) -> None:
    scenario = load_scenario(Path('config/quarter_car_bump.yaml'))
    offline = full_metrics(simulate(scenario))
    from_bag = full_metrics(read_run_bag(sim_bags['mcap']))
    _same(offline, from_bag, rel=1e-9)  # the bag stores float64 as is; time from integer stamps


def test_sqlite3_bag_reads_like_the_mcap_one(
    sim_bags: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([str(sim_bags['mcap']), str(sim_bags['sqlite3']), '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    runs = doc['runs']
    assert runs[str(sim_bags['mcap'])] == runs[str(sim_bags['sqlite3'])]
    assert doc['loss'][str(sim_bags['sqlite3'])]['plant_state']['count'] == 5000


def test_renamed_topics_with_topic_flags(
    sim_bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    renamed = _rewrite(sim_bags['mcap'], tmp_path / 'renamed', RENAMED)
    # None of the loop topics by its name, and an IMU: without --topic the bag reads as a log from
    # a real vehicle (its IMU alone; this exited 2 before logs were analysed), and says how to
    # name the loop topics instead.
    assert main([str(renamed)]) == 0
    err = capsys.readouterr().err
    assert '--topic' in err and '/car/fl/state' in err  # tells what is there and how to name it
    assert main([str(renamed), *RENAME_FLAGS, '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    assert main([str(sim_bags['mcap']), '--json']) == 0
    original = json.loads(capsys.readouterr().out)
    assert doc['runs'][str(renamed)] == original['runs'][str(sim_bags['mcap'])]
    assert doc['loss'][str(renamed)]['plant_state']['topic'] == '/car/fl/state'
    assert doc['bags'][str(renamed)]['topic.command'] == '/car/fl/cmd'


def test_lost_message_is_reported_and_strict_exits_1(
    sim_bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lossy = _rewrite(
        sim_bags['mcap'],
        tmp_path / 'lossy',
        {},
        keep=lambda t, i: not (t == '/plant/body_imu' and i in (100, 101)),
    )
    assert main([str(lossy), '--format', 'csv']) == 0
    captured = capsys.readouterr()
    assert 'message loss in lock-step bag' in captured.err and '2 rows dropped' in captured.err
    rows = {line.split(',')[1]: line.split(',')[3] for line in captured.out.splitlines()[1:]}
    assert (
        rows['body_imu.missing'] == '2'
        and rows['body_imu.gaps'] == '1'
        and rows['plant_state.missing'] == '0'
    )
    assert main([str(lossy), '--strict']) == 1
    assert 'body_imu' in capsys.readouterr().out
    assert main([str(sim_bags['mcap']), '--strict']) == 0


def test_streaming_equals_in_memory(sim_bags: dict[str, Path], tmp_path: Path) -> None:
    # The 5 s bump bag (shorter than one Welch segment) and a 10.5 s run (Welch sums over one).
    scenario = load_scenario(None, ['duration_s:=10.5', 'controller:type:=skyhook'])
    longer = write_run_bag(
        tmp_path / 'longer', simulate(scenario), gravity_m_s2=scenario.plant.gravity_m_s2
    )
    for bag in (sim_bags['mcap'], longer):
        whole = analyze_bag_in_memory(bag, clearances=(0.05, 0.05))
        streamed = analyze_bag_streaming(bag, clearances=(0.05, 0.05))
        assert streamed.info['streamed'] and not whole.info['streamed']
        _same(whole.metrics, streamed.metrics, rel=1e-9)
        assert whole.loss == streamed.loss


def _streaming_bag(tmp_path: Path, seconds: float, storage: str = 'mcap') -> Path:
    scenario = load_scenario(None, [f'duration_s:={seconds}'])
    return write_run_bag(
        tmp_path / f'b{seconds}',
        simulate(scenario),
        gravity_m_s2=scenario.plant.gravity_m_s2,
        storage=storage,
    )


def test_streaming_state_is_bounded(tmp_path: Path) -> None:
    """What the streaming path keeps does not depend on the bag's length (no per-row list)."""
    sizes = []
    for seconds in (2.0, 6.0):
        result = analyze_bag_streaming(
            _streaming_bag(tmp_path, seconds), pre_s=0.5, post_s=0.5, segment_s=1.0
        )
        assert result.info['rows'] == round(seconds * 1000)
        assert result.spectra is not None and result.spectra._buf.shape[0] < result.spectra.nperseg
        sizes.append(len(result.record))  # the transient window, not the run
    assert sizes[0] == sizes[1] <= 1000 + 4096


def test_streaming_peak_memory_does_not_grow_with_the_bag(tmp_path: Path) -> None:
    # sqlite3: its reader streams rows; the MCAP reader holds one decompressed chunk (bounded
    # by the writer's chunk size, a few MB, so it would only flatten for bags longer than a chunk).
    bags = [_streaming_bag(tmp_path, seconds, 'sqlite3') for seconds in (0.8, 2.4)]
    # One run first, so one-time allocations (typestore, generated deserialisers) count in neither.
    analyze_bag_streaming(bags[0], pre_s=0.2, post_s=0.2, segment_s=0.5, chunk_rows=128)
    peaks = []
    for bag in bags:
        tracemalloc.start()
        try:
            analyze_bag_streaming(bag, pre_s=0.2, post_s=0.2, segment_s=0.5, chunk_rows=128)
            peaks.append(tracemalloc.get_traced_memory()[1])
        finally:
            tracemalloc.stop()
    # Three times the rows: whole arrays (13 channels * 8 B) and the reader's Python lists of
    # rows would add ~1 MB; the streaming state stays within the reader's own buffers.
    assert peaks[1] < 1.1 * peaks[0] + 100_000, peaks


def test_joiner_holds_newest_sample_in_real_time_mode() -> None:
    joiner = StreamJoiner('hold')
    others = ('road', 'body_imu', 'command', 'actuator_state')
    rows = []
    for role in others:
        rows += joiner.add(role, 900, (float(role == 'road'),) * 2)
    rows += joiner.add('plant_state', 1000, (1.0,) * 6)
    assert rows == []  # the other topics may still deliver a sample stamped <= 1000
    for role in others:
        rows += joiner.add(role, 1100, (2.0,) * 2)
    assert [s for s, _ in rows] == [1000]
    assert rows[0][1]['road'] == (1.0, 1.0)  # the sample of 900, held
    assert joiner.finish() == []


def test_probe_finds_lockstep_and_period(sim_bags: dict[str, Path]) -> None:
    with RunBagStream(sim_bags['sqlite3']) as stream:
        assert probe_join(stream) == ('exact', 1_000_000)
        assert stream.message_count == 5 * 5000


def test_raw_stamps_equal_decoded_stamps(sim_bags: dict[str, Path]) -> None:
    with RunBagStream(sim_bags['sqlite3']) as stream:
        raw = list(stream.stamps())
        decoded = [(role, stamp) for role, stamp, _ in stream.messages()]
    assert raw == decoded and len(raw) == 25000


@pytest.mark.integration
def test_graph_bag_analyses_like_the_offline_run(tmp_path: Path) -> None:
    """The real five-process lock-step graph: its bag gives the offline run's metrics, no loss."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'integration'))
    from graph_fixtures import offline_run, run_graph, short_scenario

    scenario = short_scenario(tmp_path / 'scenario.yaml')
    run = run_graph(tmp_path / 'logs', scenario, tmp_path / 'bag')
    offline = full_metrics(offline_run(run.scenario))
    for streaming in ('never', 'always'):
        analysis = analyze_bag(run.bag, streaming=streaming)
        metrics = {k: v for k, v in analysis.metrics.items() if k in offline}
        _same(offline, metrics, rel=1e-9)  # body acceleration: (a + g) - g round-off only
        assert analysis.info['lockstep'] is True
        assert not has_loss(analysis.loss)
        # The recorder's bag (its chunks, its arrival order) in bulk and message by message.
        per_message = analyze_bag(run.bag, streaming=streaming, bulk=False)
        _same(per_message.metrics, analysis.metrics, rel=1e-12)
        assert per_message.loss == analysis.loss and per_message.notes == analysis.notes
    assert main([str(run.bag), '--strict']) == 0


def test_real_time_bag_is_held_and_loss_uses_the_tolerance(
    sim_bags: dict[str, Path], tmp_path: Path
) -> None:
    """Node clocks: every topic stamped a little after the plant, with jitter.

    The join holds the newest sample; loss is counted with the tolerance rule.
    """
    offsets = {
        '/road/profile': 150_000,
        '/plant/body_imu': 0,
        '/controller/command': 300_000,
        '/actuator/state': 450_000,
    }

    def shift(topic: str, i: int) -> int:
        return offsets.get(topic, 0) + (i % 7) * 20_000  # up to 0.12 ms jitter: no gap

    bag = _rewrite(sim_bags['mcap'], tmp_path / 'rt', {}, shift_ns=shift)
    whole = analyze_bag_in_memory(bag)
    streamed = analyze_bag_streaming(bag)
    assert whole.info['join'] == streamed.info['join'] == 'hold'
    assert whole.info['lockstep'] is False
    # The period estimates differ by the jitter over the probe (~1e-4): not round-off here.
    _same(whole.metrics, streamed.metrics, rel=2e-3)
    assert not has_loss(whole.loss) and whole.loss == streamed.loss

    # Two plant states lost: one step of 3 periods, > 1.5: one gap, 2 missing (estimate).
    lossy = _rewrite(
        sim_bags['mcap'],
        tmp_path / 'rt_lossy',
        {},
        keep=lambda t, i: not (t == '/plant/state' and i in (2000, 2001)),
        shift_ns=shift,
    )
    plant = analyze_bag_streaming(lossy).loss['plant_state']
    assert plant.gaps == 1 and plant.missing == 2 and plant.off_grid == 0 and plant.count == 4998
    assert main([str(lossy), '--strict']) == 0  # --strict is for lock-step bags


# -- non-finite samples ---------------------------------------------------------------------------

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml'


def _nan_bag(
    tmp_path: Path,
    name: str,
    seconds: float,
    nan_from_s: float | None,
    inf_at_s: float | None = None,
) -> Path:
    """The bump scenario for ``seconds``, with non-finite samples.

    The sprung velocity is NaN from ``nan_from_s``; one IMU sample at ``inf_at_s`` is +inf.
    """
    record = simulate(load_scenario(CONFIG), seconds)
    if nan_from_s is not None:
        record.sprung_velocity_m_s[int(round(nan_from_s * 1000)) :] = float('nan')
    if inf_at_s is not None:
        record.body_acceleration_m_s2[int(round(inf_at_s * 1000))] = float('inf')
    bag = tmp_path / name
    write_run_bag(bag, record, gravity_m_s2=9.80665)
    return bag


@pytest.mark.parametrize('streaming', ['never', 'always'])
def test_nonfinite_samples_are_reported_and_left_out(tmp_path: Path, streaming: str) -> None:
    bag = _nan_bag(tmp_path, 'nan', 3.0, nan_from_s=2.0, inf_at_s=1.5)
    a = analyze_bag(bag, streaming=streaming)
    found = {f.channel: f for f in a.nonfinite}
    assert set(found) == {'sprung_velocity_m_s', 'body_acceleration_m_s2'}
    v = found['sprung_velocity_m_s']
    assert (v.count, v.nan, v.first_time_s) == (1000, 1000, pytest.approx(2.0))
    i = found['body_acceleration_m_s2']
    assert (i.count, i.pos_inf, i.first_time_s) == (1, 1, pytest.approx(1.5))
    assert a.info['nonfinite_rows'] == 1001 and a.info['rows'] == 1999
    assert any(
        '/plant/state velocity[sprung]' in n and '1000 non-finite' in n and 't = 2 s' in n
        for n in a.notes
    )
    assert any('/plant/body_imu linear_acceleration.z' in n for n in a.notes)
    for key, value in a.metrics.items():
        if key.startswith(('rms_', 'peak_', 'wk_a_w')):
            assert math.isfinite(float(value)), key  # type: ignore[arg-type]


def test_nan_tail_gives_the_metrics_of_the_finite_part(tmp_path: Path) -> None:
    # A run that went NaN at 2 s is analysed as the 2 s before it: the rows left are exactly those.
    tail = analyze_bag_in_memory(_nan_bag(tmp_path, 'tail', 3.0, nan_from_s=2.0))
    head = analyze_bag_in_memory(_nan_bag(tmp_path, 'head', 2.0, nan_from_s=None))
    assert not head.nonfinite and head.info['nonfinite_rows'] == 0
    _same(head.metrics, tail.metrics, rel=1e-12)


def test_nonfinite_with_strict_is_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = _nan_bag(tmp_path, 'nan', 1.0, nan_from_s=0.5)
    assert main([str(bag), '--strict']) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and 'Traceback' not in captured.err and captured.out == ''
    assert (
        str(bag) in lines[0] and 'sprung_velocity_m_s' in lines[0] and '500 non-finite' in lines[0]
    )
    assert 't = 0.5 s' in lines[0] and '--strict' in lines[0]
    assert 'a_w' not in lines[0]
    # Without --strict: exit 0, the notes on stderr, the metrics on stdout.
    assert main([str(bag)]) == 0
    captured = capsys.readouterr()
    assert (
        'non-finite' in captured.err
        and 'left out of the metrics' in captured.err
        and 'rms body' in captured.out
    )


@pytest.mark.parametrize('streaming', ['never', 'always'])
def test_all_rows_nonfinite_is_an_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], streaming: str
) -> None:
    bag = _nan_bag(tmp_path, 'nan', 0.5, nan_from_s=0.0)
    assert main([str(bag), '--streaming', streaming]) == 2
    err = capsys.readouterr().err.strip()
    assert (
        len(err.splitlines()) == 1
        and 'no row with every loop value finite' in err
        and 'sprung_velocity_m_s' in err
    )
