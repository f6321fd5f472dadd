"""core/units: integer-ns stamps and builtin_interfaces/Time (sec, nanosec)."""

from __future__ import annotations

import pytest

from suspension_ros.core import closed_loop
from suspension_ros.core.units import NS_PER_S, sec_nanosec, stamp_ns, step_ns


@pytest.mark.parametrize(
    ('ns', 'sec', 'nanosec'),
    [
        (0, 0, 0),
        (1, 0, 1),
        (NS_PER_S - 1, 0, 999_999_999),
        (NS_PER_S, 1, 0),
        (1_700_000_000_123_456_789, 1_700_000_000, 123_456_789),
        # Before the epoch: sec goes negative, nanosec stays in [0, 1 s) as Time requires.
        (-1, -1, 999_999_999),
        (-NS_PER_S - 5, -2, 999_999_995),
    ],
)
def test_stamps_split_and_join_exactly(ns: int, sec: int, nanosec: int) -> None:
    assert sec_nanosec(ns) == (sec, nanosec)
    assert stamp_ns(sec, nanosec) == ns


def test_step_stamps_are_exact_at_any_length() -> None:
    # k * dt for 1 kHz over a day: no float in the way.
    dt_ns = 1_000_000
    for k in (0, 1, 999, 1000, 86_400_000):
        assert stamp_ns(*sec_nanosec(k * dt_ns)) == k * dt_ns


@pytest.mark.parametrize(
    ('time_step_s', 'expected_ns'),
    [
        (0.001, 1_000_000),
        (0.0005, 500_000),
        # 0.1 + 0.2 is 0.30000000000000004 s: the nearest integer ns, not a truncation.
        ((0.1 + 0.2) / 100, 3_000_000),
        (0.0009999999999, 1_000_000),
        (2.5e-9, 2),  # round half to even, as round() does
    ],
)
def test_step_ns_is_the_nearest_integer_ns(time_step_s: float, expected_ns: int) -> None:
    assert step_ns(time_step_s) == expected_ns
    # The offline loop's name for it is the same function: both sides stamp k * step_ns.
    assert closed_loop.step_ns is step_ns
