"""Signal statistics used by every metric. Inputs are 1-D arrays of shape (N,), any unit."""

from __future__ import annotations

import numpy as np


def rms(x: np.ndarray) -> float:
    """Root mean square ``sqrt(mean(x^2))``, unit of x (seed 002 eq. 4.1, sampled)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        raise ValueError('rms of an empty signal')
    return float(np.sqrt(np.mean(x * x)))


def peak(x: np.ndarray) -> float:
    """Largest magnitude ``max |x|``, unit of x."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        raise ValueError('peak of an empty signal')
    return float(np.max(np.abs(x)))


def mptp(x: np.ndarray) -> float:
    """Maximum peak to peak ``max(x) - min(x)``, unit of x (seed 002 eq. 4.5)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        raise ValueError('mptp of an empty signal')
    return float(np.max(x) - np.min(x))


def improvement_percent(value: float, baseline: float) -> float:
    """Improvement of ``value`` over ``baseline`` in %, for metrics where lower is better.

    ``(baseline - value) / |baseline| * 100``: positive when ``value`` is lower (better) than the
    baseline, negative when it is worse. Seed 002 eq. 4.7 defines the magnitude
    ``|active - passive| / passive * 100`` and states the direction in words; we keep the sign
    so that a worse controller cannot read as an improvement. Undefined (NaN) for a zero baseline.
    """
    if baseline == 0.0:
        return float('nan')
    return (baseline - value) / abs(baseline) * 100.0
