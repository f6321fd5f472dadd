"""Bad input never gives a traceback.

Every offline tool answers with one line on stderr and exit 2.

Each case builds one bad input in ``tmp_path`` (a broken scenario, README or bag) and runs the
tool's ``main(argv)`` in-process. The line must name the file and say what is wrong; where the
remedy is specific (``--defaults``, ``suspension-bag-recover``) the line must say so.
"""

from __future__ import annotations

import shutil
import sqlite3
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from suspension_ros.bags.speed_bag import DriveCycle, write_speed_bag
from suspension_ros.cli import analyze, params, reproduce, sim, speed_bag, sweep, tune

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml'
VEHICLE = CONFIG.parent / 'full_car_bump.yaml'
VEHICLE_ODOM = CONFIG.parent / 'full_car_iso_c.yaml'

#: Bytes that are neither UTF-8 nor YAML: NULs and high bytes, as in a binary file.
BINARY = bytes(range(256)) * 8
#: Latin-1 text (a German comment): valid in an old editor, not UTF-8.
LATIN1 = (
    '# Stoßdämpfer für die Hinterachse\n/**:\n  ros__parameters:\n    duration_s: 1.0\n'.encode(
        'latin-1'
    )
)

TOOLS: dict[str, Callable[[list[str]], int]] = {
    'sim': sim.main,
    'sweep': sweep.main,
    'analyze': analyze.main,
    'params': params.main,
    'reproduce': reproduce.main,
    'speed-bag': speed_bag.main,
    'tune': tune.main,
}


@dataclass(frozen=True)
class Bags:
    """A good MCAP bag and a good sqlite3 bag, each copied before a case breaks it."""

    mcap: Path
    sqlite3: Path

    def copy(self, which: str, dest: Path) -> Path:
        """A fresh copy of the ``which`` bag at ``dest``; returns ``dest``."""
        shutil.copytree(getattr(self, which), dest)
        return dest


@pytest.fixture(scope='module')
def bags(tmp_path_factory: pytest.TempPathFactory) -> Bags:
    root = tmp_path_factory.mktemp('good_bags')
    for storage in ('mcap', 'sqlite3'):
        assert (
            sim.main(
                [
                    str(CONFIG),
                    '--duration',
                    '0.2',
                    '--bag',
                    str(root / storage),
                    '--storage',
                    storage,
                ]
            )
            == 0
        )
    return Bags(root / 'mcap', root / 'sqlite3')


# -- builders: each returns (argv, the path the message must name) --------------------------------

Build = Callable[[Path, Bags], tuple[list[str], Path]]


def _file(name: str, content: bytes | str) -> Callable[[Path], Path]:
    def make(tmp: Path) -> Path:
        path = tmp / name
        path.write_bytes(content.encode() if isinstance(content, str) else content)
        return path

    return make


def _scenario(content: bytes | str, *extra: str) -> Build:
    """A scenario file with ``content``; ``extra`` arguments after it."""

    def build(tmp: Path, _: Bags) -> tuple[list[str], Path]:
        path = _file('scenario.yaml', content)(tmp)
        return [str(path), *extra], path

    return build


