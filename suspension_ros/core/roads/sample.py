"""What a road profile reports, and the interface every profile has.

Kept apart from :mod:`suspension_ros.core.roads.factory` (which selects a profile from parameters)
so that the profile modules can use these types without importing the selection; ``road``
re-exports both, so ``from suspension_ros.core.roads.factory import RoadSample`` stays the public
spelling.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class RoadSample:
    """Road at one instant: height (m, z up) and rate (m/s)."""

    height_m: float
    rate_m_s: float


class RoadProfile(Protocol):
    """A road: ``sample(t)`` at time t (s) since the start of the run."""

    def sample(self, time_s: float) -> RoadSample: ...


class RunSampled(Protocol):
    """A road that can sample a whole run at once, bit for bit as ``sample`` per step.

    ``sample_times(times_s)`` returns (heights m, rates m/s), arrays of the shape of ``times_s``
    (s), whose every element is the float ``sample(t).height_m`` / ``.rate_m_s`` gives. The
    offline loop's fast path samples the run this way; a profile without the method is sampled
    step by step.
    """

    def sample_times(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


def sample_where(
    profile: RoadProfile,
    times_s: np.ndarray,
    active: np.ndarray,
    height_m: float = 0.0,
    rate_m_s: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """(heights m, rates m/s) at ``times_s``: ``profile.sample(t)`` where ``active``.

    Elsewhere the constant (``height_m``, ``rate_m_s``).
    For a profile whose feature occupies a window of the run (a bump, a step's ramp): only the
    samples inside it cost a Python call, and each is the very float ``sample`` gives.
    """
    heights = np.full(times_s.shape, height_m)
    rates = np.full(times_s.shape, rate_m_s)
    for i in np.flatnonzero(active).tolist():
        s = profile.sample(float(times_s[i]))
        heights[i] = s.height_m
        rates[i] = s.rate_m_s
    return heights, rates
