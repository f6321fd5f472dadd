"""Shared by the batch tests: the batch against ``simulate`` run one by one, channel by channel."""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import pytest

from suspension_ros.core.batch import compiled, simulate_batch
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.run_record import CHANNELS, RunRecord
from suspension_ros.core.scenario import Scenario, load_scenario

CONFIG = Path(__file__).resolve().parents[3] / 'config'

#: Relative tolerance of the equality to the one-by-one loop; the absolute tolerance of a
#: channel is this times the channel's largest magnitude (round-off, not physics).
RTOL = 1e-9


def config_scenario(name: str, *overrides: str) -> Scenario:
    """``config/<name>`` with ``overrides`` (``node:param:=value``)."""
    return load_scenario(CONFIG / name, overrides=list(overrides))


def assert_same_run(got: RunRecord, want: RunRecord, rtol: float = RTOL) -> None:
    """Every channel of ``got`` equals ``want``'s to round-off; label and static load too."""
    assert got.label == want.label
    assert got.static_tire_load_n == want.static_tire_load_n
    assert got.actuator_channels.keys() == want.actuator_channels.keys()
    assert len(got) == len(want)
    for name in CHANNELS:
        a, b = getattr(got, name), getattr(want, name)
        scale = float(np.max(np.abs(b))) if b.size else 0.0
        np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * scale, err_msg=name)


Check = Callable[..., list[RunRecord]]


@pytest.fixture(params=['numpy', 'compiled'])
def batch_kernels(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """The batch with its numpy forms only, then with the compiled block kernel (where numba is).

    ``SUSPENSION_ROS_NUMBA=0`` / ``1``: the kernel for every group it can do, however short.
    """
    from suspension_ros.core.offline.compiled import ENVIRONMENT_VARIABLE

    if request.param == 'numpy':
        monkeypatch.setenv(ENVIRONMENT_VARIABLE, '0')
    else:
        monkeypatch.setenv(ENVIRONMENT_VARIABLE, '1')
        if compiled._compile() is None:
            pytest.fail('numba (requirements.txt) missing or cannot compile the block kernel')
    return request.param


@pytest.fixture
def scenario() -> Callable[..., Scenario]:
    """``scenario(name, *overrides)``: ``config/<name>`` loaded with the overrides."""
    return config_scenario


@pytest.fixture
def same_run() -> Callable[..., None]:
    """``same_run(got, want)``: every channel equal to round-off (:func:`assert_same_run`)."""
    return assert_same_run


@pytest.fixture
def check_batch() -> Check:
    """``check(scenarios, duration_s)``: the batch's records, each asserted equal to simulate's."""

    def check(scenarios: Sequence[Scenario], duration_s: float | None = 1.5) -> list[RunRecord]:
        records = simulate_batch(scenarios, duration_s)
        assert len(records) == len(scenarios)
        for s, rec in zip(scenarios, records):
            assert_same_run(rec, simulate(s, duration_s))
        return records

    return check
