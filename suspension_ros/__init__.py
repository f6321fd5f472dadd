"""suspension_ros: active vehicle suspension as ROS 2 nodes, with a ROS-free core.

Sub-packages:

- :mod:`suspension_ros.core`: models, parameter schema and the offline loop (numpy/scipy only).
- :mod:`suspension_ros.metrics`: ride, road-holding and travel metrics on arrays.
- :mod:`suspension_ros.bags`: rosbag2 reading and writing through ``rosbags``.
- :mod:`suspension_ros.cli`: console scripts.
- :mod:`suspension_ros.nodes`: thin rclpy node shells (the only part that imports rclpy).
"""

__version__ = '0.1.0'
