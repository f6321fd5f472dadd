"""Metric functions on arrays (numpy only, never rclpy)."""

from suspension_ros.metrics.basic import improvement_percent, mptp, peak, rms
from suspension_ros.metrics.comparison import improvements
from suspension_ros.metrics.ride import HIGHER_IS_BETTER, LOWER_IS_BETTER, dynamic_tire_load_n, ride_metrics, static_tire_load_n

__all__ = [
    'HIGHER_IS_BETTER',
    'LOWER_IS_BETTER',
    'dynamic_tire_load_n',
    'improvement_percent',
    'improvements',
    'mptp',
    'peak',
    'ride_metrics',
    'rms',
    'static_tire_load_n',
]