def _missing_scenario(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    return [str(tmp / 'nope.yaml')], tmp / 'nope.yaml'


def _directory_scenario(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    (tmp / 'config').mkdir()
    return [str(tmp / 'config')], tmp / 'config'


def _second_file_missing(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    return [str(CONFIG), str(tmp / 'overlay.yaml')], tmp / 'overlay.yaml'


def _bad_override(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    return [str(CONFIG), '-p', 'controller:type:=[skyhook'], Path('controller:type:=[skyhook')


def _csv_road(content: bytes | None) -> Build:
    def build(tmp: Path, _: Bags) -> tuple[list[str], Path]:
        road = tmp / 'road.csv'
        if content is not None:
            road.write_bytes(content)
        scenario = tmp / 'scenario.yaml'
        scenario.write_text(
            f'/**:\n  ros__parameters:\n    duration_s: 1.0\n'
            f'road_generator:\n  ros__parameters:\n    profile: csv\n    csv_path: {road}\n'
        )
        return [str(scenario)], road

    return build


def _bag_existing(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    (tmp / 'out').mkdir()
    return [str(CONFIG), '--duration', '0.01', '--bag', str(tmp / 'out')], tmp / 'out'


def _bag_under_file(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    (tmp / 'plain').write_text('not a folder\n')
    return [
        str(CONFIG),
        '--duration',
        '0.01',
        '--bag',
        str(tmp / 'plain' / 'run'),
    ], tmp / 'plain' / 'run'


def _sweep(build: Build) -> Build:
    def wrapped(tmp: Path, b: Bags) -> tuple[list[str], Path]:
        argv, subject = build(tmp, b)
        return [
            *argv,
            '--f-min',
            '1',
            '--f-max',
            '2',
            '--points',
            '2',
            '--out',
            str(tmp / 'sweep'),
        ], subject

    return wrapped


def _tune(build: Build, *extra: str) -> Build:
    def wrapped(tmp: Path, b: Bags) -> tuple[list[str], Path]:
        argv, subject = build(tmp, b)
        return [*argv, '--param', 'controller:skyhook_gain_n_s_per_m=0:6000', *extra], subject

    return wrapped


def _tune_out_under_file(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    (tmp / 'plain').write_text('x\n')
    out = tmp / 'plain' / 'tuned.yaml'
    return [str(CONFIG), '--out', str(out)], out


def _tune_pareto_is_file(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    out = _file('front', 'a file\n')(tmp)
    return [str(CONFIG), '--pareto', str(out)], out


def _sweep_out_is_file(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    out = _file('out', 'a file\n')(tmp)
    return [str(CONFIG), '--f-min', '1', '--f-max', '1', '--points', '1', '--out', str(out)], out


def _readme(content: bytes | str | None, directory: bool = False) -> Build:
    def build(tmp: Path, _: Bags) -> tuple[list[str], Path]:
        path = tmp / 'README.md'
        if directory:
            path.mkdir()
        elif content is not None:
            path.write_bytes(content.encode() if isinstance(content, str) else content)
        return ['--update', str(path)], path

    return build


def _reproduce_out_dir(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    (tmp / 'report').mkdir()
    return ['--seeds', '001', '--out', str(tmp / 'report')], tmp / 'report'


def _reproduce_out_under_file(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    (tmp / 'plain').write_text('x\n')
    return [
        '--seeds',
        '001',
        '--out',
        str(tmp / 'plain' / 'report.md'),
    ], tmp / 'plain' / 'report.md'


# -- bags -----------------------------------------------------------------------------------------


def _storage_file(bag: Path) -> Path:
    (path,) = [p for p in bag.iterdir() if p.suffix in ('.mcap', '.db3')]
    return path


def _bag(
    which: str, damage: Callable[[Path], Path | None] | None = None, bare: bool = False
) -> Build:
    """A copy of the ``which`` bag, damaged; ``bare`` gives the storage file instead of the folder.

    ``damage`` returns the path the message must name (default: what is passed).
    """

    def build(tmp: Path, b: Bags) -> tuple[list[str], Path]:
        bag = b.copy(which, tmp / 'bag')
        named = damage(bag) if damage is not None else None
        target = _storage_file(bag) if bare else bag
        return [str(target)], named or target

    return build


def _truncate(bag: Path) -> None:
    path = _storage_file(bag)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _flip(offset_fraction: float, count: int = 64) -> Callable[[Path], None]:
    def damage(bag: Path) -> None:
        path = _storage_file(bag)
        data = bytearray(path.read_bytes())
        start = int(len(data) * offset_fraction)
        for i in range(start, min(start + count, len(data))):
            data[i] ^= 0xFF
        path.write_bytes(bytes(data))

    return damage


def _mcap_records(data: bytes, start: int, end: int) -> list[tuple[int, int]]:
    """(offset, opcode) of the MCAP records in ``data[start:end]``.

    Opcode, 8-byte length, body.
    """
    out, pos = [], start
    while pos + 9 <= end:
        out.append((pos, data[pos]))
        pos += 9 + int.from_bytes(data[pos + 1 : pos + 9], 'little')
    return out


def _mcap_break_middle_record(bag: Path) -> None:
    """Damage the length of the message record in the middle of the first chunk.

    A flipped-bytes burst there.
    """
    path = _storage_file(bag)
    data = bytearray(path.read_bytes())
    chunk = next(off for off, op in _mcap_records(data, 8, len(data) - 8) if op == 0x06)
    body = chunk + 9
    comp_len = int.from_bytes(data[body + 28 : body + 32], 'little')
    records = body + 32 + comp_len + 8
    size = int.from_bytes(data[body + 32 + comp_len : records], 'little')
    messages = [off for off, op in _mcap_records(data, records, records + size) if op == 0x05]
    middle = messages[len(messages) // 2]
    for i in range(middle + 1, middle + 9):
        data[i] ^= 0xFF
    path.write_bytes(bytes(data))


def _mcap_summary_offset(bag: Path) -> None:
    """Point the MCAP footer's summary offset past the end of the file."""
    path = _storage_file(bag)
    data = bytearray(path.read_bytes())
    # Footer record: opcode, length (8), summary_start (8), summary_offset_start (8), crc (4); then
    # the magic (8).
    start = len(data) - 8 - 29 + 9
    data[start : start + 8] = (len(data) * 7).to_bytes(8, 'little')
    path.write_bytes(bytes(data))


def _remove_metadata(bag: Path) -> None:
    (bag / 'metadata.yaml').unlink()


def _remove_storage(bag: Path) -> Path:
    path = _storage_file(bag)
    path.unlink()
    return bag


def _metadata(content: bytes | str) -> Callable[[Path], Path]:
    def damage(bag: Path) -> Path:
        path = bag / 'metadata.yaml'
        path.write_bytes(content.encode() if isinstance(content, str) else content)
        return bag

    return damage


def _storage_bytes(content: bytes) -> Callable[[Path], None]:
    def damage(bag: Path) -> None:
        _storage_file(bag).write_bytes(content)

    return damage


def _sqlite_drop_messages(bag: Path) -> None:
    with sqlite3.connect(_storage_file(bag)) as db:
        db.execute('DROP TABLE messages')


def _empty_dir(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    (tmp / 'bag').mkdir()
    return [str(tmp / 'bag')], tmp / 'bag'


def _dir_with_text(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    (tmp / 'bag').mkdir()
    (tmp / 'bag' / 'notes.txt').write_text('hello\n')
    return [str(tmp / 'bag')], tmp / 'bag'


def _bare(name: str, content: bytes | str) -> Build:
    def build(tmp: Path, _: Bags) -> tuple[list[str], Path]:
        path = _file(name, content)(tmp)
        return [str(path)], path

    return build


def _missing_bag(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    return [str(tmp / 'no_bag')], tmp / 'no_bag'


def _missing_baseline(tmp: Path, b: Bags) -> tuple[list[str], Path]:
    bag = b.copy('mcap', tmp / 'bag')
    return [str(bag), '--baseline', str(tmp / 'passive')], tmp / 'passive'


def _plots_under_file(tmp: Path, b: Bags) -> tuple[list[str], Path]:
    bag = b.copy('mcap', tmp / 'bag')
    (tmp / 'plain').write_text('x\n')
    return [str(bag), '--plots', str(tmp / 'plain' / 'figures')], tmp / 'plain' / 'figures'


def _vehicle(*extra: str, scenario: Path = VEHICLE, subject: str | None = None) -> Build:
    """A vehicle scenario run with ``extra``; the line must name ``subject`` (default the file)."""

    def build(tmp: Path, _: Bags) -> tuple[list[str], Path]:
        return [str(scenario), '--duration', '0.05', *extra], Path(subject or scenario)

    return build


def _speed_bag_of(which: str, *extra: str) -> Build:
    """The odometry scenario with ``--speed-bag`` of a bag built here; the line names the bag."""

    def build(tmp: Path, b: Bags) -> tuple[list[str], Path]:
        if which == 'missing':
            bag = tmp / 'nope'
        elif which == 'empty-dir':
            bag = tmp / 'empty'
            bag.mkdir()
        elif which == 'quarter-car':
            bag = b.copy('mcap', tmp / 'run')
        else:  # a TwistStamped bag where the scenario reads Odometry
            bag = write_speed_bag(tmp / which, DriveCycle((0.0,), (10.0,)), speed_source='twist')
        return [str(VEHICLE_ODOM), '--duration', '0.05', '--speed-bag', str(bag), *extra], bag

    return build


def _vehicle_bag_exists(tmp: Path, _: Bags) -> tuple[list[str], Path]:
    (tmp / 'run').mkdir()
    return [str(VEHICLE), '--duration', '0.05', '--bag', str(tmp / 'run')], tmp / 'run'


def _speed_bag_cli(*extra: str, exists: bool = False) -> Build:
    def build(tmp: Path, _: Bags) -> tuple[list[str], Path]:
        out = tmp / 'odom'
        if exists:
            out.mkdir()
        return [str(out), *extra], out

    return build


@dataclass(frozen=True)
class Case:
    """One bad input: the tool, how to build its arguments, and words its line must contain."""

    id: str
    tool: str
    build: Build
    says: tuple[str, ...] = ()


RECOVER = 'suspension-bag-recover'

SCENARIO_CASES = [
    ('missing', _missing_scenario, ('no such file',)),
    ('directory', _directory_scenario, ('directory',)),
    ('empty', _scenario(b''), ('empty', '--defaults')),
    ('comment-only', _scenario('# just a comment\n\n# another\n'), ('empty', '--defaults')),
    ('binary', _scenario(BINARY), ('UTF-8',)),
    ('latin-1', _scenario(LATIN1), ('UTF-8',)),
    ('yaml-list', _scenario('- a\n- b\n'), ('mapping', 'list')),
    ('yaml-scalar', _scenario('hello\n'), ('mapping', 'str')),
    ('yaml-syntax', _scenario('/**:\n  ros__parameters: {duration_s: [1.0\n'), ('line',)),
    ('yaml-tab-indent', _scenario('/**:\n\tros__parameters:\n\t\tduration_s: 1.0\n'), ('line',)),
    (
        'python-tag',
        _scenario('/**:\n  ros__parameters:\n    x: !!python/object/apply:os.system [ls]\n'),
        ('line',),
    ),
    ('no-ros-parameters', _scenario('controller:\n  type: skyhook\n'), ('ros__parameters',)),
    (
        'ros-parameters-list',
        _scenario('controller:\n  ros__parameters:\n    - skyhook\n'),
        ('mapping',),
    ),
    ('section-scalar', _scenario('controller: 3\n'), ('ros__parameters',)),
    ('wrong-type', _scenario('/**:\n  ros__parameters:\n    duration_s: soon\n'), ('duration_s',)),
    (
        'nan-value',
        _scenario('quarter_car_plant:\n  ros__parameters:\n    sprung_mass_kg: .nan\n'),
        ('sprung_mass_kg',),
    ),
    ('second-file-missing', _second_file_missing, ('no such file',)),
    ('bad-override', _bad_override, ('YAML',)),
]

CASES: list[Case] = [
    *(Case(f'sim-{name}', 'sim', build, says) for name, build, says in SCENARIO_CASES),
    Case('sim-csv-road-missing', 'sim', _csv_road(None), ('road.csv',)),
    Case('sim-csv-road-binary', 'sim', _csv_road(BINARY), ('UTF-8',)),
    Case('sim-bag-exists', 'sim', _bag_existing, ('exists',)),
    Case('sim-bag-under-file', 'sim', _bag_under_file, ()),
    Case(
        'sim-quarter-car-controller-layout',
        'sim',
        lambda t, b: ([str(CONFIG), '--controller-layout', 'vehicle'], CONFIG),
        ('quarter car', '--controller-layout'),
    ),
    Case(
        'sim-quarter-car-speed-bag',
        'sim',
        lambda t, b: ([str(CONFIG), '--speed-bag', str(t / 'odom')], CONFIG),
        ('quarter car', '--speed-bag'),
    ),
    Case(
        'sim-vehicle-odometry-without-speed-bag',
        'sim',
        _vehicle(scenario=VEHICLE_ODOM),
        ('--speed-bag', 'speed_source'),
    ),
    Case('sim-vehicle-speed-bag-missing', 'sim', _speed_bag_of('missing'), ('no such bag',)),
    Case('sim-vehicle-speed-bag-empty-dir', 'sim', _speed_bag_of('empty-dir'), ('metadata.yaml',)),
    Case(
        'sim-vehicle-speed-bag-without-the-topic',
        'sim',
        _speed_bag_of('quarter-car'),
        ('no speed topic', '--speed-topic'),
    ),
    Case(
        'sim-vehicle-speed-bag-topic-not-a-speed',
        'sim',
        _speed_bag_of('quarter-car', '--speed-topic', '/plant/state'),
        ('not a vehicle speed',),
    ),
    Case(
        'sim-vehicle-speed-bag-other-type',
        'sim',
        _speed_bag_of('twist'),
        ('TwistStamped', 'speed_source: twist'),
    ),
    Case(
        'sim-vehicle-speed-bag-unused',
        'sim',
        _vehicle('--speed-bag', 'some/bag', subject='some/bag'),
        ('speed_source', 'odometry'),
    ),
    Case(
        'sim-vehicle-rear-road-on-the-front-axle',
        'sim',
        _vehicle('-p', 'rear_left/road_generator:axle:=front'),
        ('axle', 'rear_left'),
    ),
    Case(
        'sim-vehicle-unknown-namespace',
        'sim',
        _vehicle('-p', 'middle/controller:type:=skyhook', subject='middle/controller'),
        ('not a namespace',),
    ),
    Case(
        'sim-vehicle-refused-corner-field',
        'sim',
        _vehicle('-p', 'full_car_plant:front.sprung_mass_kg:=400.0', subject='sprung_mass_kg'),
        ('cg_to_front_axle_m',),
    ),
    Case(
        'sim-vehicle-too-short',
        'sim',
        _vehicle('--duration', '0.01', subject='--duration'),
        ('16 steps',),
    ),
    Case('sim-vehicle-bag-exists', 'sim', _vehicle_bag_exists, ('exists',)),
    Case(
        'speed-bag-times-not-numbers',
        'speed-bag',
        _speed_bag_cli('--times', '0,five', '--speeds', '1,2'),
        ("'five'", 'not a number'),
    ),
    Case(
        'speed-bag-times-not-increasing',
        'speed-bag',
        _speed_bag_cli('--times', '0,5,5', '--speeds', '1,2,3'),
        ('increase strictly',),
    ),
    Case(
        'speed-bag-lengths-differ',
        'speed-bag',
        _speed_bag_cli('--times', '0,5', '--speeds', '1'),
        ('one speed per time',),
    ),
    Case(
        'speed-bag-rate-zero',
        'speed-bag',
        _speed_bag_cli('--times', '0,5', '--speeds', '1,2', '--rate-hz', '0'),
        ('rate_hz',),
    ),
    Case(
        'speed-bag-relative-topic',
        'speed-bag',
        _speed_bag_cli('--times', '0', '--speeds', '1', '--topic', 'odom'),
        ('absolute',),
    ),
    Case(
        'speed-bag-out-exists',
        'speed-bag',
        _speed_bag_cli('--times', '0', '--speeds', '1', exists=True),
        ('exists',),
    ),
    Case('sweep-missing', 'sweep', _sweep(_missing_scenario), ('no such file',)),
    Case('sweep-directory', 'sweep', _sweep(_directory_scenario), ('directory',)),
    Case('sweep-empty', 'sweep', _sweep(_scenario(b'')), ('empty',)),
    Case('sweep-binary', 'sweep', _sweep(_scenario(BINARY)), ('UTF-8',)),
    Case('sweep-yaml-list', 'sweep', _sweep(_scenario('[1, 2]\n')), ('mapping',)),
    Case('sweep-out-is-file', 'sweep', _sweep_out_is_file, ()),
    Case('tune-missing', 'tune', _tune(_missing_scenario), ('no such file',)),
    Case('tune-directory', 'tune', _tune(_directory_scenario), ('directory',)),
    Case('tune-empty', 'tune', _tune(_scenario(b'')), ('empty',)),
    Case('tune-binary', 'tune', _tune(_scenario(BINARY)), ('UTF-8',)),
    Case('tune-yaml-list', 'tune', _tune(_scenario('[1, 2]\n')), ('mapping',)),
    Case('tune-out-under-file', 'tune', _tune(_tune_out_under_file), ('not a folder',)),
    Case('tune-pareto-is-file', 'tune', _tune(_tune_pareto_is_file), ('not a folder',)),
    Case('params-missing', 'params', _readme(None), ('no such file',)),
    Case('params-directory', 'params', _readme(None, directory=True), ('directory',)),
    Case('params-binary', 'params', _readme(BINARY), ('UTF-8',)),
    Case('params-latin-1', 'params', _readme(LATIN1), ('UTF-8',)),
    Case('params-no-markers', 'params', _readme('# README\n'), ('parameters:begin',)),
    Case('reproduce-out-directory', 'reproduce', _reproduce_out_dir, ('directory',)),
    Case('reproduce-out-under-file', 'reproduce', _reproduce_out_under_file, ()),
    Case('analyze-missing', 'analyze', _missing_bag, ('no such',)),
    Case('analyze-missing-baseline', 'analyze', _missing_baseline, ('no such',)),
    Case('analyze-empty-dir', 'analyze', _empty_dir, ('metadata.yaml',)),
    Case('analyze-dir-of-text', 'analyze', _dir_with_text, ('metadata.yaml',)),
    Case('analyze-text-file', 'analyze', _bare('run.txt', 'hello\n'), ()),
    Case('analyze-binary-mcap', 'analyze', _bare('run.mcap', BINARY), ('MCAP',)),
    Case('analyze-empty-mcap', 'analyze', _bare('run.mcap', b''), ('empty',)),
    Case('analyze-binary-db3', 'analyze', _bare('run.db3', BINARY), ('sqlite3',)),
    Case(
        'analyze-metadata-file-given',
        'analyze',
        lambda t, b: (
            [str(b.copy('mcap', t / 'bag') / 'metadata.yaml')],
            t / 'bag' / 'metadata.yaml',
        ),
        ('folder',),
    ),
    Case('analyze-mcap-no-metadata', 'analyze', _bag('mcap', _remove_metadata), (RECOVER,)),
    Case('analyze-mcap-truncated', 'analyze', _bag('mcap', _truncate), (RECOVER,)),
    Case('analyze-mcap-truncated-bare', 'analyze', _bag('mcap', _truncate, bare=True), (RECOVER,)),
    Case(
        'analyze-mcap-truncated-no-metadata',
        'analyze',
        _bag('mcap', lambda b: (_truncate(b), _remove_metadata(b))[0]),
        (RECOVER,),
    ),
    Case(
        'analyze-mcap-flipped-middle-record',
        'analyze',
        _bag('mcap', _mcap_break_middle_record),
        ('damaged',),
    ),
    Case('analyze-mcap-flipped-quarter', 'analyze', _bag('mcap', _flip(0.25, 4096)), ('damaged',)),
    Case('analyze-mcap-flipped-magic', 'analyze', _bag('mcap', _flip(0.0, 8)), ('MCAP',)),
    Case('analyze-mcap-summary-offset', 'analyze', _bag('mcap', _mcap_summary_offset), ()),
    Case('analyze-mcap-storage-removed', 'analyze', _bag('mcap', _remove_storage), ('mcap',)),
    Case('analyze-mcap-storage-empty', 'analyze', _bag('mcap', _storage_bytes(b'')), ('empty',)),
    Case('analyze-metadata-empty', 'analyze', _bag('mcap', _metadata(b'')), ('metadata.yaml',)),
    Case(
        'analyze-metadata-comment-only',
        'analyze',
        _bag('mcap', _metadata('# nothing\n')),
        ('metadata.yaml',),
    ),
    Case(
        'analyze-metadata-binary', 'analyze', _bag('mcap', _metadata(BINARY)), ('metadata.yaml',)
    ),
    Case(
        'analyze-metadata-latin-1', 'analyze', _bag('mcap', _metadata(LATIN1)), ('metadata.yaml',)
    ),
    Case(
        'analyze-metadata-list',
        'analyze',
        _bag('mcap', _metadata('- 1\n- 2\n')),
        ('metadata.yaml',),
    ),
    Case(
        'analyze-metadata-syntax',
        'analyze',
        _bag('mcap', _metadata('rosbag2_bagfile_information: {version: [\n')),
        ('metadata.yaml',),
    ),
    Case(
        'analyze-metadata-directory',
        'analyze',
        _bag('mcap', lambda b: ((b / 'metadata.yaml').unlink(), (b / 'metadata.yaml').mkdir())[0]),
        ('metadata.yaml',),
    ),
    Case(
        'analyze-sqlite-garbage', 'analyze', _bag('sqlite3', _storage_bytes(BINARY)), ('sqlite3',)
    ),
    Case('analyze-sqlite-truncated', 'analyze', _bag('sqlite3', _truncate), ()),
    Case('analyze-sqlite-flipped', 'analyze', _bag('sqlite3', _flip(0.5, 4096)), ()),
    Case('analyze-sqlite-empty', 'analyze', _bag('sqlite3', _storage_bytes(b'')), ()),
    Case(
        'analyze-sqlite-no-messages-table', 'analyze', _bag('sqlite3', _sqlite_drop_messages), ()
    ),
    Case('analyze-sqlite-no-metadata', 'analyze', _bag('sqlite3', _remove_metadata), (RECOVER,)),
    Case('analyze-plots-under-file', 'analyze', _plots_under_file, ()),
]


@pytest.mark.parametrize('case', CASES, ids=[c.id for c in CASES])
def test_bad_input_is_one_line_and_exit_2(
    case: Case, bags: Bags, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv, subject = case.build(tmp_path, bags)
    code = TOOLS[case.tool](argv)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert 'Traceback' not in err
    assert code == 2, err
    assert len(lines) == 1, err
    (line,) = lines
    assert str(subject) in line, line
    for word in case.says:
        assert word.lower() in line.lower(), line


def test_there_are_enough_cases() -> None:
    assert len(CASES) >= 40
    assert {c.tool for c in CASES} == set(TOOLS)


@pytest.mark.parametrize('fraction', [0.3, 0.5, 0.7])
def test_flipped_payload_bytes_never_give_a_traceback(
    fraction: float, bags: Bags, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The MCAP files carry no CRC, so bytes flipped inside a message's payload can read as other
    # values: a decode error (exit 2), a garbled stamp (reported as loss) or NaN (reported). Never
    # a traceback, and every stderr line is one of the tool's own.
    bag = bags.copy('mcap', tmp_path / 'bag')
    _flip(fraction, 16)(bag)
    code = analyze.main([str(bag)])
    err = capsys.readouterr().err
    assert 'Traceback' not in err and code in (0, 1, 2)
    assert all(
        line.startswith('suspension-analyze: ') for line in err.splitlines() if line.strip()
    )
