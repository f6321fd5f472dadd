"""rclpy message <-> contract conversion: the only place the nodes touch message fields."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState

from suspension_ros.contract import JointStateFields, joint_state_fields

NS_PER_S = 1_000_000_000


def time_msg(stamp_ns: int) -> Time:
    """builtin_interfaces/Time of an integer nanosecond stamp (exact)."""
    return Time(sec=stamp_ns // NS_PER_S, nanosec=stamp_ns % NS_PER_S)


def stamp_ns_of(msg: JointState | Imu) -> int:
    """Header stamp of a message in integer nanoseconds."""
    return msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec


def joint_state(fields: JointStateFields, stamp_ns: int) -> JointState:
    msg = JointState()
    msg.header.stamp = time_msg(stamp_ns)
    msg.name = list(fields.name)
    msg.position = list(fields.position)
    msg.velocity = list(fields.velocity)
    msg.effort = list(fields.effort)
    return msg


def fields_of(msg: JointState) -> JointStateFields:
    return joint_state_fields(msg.name, msg.position, msg.velocity, msg.effort)


def imu(specific_force_z_m_s2: float, stamp_ns: int, frame_id: str) -> Imu:
    """Body IMU: only linear_acceleration.z is measured (a quarter car has no other motion).

    Per the sensor_msgs/Imu rules: orientation and angular velocity are not provided (element 0
    of their covariance is -1); the acceleration covariance is unknown (all zeros).
    """
    msg = Imu()
    msg.header.stamp = time_msg(stamp_ns)
    msg.header.frame_id = frame_id
    msg.orientation_covariance[0] = -1.0
    msg.angular_velocity_covariance[0] = -1.0
    msg.linear_acceleration.z = specific_force_z_m_s2
    return msg


def clock(stamp_ns: int) -> Clock:
    return Clock(clock=time_msg(stamp_ns))


def fluid_pressure(pressure_pa: float, stamp_ns: int, chamber: str) -> FluidPressure:
    """Absolute chamber pressure; variance unknown (0), frame_id names the chamber."""
    msg = FluidPressure()
    msg.header.stamp = time_msg(stamp_ns)
    msg.header.frame_id = chamber
    msg.fluid_pressure = pressure_pa
    return msg
