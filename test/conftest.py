"""Test-wide settings: DDS stays on this machine, and every run gets its own random domain."""

from __future__ import annotations

import os
import random

# Set before any test imports rclpy or starts a node process (children inherit the environment).
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(random.SystemRandom().randint(1, 100))
