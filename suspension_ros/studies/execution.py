"""Where a study runs: this process, a pool of local processes, or a Dask distributed cluster.

Every way ships the same unit of work, :func:`~suspension_ros.studies.evaluate.evaluate_chunk`
on a chunk of variants, and puts the outcomes back in variant order, so the table is the same
whichever way ran it (the runs are deterministic; the draws are made before, in the caller).

- :func:`run_local` with one worker runs the chunks here, one after the other; with more, a
  ``concurrent.futures.ProcessPoolExecutor`` of that many processes (started with ``spawn``: a
  clean interpreter each, safe beside threads of the caller).
- :func:`run_dask` connects to a running scheduler (``tcp://host:port``) as a client and maps
  the chunks over its workers; ``dask`` and ``distributed`` are imported only then.

Chunks: by default about :data:`CHUNKS_PER_SLOT` chunks per worker thread, so that a slow chunk
does not leave the others idle at the end, while each chunk still holds many variants (what a
vectorised simulator needs).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import pkgutil
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from suspension_ros.core.errors import SuspensionError
from suspension_ros.studies.evaluate import VariantOutcome, VariantTask, evaluate_chunk

#: Chunks per worker thread when the chunk size is not given.
CHUNKS_PER_SLOT = 4

#: Called after each chunk with (variants done, variants in all).
Progress = Callable[[int, int], None]


class ExecutionError(SuspensionError):
    """The study could not be run where it was asked to (scheduler, workers, processes)."""


@dataclass(frozen=True)
class Execution:
    """How a study ran.

    ``mode``: ``single process``, ``local processes`` or ``dask``; ``slots``: the processes, or
    the cluster's worker threads; the chunks and their size; the scheduler's address (Dask).
    """

    mode: str
    slots: int
    chunks: int
    chunk_size: int
    scheduler: str | None = None

    def describe(self) -> str:
        """One line: ``12 chunks of up to 4 variants on 2 local processes``."""
        where = {
            'single process': 'in this process',
            'local processes': f'on {self.slots} local processes',
            'dask': f'on {self.slots} Dask worker threads at {self.scheduler}',
        }[self.mode]
        chunks = f'{self.chunks} chunk{"s" if self.chunks != 1 else ""}'
        size = f'{self.chunk_size} variant{"s" if self.chunk_size != 1 else ""}'
        return f'{chunks} of up to {size} {where}'


def default_workers() -> int:
    """The cores this process may run on (all of the machine's unless restricted)."""
    if hasattr(os, 'sched_getaffinity'):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def default_chunk_size(n_tasks: int, slots: int) -> int:
    """Variants per chunk: about :data:`CHUNKS_PER_SLOT` chunks per slot, at least one variant."""
    return max(1, math.ceil(n_tasks / (max(1, slots) * CHUNKS_PER_SLOT)))


def chunked(tasks: Sequence[VariantTask], size: int) -> list[list[VariantTask]]:
    """``tasks`` in consecutive chunks of ``size`` (the last one shorter)."""
    if size < 1:
        raise ExecutionError(f'--chunk-size {size}: must be at least 1')
    return [list(tasks[i : i + size]) for i in range(0, len(tasks), size)]


def _ordered(outcomes: list[VariantOutcome], n: int) -> list[VariantOutcome]:
    ordered = sorted(outcomes, key=lambda o: o.index)
    if len(ordered) != n:
        raise ExecutionError(f'{len(ordered)} outcomes came back for {n} variants')
    return ordered


def run_local(
    tasks: Sequence[VariantTask],
    metric_keys: Sequence[str],
    duration_s: float | None = None,
    *,
    workers: int,
    chunk_size: int | None = None,
    progress: Progress | None = None,
) -> tuple[list[VariantOutcome], Execution]:
    """Run the variants here (``workers`` 1) or on ``workers`` local processes.

    Returns
    -------
    (list of VariantOutcome, Execution)
        One outcome per task, in variant order; how it ran.

    Raises
    ------
    ExecutionError
        ``workers`` < 1, or a worker process died (killed, out of memory).
    """
    if workers < 1:
        raise ExecutionError(f'--workers {workers}: must be at least 1')
    size = chunk_size or default_chunk_size(len(tasks), workers)
    chunks = chunked(tasks, size)
    keys = tuple(metric_keys)
    done: list[VariantOutcome] = []
    if workers == 1 or len(chunks) <= 1:
        for chunk in chunks:
            done += evaluate_chunk(chunk, keys, duration_s)
            if progress is not None:
                progress(len(done), len(tasks))
        return _ordered(done, len(tasks)), Execution('single process', 1, len(chunks), size)
    slots = min(workers, len(chunks))
    pool = ProcessPoolExecutor(max_workers=slots, mp_context=multiprocessing.get_context('spawn'))
    try:
        futures = [pool.submit(evaluate_chunk, chunk, keys, duration_s) for chunk in chunks]
        for future in as_completed(futures):
            done += future.result()
            if progress is not None:
                progress(len(done), len(tasks))
    except BrokenProcessPool as exc:
        raise ExecutionError(
            f'a worker process died before its chunk was done ({exc}); it may have run out of '
            'memory: give fewer --workers or a smaller --chunk-size'
        ) from None
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return _ordered(done, len(tasks)), Execution('local processes', slots, len(chunks), size)


def _dask_hint(address: str) -> str:
    return (
        f'start a scheduler with "dask scheduler" (it prints its tcp:// address) and workers '
        f'with "dask worker {address}" on each machine (docs/studies.md), or leave out '
        '--scheduler to run on this machine'
    )


#: The unit of work every worker must be able to import (``pkgutil.resolve_name`` form).
WORK = f'{evaluate_chunk.__module__}:{evaluate_chunk.__name__}'


def _check_workers(client: Any, scheduler: str) -> None:
    """Refuse a cluster with a worker that cannot import the unit of work (:data:`WORK`).

    Asked with ``pkgutil.resolve_name``, a function of the standard library: a worker without
    this package can still unpickle the question, while a chunk of work it cannot unpickle
    would end the worker and leave the study waiting.
    """
    try:
        # The name of the function, not the function: the answer must unpickle here too.
        client.run(pkgutil.resolve_name, f'{WORK}.__name__')
    except ImportError as exc:
        raise ExecutionError(
            f'a Dask worker at {scheduler} cannot import {WORK.partition(":")[0]} ({exc}); '
            'install this package (the same version as here) on every worker, e.g. '
            '"pip install -e ." in a checkout with "pip install -r requirements.txt -c '
            'constraints.txt", and restart the workers'
        ) from None


def run_dask(
    tasks: Sequence[VariantTask],
    metric_keys: Sequence[str],
    duration_s: float | None = None,
    *,
    scheduler: str,
    chunk_size: int | None = None,
    progress: Progress | None = None,
    connect_timeout_s: float = 10.0,
) -> tuple[list[VariantOutcome], Execution]:
    """Run the variants on the workers of a running Dask scheduler at ``scheduler``.

    The workers need this package installed (the same version) and the scenario files at the
    same absolute paths; the chunks are mapped with ``pure=False`` (a study re-run is run again).

    Raises
    ------
    ExecutionError
        ``dask``/``distributed`` not installed, no scheduler at the address within
        ``connect_timeout_s``, no worker joined it within that time, a worker that cannot import
        this package, or a chunk lost with its worker.
    """
    try:
        from distributed import Client
        from distributed import wait as dask_wait
    except ImportError as exc:
        raise ExecutionError(
            f'--scheduler needs dask and distributed ({exc}); install them '
            '(pip install -r requirements.txt) or leave out --scheduler'
        ) from None
    try:
        client = Client(scheduler, timeout=connect_timeout_s, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ExecutionError(
            f'cannot reach a Dask scheduler at {scheduler} within {connect_timeout_s:g} s '
            f'({" ".join(str(exc).split()) or type(exc).__name__}); {_dask_hint(scheduler)}'
        ) from None
    with client:
        try:
            client.wait_for_workers(1, timeout=connect_timeout_s)
        except TimeoutError:
            raise ExecutionError(
                f'the Dask scheduler at {scheduler} has no worker (none joined within '
                f'{connect_timeout_s:g} s); {_dask_hint(scheduler)}'
            ) from None
        _check_workers(client, scheduler)
        slots = max(1, sum(client.nthreads().values()))
        size = chunk_size or default_chunk_size(len(tasks), slots)
        chunks = chunked(tasks, size)
        keys = tuple(metric_keys)
        futures = client.map(
            evaluate_chunk, chunks, metric_keys=keys, duration_s=duration_s, pure=False
        )
        done: list[VariantOutcome] = []
        pending = set(futures)
        try:
            while pending:
                try:
                    # wait() asks for the current client: this one, not a default one.
                    with client.as_current():
                        finished, pending = dask_wait(
                            pending, timeout=connect_timeout_s, return_when='FIRST_COMPLETED'
                        )
                except TimeoutError:
                    finished = set()
                for future in finished:
                    done += future.result()
                    if progress is not None:
                        progress(len(done), len(tasks))
                if not finished and not client.nthreads():
                    # Tasks wait for a worker for ever: give a restarting worker the connect
                    # time to come back, then say that none is left.
                    try:
                        client.wait_for_workers(1, timeout=connect_timeout_s)
                    except TimeoutError:
                        left = len(tasks) - len(done)
                        raise ExecutionError(
                            f'every worker left the Dask scheduler at {scheduler}, '
                            f'{left} of {len(tasks)} variants not done; check the workers\' '
                            f'logs and restart them; {_dask_hint(scheduler)}'
                        ) from None
        except SuspensionError:
            raise
        except Exception as exc:  # noqa: BLE001 - KilledWorker, a worker lost, a comm error
            raise ExecutionError(
                f'a chunk of the study failed on the Dask cluster at {scheduler}: '
                f'{type(exc).__name__}: {" ".join(str(exc).split())}; check the workers\' logs '
                '(Dask gives a chunk up when the workers running it die again and again, '
                'e.g. out of memory: then give a smaller --chunk-size)'
            ) from None
        finally:
            client.cancel(futures)
    return _ordered(done, len(tasks)), Execution('dask', slots, len(chunks), size, scheduler)
