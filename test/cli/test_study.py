"""suspension-study end to end: table, plots, the same numbers here, on processes and on Dask."""

from __future__ import annotations

import ast
import csv
import json
import socket
from collections.abc import Iterator
from pathlib import Path

import pytest
from distributed import LocalCluster

from suspension_ros.cli.study import CARPET_NAME, CSV_NAME, JSON_NAME, TRADEOFF_NAME, main
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.scenario import load_scenario
from suspension_ros.metrics.ride import full_metrics
from suspension_ros.node_params import NODE_PARAMS

#: The batch simulator's records equal simulate's to round-off, not bit for bit (docs/batch.md).
ROUND_OFF = 1e-10

ROOT = Path(__file__).resolve().parents[2]
BUMP = ROOT / 'config' / 'quarter_car_bump.yaml'
POTHOLE = ROOT / 'config' / 'pothole.yaml'
ISO = ROOT / 'config' / 'iso8608_class_c.yaml'
PNG = b'\x89PNG\r\n\x1a\n'


def _rows(out: Path) -> list[dict[str, str]]:
    with (out / CSV_NAME).open(newline='') as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope='module')
def scheduler() -> Iterator[str]:
    """A Dask cluster on this machine: two worker processes, loopback only, no dashboard."""
    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host='127.0.0.1',
        dashboard_address=None,
    ) as cluster:
        yield cluster.scheduler_address


