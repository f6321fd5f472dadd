"""Improvement of a run's metrics over a baseline run's (seed 002 eq. 4.7, signed)."""

from __future__ import annotations

from suspension_ros.metrics.basic import improvement_percent
from suspension_ros.metrics.ride import HIGHER_IS_BETTER, LOWER_IS_BETTER


def improvements(metrics: dict[str, float], baseline: dict[str, float]) -> dict[str, float]:
    """Metric name -> improvement in % over ``baseline``; positive is better.

    For lower-is-better metrics ``(baseline - value) / |baseline| * 100``; for higher-is-better
    ones (minimum tire load) the sign is turned so that positive still means better. Metrics
    that are neither (actuator effort) get no improvement.
    """
    out: dict[str, float] = {}
    for name, value in metrics.items():
        if name not in baseline:
            continue
        if name in LOWER_IS_BETTER:
            out[name] = improvement_percent(value, baseline[name])
        elif name in HIGHER_IS_BETTER:
            out[name] = -improvement_percent(value, baseline[name])
    return out
