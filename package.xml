<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>suspension_ros</name>
  <version>0.1.0</version>
  <description>
    Active vehicle suspension for ROS 2: road generator, quarter-car plant, pneumatic or hydraulic
    actuator and controller as separate rclpy nodes at 1 kHz, configured from YAML, recorded to
    rosbag2 bags and analysed offline for ride comfort, road holding and suspension travel.
  </description>
  <maintainer email="maintainers@suspension-ros.invalid">suspension_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- ROS packages the code imports (nodes, parameters, diagnostics, the benchmark's reference
       chain, the share/ lookup, the vehicle speed: nav_msgs/Odometry or
       geometry_msgs/TwistStamped), and std_msgs, whose Header every loop message carries -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <!-- Python libraries; rosbags (bag writing, reading, recovery; it brings lz4 and zstd) is
       installed by rosdep through pip -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- dask and distributed (suspension-study on a Dask cluster, its scheduler option) have no
       rosdep key: install them with pip, pinned in requirements.txt
       (pip install dask==2026.11.0 distributed==2026.11.0); without them suspension-study runs
       on the local cores, and says what to install when given a scheduler -->
  <!-- numba (the offline fast loop's kernels compiled; without it they run in Python, with the
       same results; the tests of the compiled kernels need it): pip install numba==0.68.1, or
       Debian's python3-numba -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
