"""Where a study runs: chunks, this process against local processes, an absent scheduler."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest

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
