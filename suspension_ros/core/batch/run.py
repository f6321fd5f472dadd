"""The batch's entry points: many scenarios in, one record (or error) per scenario out.

:func:`simulate_batch` is what a sweep or a tuner calls: the records of the scenarios in the
order given, each the record :func:`~suspension_ros.core.closed_loop.simulate` returns for it
(to round-off). The scenarios are sorted into groups that run vectorised together
(:mod:`suspension_ros.core.batch.variants`), in chunks of at most :data:`MAX_GROUP_VARIANTS`,
and the rest runs one by one through ``simulate``.

Divergence and other errors: a variant that diverges does not stop the others. Every scenario
runs; a variant the vectorised loop flags (non-finite values, a gas spring at zero volume) is
run again alone through ``simulate``, whose result is the variant's: normally the
:class:`~suspension_ros.core.closed_loop.DivergenceError` it raises, with its step, time and
variables (or, if ``simulate`` finishes after all, its record). :func:`simulate_batch` then
raises the error of the *first* failing scenario in the order given, as a loop of ``simulate``
calls would, as a :class:`~suspension_ros.core.batch.errors.VariantDivergenceError` naming the
variant's index and source; :func:`simulate_batch_outcomes` returns every scenario's record or
error instead, for a caller that wants the other records of a batch in which a few diverged.
"""

from __future__ import annotations

from typing import Hashable, Sequence

from suspension_ros.core.batch.errors import name_variant
from suspension_ros.core.batch.loop import run_group
from suspension_ros.core.batch.variants import Planner, Single, Variant
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.run_record import RunRecord
from suspension_ros.core.scenario import Scenario

#: Largest number of variants stepped together; a larger group runs in chunks of this size (the
#: per-step arrays of a chunk then stay in the processor's caches).
MAX_GROUP_VARIANTS = 1024

#: A scenario's result: its record, or the error ``simulate`` raised for it.
Outcome = RunRecord | SuspensionError


def simulate_batch(
    scenarios: Sequence[Scenario], duration_s: float | None = None
) -> list[RunRecord]:
    """Run every scenario offline; their records in the order given.

    Parameters
    ----------
    scenarios : sequence of Scenario
        The variants, e.g. one scenario file loaded with different overrides
        (:func:`~suspension_ros.core.scenario.load_scenario`). Any mix: scenarios that cannot
        run together run in separate groups or one by one.
    duration_s : float, optional
        Duration of every run, s; default each scenario's own ``duration_s``.

    Returns
    -------
    list of RunRecord
        ``records[i]`` is ``simulate(scenarios[i], duration_s)``'s record, to round-off
        (static tire load and label set as ``simulate`` sets them).

    Raises
    ------
    VariantDivergenceError
        A scenario diverged (the first in the order given that fails); ``variant`` is its index.
    SuspensionError
        Any other error ``simulate`` raises for that scenario (a note names the variant).
    """
    outcomes = simulate_batch_outcomes(scenarios, duration_s)
    records: list[RunRecord] = []
    for outcome in outcomes:
        if isinstance(outcome, SuspensionError):
            raise outcome
        records.append(outcome)
    return records


def simulate_batch_outcomes(
    scenarios: Sequence[Scenario], duration_s: float | None = None
) -> list[Outcome]:
    """Run every scenario; per scenario its record or the error ``simulate`` raised for it.

    As :func:`simulate_batch`, but an error is returned in the scenario's place instead of
    raised (a :class:`~suspension_ros.core.batch.errors.VariantDivergenceError` for a
    divergence), and the other scenarios' records are returned with it.
    """
    count = len(scenarios)
    planner = Planner()
    outcomes: list[Outcome | None] = [None] * count
    groups: dict[Hashable, list[Variant]] = {}
    singles: list[Single] = []
    for i, scenario in enumerate(scenarios):
        planned = planner.plan(i, scenario, duration_s)
        if isinstance(planned, Single):
            singles.append(planned)
        else:
            groups.setdefault(planned.group, []).append(planned)
    for variants in groups.values():
        for start in range(0, len(variants), MAX_GROUP_VARIANTS):
            chunk = variants[start : start + MAX_GROUP_VARIANTS]
            result = run_group(chunk)
            for v, record in zip(chunk, result.records):
                outcomes[v.index] = (
                    record
                    if record is not None
                    else _alone(v.index, v.scenario, duration_s, count)
                )
    for single in singles:
        outcomes[single.index] = _alone(single.index, single.scenario, duration_s, count)
    done = [o for o in outcomes if o is not None]
    assert len(done) == count, 'simulate_batch_outcomes: a scenario got no outcome'
    return done


def _alone(index: int, scenario: Scenario, duration_s: float | None, count: int) -> Outcome:
    """``simulate`` of one scenario: its record, or its error named as variant ``index``."""
    try:
        return simulate(scenario, duration_s)
    except SuspensionError as exc:
        return name_variant(exc, index, count, scenario.source)
