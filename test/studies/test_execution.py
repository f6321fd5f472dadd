"""Where a study runs: chunks, this process against local processes, an absent scheduler."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest
from distributed import LocalCluster

from suspension_ros.studies.evaluate import VariantTask
from suspension_ros.studies.execution import (
    Execution,
    ExecutionError,
    chunked,
    default_chunk_size,
    run_dask,
    run_local,
)

CONFIG = str(Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml')
KEYS = ('wk_rms_m_s2', 'dynamic_tire_load_ratio', 'max_suspension_travel_m')


def _tasks() -> list[VariantTask]:
    return [
        VariantTask(
            i,
            CONFIG,
            (
                'road_generator:start_time_s:=0.1',
                f'quarter_car_plant:sprung_mass_kg:={250.0 + 20.0 * i}',
            ),
        )
        for i in range(5)
    ]


def test_chunks() -> None:
    tasks = _tasks()
    assert [len(c) for c in chunked(tasks, 2)] == [2, 2, 1]
    assert [t.index for c in chunked(tasks, 2) for t in c] == [0, 1, 2, 3, 4]
    assert default_chunk_size(100, 2) == 13 and default_chunk_size(1, 8) == 1
    with pytest.raises(ExecutionError, match='--chunk-size 0'):
        chunked(tasks, 0)


def test_local_processes_give_the_numbers_of_this_process() -> None:
    tasks = _tasks()
    seen: list[tuple[int, int]] = []
    here, how_here = run_local(
        tasks, KEYS, 0.5, workers=1, chunk_size=2, progress=lambda *a: seen.append(a)
    )
    there, how_there = run_local(tasks, KEYS, 0.5, workers=2, chunk_size=2)
    assert how_here == Execution('single process', 1, 3, 2)
    assert how_there == Execution('local processes', 2, 3, 2)
    assert [o.index for o in there] == [0, 1, 2, 3, 4]
    assert here == there and all(o.ok for o in here)
    assert seen == [(2, 5), (4, 5), (5, 5)]
    # A heavier body, a softer ride: the variants differ as the masses do.
    comfort = [o.metrics['wk_rms_m_s2'] for o in here]
    assert comfort == sorted(comfort, reverse=True)
    assert 'on 2 local processes' in how_there.describe()


def test_no_scheduler_at_the_address_is_an_error_that_says_how() -> None:
    with socket.socket() as sock:
        sock.bind(('127.0.0.1', 0))
        port = sock.getsockname()[1]
    address = f'tcp://127.0.0.1:{port}'
    with pytest.raises(ExecutionError) as info:
        run_dask(_tasks(), KEYS, 0.5, scheduler=address, connect_timeout_s=1.0)
    message = str(info.value)
    assert f'cannot reach a Dask scheduler at {address}' in message
    assert 'dask scheduler' in message and f'dask worker {address}' in message


def test_bad_worker_count() -> None:
    with pytest.raises(ExecutionError, match='--workers 0'):
        run_local(_tasks(), KEYS, 0.5, workers=0)


#: A worker preload that hides this package's studies, as on a worker where it is not installed.
HIDE_STUDIES = '''
import sys


class _Hide:
    def find_spec(self, name, path=None, target=None):
        if name == 'suspension_ros.studies' or name.startswith('suspension_ros.studies.'):
            raise ModuleNotFoundError(f'No module named {name!r}', name=name)
        return None


sys.meta_path.insert(0, _Hide())
'''

#: A worker preload whose unit of work ends the worker process (as the out-of-memory killer would).
CRASH_IN_CHUNK = '''
import os

import suspension_ros.studies.evaluate as evaluate


def _die(*args, **kwargs):
    os._exit(9)


evaluate.evaluate_chunk = _die
'''


def _cluster(tmp_path: Path, preload: str) -> LocalCluster:
    script = tmp_path / 'preload_for_test.py'
    script.write_text(preload)
    return LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=True,
        host='127.0.0.1',
        dashboard_address=None,
        preload=[str(script)],
    )


def test_a_worker_without_the_package_is_named_before_any_work(tmp_path: Path) -> None:
    with _cluster(tmp_path, HIDE_STUDIES) as cluster:
        with pytest.raises(ExecutionError) as info:
            run_dask(_tasks(), KEYS, 0.5, scheduler=cluster.scheduler_address)
    message = str(info.value)
    assert 'cannot import suspension_ros.studies.evaluate' in message
    assert 'install this package' in message and 'restart the workers' in message


def test_a_worker_that_dies_in_its_chunk_ends_the_study_with_an_error(tmp_path: Path) -> None:
    with _cluster(tmp_path, CRASH_IN_CHUNK) as cluster:
        with pytest.raises(ExecutionError) as info:
            run_dask(
                _tasks()[:1],
                KEYS,
                0.5,
                scheduler=cluster.scheduler_address,
                connect_timeout_s=20.0,
            )
    message = str(info.value)
    # Dask restarts the worker and retries the chunk, then gives it up (KilledWorker); on a busy
    # machine a restart can take longer than the wait for a worker, and then none is left.
    killed = 'failed on the Dask cluster' in message and 'KilledWorker' in message
    assert killed or 'every worker left the Dask scheduler' in message, message
    assert 'smaller --chunk-size' in message or 'restart them' in message