def test_two_parameter_grid_on_two_roads(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / 'study'
    argv = [
        str(BUMP),
        '--scenario',
        str(POTHOLE),
        '-p',
        'controller:type:=skyhook',
        '-p',
        'shared:duration_s:=1.5',
        '--grid',
        'controller:skyhook_gain_n_s_per_m=500:2500:3',
        '--grid',
        'plant:sprung_mass_kg=250,350',
        '--workers',
        '1',
        '--out',
        str(out),
    ]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert '2 roads x 6 grid points = 12 variants' in text and 'ok 12, failed 0' in text
    assert 'wk rms [m/s^2]' in text and 'quarter_car_bump (6 variants)' in text
    rows = _rows(out)
    assert len(rows) == 12 and {r['status'] for r in rows} == {'ok'}
    assert list(rows[0])[:10] == [
        'variant',
        'road',
        'scenario',
        'draw',
        'controller:skyhook_gain_n_s_per_m',
        'quarter_car_plant:sprung_mass_kg',
        'status',
        'error',
        'wk_rms_m_s2',
        'dynamic_tire_load_ratio',
    ]
    # No flow, no consumption column; the ideal actuator's force and power are there.
    assert 'air_consumed_kg' not in rows[0] and 'peak_actuator_power_w' in rows[0]
    assert [r['road'] for r in rows] == ['quarter_car_bump'] * 6 + ['pothole'] * 6
    assert [float(r['controller:skyhook_gain_n_s_per_m']) for r in rows[:6]] == [
        500.0,
        500.0,
        1500.0,
        1500.0,
        2500.0,
        2500.0,
    ]
    # Row 9 (pothole, gain 1500, 350 kg) against the run computed here.
    scenario = load_scenario(
        POTHOLE,
        overrides=[
            'controller:type:=skyhook',
            'duration_s:=1.5',
            'controller:skyhook_gain_n_s_per_m:=1500.0',
            'quarter_car_plant:sprung_mass_kg:=350.0',
        ],
        node_params=NODE_PARAMS,
    )
    want = full_metrics(simulate(scenario))
    for key in ('wk_rms_m_s2', 'dynamic_tire_load_ratio', 'max_suspension_travel_m'):
        assert float(rows[9][key]) == pytest.approx(want[key], rel=ROUND_OFF), key
    for name in (CARPET_NAME, TRADEOFF_NAME):
        assert (out / name).read_bytes()[:8] == PNG
    definition = json.loads((out / JSON_NAME).read_text())
    assert definition['variants'] == 12 and definition['ok'] == 12
    assert definition['roads'] == ['quarter_car_bump', 'pothole']
    assert definition['grid'][1]['values'] == [250.0, 350.0]
    assert definition['execution']['mode'] == 'single process'


def test_the_same_table_here_on_local_processes_and_on_dask(
    tmp_path: Path, scheduler: str, capsys: pytest.CaptureFixture[str]
) -> None:
    common = [
        str(BUMP),
        '--grid',
        'plant:damping_n_s_per_m=800,1600',
        '--grid',
        'plant:spring_stiffness_n_per_m=15000,20000',
        '--random',
        'plant:sprung_mass_kg=normal:300:20',
        '--samples',
        '2',
        '--seed',
        '4',
        '--duration',
        '1.0',
        '--chunk-size',
        '3',
    ]
    runs = {
        'here': ['--workers', '1'],
        'processes': ['--workers', '2'],
        'dask': ['--scheduler', scheduler],
    }
    tables = {}
    for name, where in runs.items():
        out = tmp_path / name
        assert main([*common, *where, '--out', str(out)]) == 0, capsys.readouterr().err
        tables[name] = (out / CSV_NAME).read_bytes()
        mode = json.loads((out / JSON_NAME).read_text())['execution']
        assert mode['chunks'] == 3 and mode['chunk_size'] == 3
    assert tables['here'] == tables['processes'] == tables['dask']
    text = capsys.readouterr().out
    assert f'on 2 Dask worker threads at {scheduler}' in text
    assert 'on 2 local processes' in text and 'in this process' in text
    rows = _rows(tmp_path / 'dask')
    assert len(rows) == 8 and {r['status'] for r in rows} == {'ok'}
    # Draw d has the same mass at every grid point.
    masses = [r['quarter_car_plant:sprung_mass_kg'] for r in rows]
    assert masses[0::2] == [masses[0]] * 4 and masses[1::2] == [masses[1]] * 4
    assert masses[0] != masses[1]


def test_monte_carlo_draws_are_reproducible(tmp_path: Path) -> None:
    def run(seed: int, out: Path) -> list[dict[str, str]]:
        argv = [
            str(ISO),
            '--random',
            'road:iso_seed=int:1:100000',
            '--samples',
            '3',
            '--seed',
            str(seed),
            '--duration',
            '1.0',
            '--workers',
            '1',
            '--no-plots',
            '--out',
            str(out),
        ]
        assert main(argv) == 0
        return _rows(out)

    first, again, other = run(7, tmp_path / 'a'), run(7, tmp_path / 'b'), run(8, tmp_path / 'c')
    assert first == again
    seeds = [r['road_generator:iso_seed'] for r in first]
    assert len(set(seeds)) == 3 and seeds != [r['road_generator:iso_seed'] for r in other]
    # Another road under the wheel, other numbers.
    assert len({r['wk_rms_m_s2'] for r in first}) == 3
    assert not (tmp_path / 'a' / TRADEOFF_NAME).exists()


def test_a_diverging_variant_does_not_stop_the_study(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [
        str(BUMP),
        '-p',
        'road:start_time_s:=0.1',
        '-p',
        'plant:tire_lift_off:=false',
        '--grid',
        'plant:tire_stiffness_n_per_m=196000,1e9,250000',
        '--duration',
        '1.0',
        '--workers',
        '1',
        '--out',
        str(tmp_path),
    ]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert 'ok 2, failed 1' in captured.out
    rows = _rows(tmp_path)
    assert [r['status'] for r in rows] == ['ok', 'failed', 'ok']
    failed = rows[1]
    assert failed['error'].startswith(f'{BUMP}: the run diverged at step')
    assert failed['wk_rms_m_s2'] == '' and float(rows[2]['wk_rms_m_s2']) > 0.0
    (warning,) = captured.err.strip().splitlines()
    assert warning.startswith('warning: 1 of 3 variants failed') and 'variant 1' in warning
    # Every variant failing is an error of the study (exit 2), the table still written.
    argv[argv.index('plant:tire_stiffness_n_per_m=196000,1e9,250000')] = (
        'plant:tire_stiffness_n_per_m=1e9,2e9'
    )
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and 'every variant failed' in err
    assert [r['status'] for r in _rows(tmp_path)] == ['failed', 'failed']


def _closed_port() -> int:
    with socket.socket() as sock:
        sock.bind(('127.0.0.1', 0))
        return sock.getsockname()[1]


@pytest.mark.parametrize(
    ('args', 'fragment'),
    [
        (['--grid', 'plant:sprung_mass_kg=-5,300'], 'sprung_mass_kg = -5.0: out of range'),
        (['--grid', 'road:seed=1,2'], 'did you mean iso_seed'),
        (['--random', 'plant:sprung_mass_kg=normal:300:20'], 'give the number of draws'),
        (['--random', 'plant:sprung_mass_kg=normal:300'], 'expected [node:]name=normal:mean:sd'),
        (['--metric', 'wk_rms'], 'did you mean wk_rms_m_s2'),
        (['--x-metric', 'rms_pitch_rad'], 'a metric of a vehicle body'),
        (['-p', 'plant:sprung_mass_kg:=5'], 'write 5.0: ROS 2 reads 5 as an integer'),
        (['--workers', '2', '--scheduler', 'tcp://127.0.0.1:1'], 'give one'),
        (['--grid', 'plant:sprung_mass_kg=250,300', '--color-by', 'road:iso_seed'], 'one of road'),
        (['--duration', '0.0001'], 'must be at least one time step'),
        (
            ['--scheduler', 'tcp://127.0.0.1:PORT', '--connect-timeout', '1'],
            'cannot reach a Dask scheduler at tcp://127.0.0.1:',
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], fragment: str
) -> None:
    args = [a.replace('PORT', str(_closed_port())) for a in args]
    # The later --duration of a case wins over this one (argparse keeps the last).
    assert main([str(BUMP), '--duration', '1.0', *args, '--out', str(tmp_path / 'x')]) == 2
    err = capsys.readouterr().err
    assert 'Traceback' not in err
    lines = err.strip().splitlines()
    assert lines[-1].startswith('suspension-study: ') and fragment in lines[-1], lines
    assert not (tmp_path / 'x' / CSV_NAME).exists()


def test_scenarios_that_cannot_be_studied(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(['--out', str(tmp_path)]) == 2
    assert 'no scenario file given' in capsys.readouterr().err
    assert main([str(ROOT / 'config' / 'full_car_bump.yaml'), '--out', str(tmp_path)]) == 2
    assert 'a whole vehicle' in capsys.readouterr().err
    assert main([str(tmp_path / 'missing.yaml'), '--out', str(tmp_path)]) == 2
    assert 'no such file' in capsys.readouterr().err


def test_dry_run_lists_the_variants_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / 'dry'
    argv = [
        str(BUMP),
        '--grid',
        'controller:type=passive,skyhook',
        '--random',
        'plant:sprung_mass_kg=uniform:250:350',
        '--samples',
        '6',
        '--dry-run',
        '--out',
        str(out),
    ]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert '1 road x 2 grid points x 6 draws = 12 variants' in text
    assert (
        '0: quarter_car_bump, draw 0: controller:type:=passive quarter_car_plant:sprung_mass_kg:='
        in text
    )
    assert '... 2 more' in text and not out.exists()


def test_console_script_is_declared() -> None:
    tree = ast.parse((ROOT / 'setup.py').read_text())
    scripts = [
        node.value
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and '=' in node.value
    ]
    assert 'suspension-study = suspension_ros.cli.study:main' in scripts
