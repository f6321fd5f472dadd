"""The fail-safe microbenchmark runs every row and prints a cost per call for each."""

from __future__ import annotations

import re

import pytest

from suspension_ros.benchmarking import failsafe_costs


def test_every_row_prints_a_cost(capsys: pytest.CaptureFixture[str]) -> None:
    failsafe_costs.main(number=50)
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 13
    for line in lines:
        cost = re.search(r'\s(-?\d+\.\d{3}) us', line)
        assert cost is not None, line
        assert float(cost.group(1)) > 0.0, line
