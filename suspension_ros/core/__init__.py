"""The ROS-free simulation core: models, parameter schema, scenario loading and the offline loop.

Never imports rclpy (a test enforces it), so analysis and offline runs work without ROS.
"""
