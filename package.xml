<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>octogripper_ros</name>
  <version>0.1.0</version>
  <description>ROS 2 driver, task controller and simulated hardware for octopus-arm-inspired
    tapered soft grippers with vacuum suckers.</description>
  <maintainer email="octogripper@example.com">octogripper_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Exactly what the code imports (test/test_package_layout.py checks it). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <exec_depend>xacro</exec_depend>
  <!-- started by launch/display.launch.py -->
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz2</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-colcon-common-extensions</test_depend>
  <test_depend>action_msgs</test_depend>
  <test_depend>builtin_interfaces</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>test_msgs</test_depend>
  <test_depend>urdfdom_py</test_depend>
  <test_depend>python3-rosbags-pip</test_depend>
  <!-- The firmware tests build firmware/ (test/conftest.py; skipped with one line without these):
       gcc for the host build, gcc-avr and avr-libc (rosdep keys) for the ATmega2560 ELF, and
       simavr, libsimavr-dev, libsimavrparts1, libelf-dev for the emulated MCU (Debian packages
       with no rosdep key: `make firmware-deps` installs them). `make flash` needs avrdude. -->
  <test_depend>gcc-avr</test_depend>
  <test_depend>avr-libc</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
