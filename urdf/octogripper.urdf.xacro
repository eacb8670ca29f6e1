<?xml version="1.0"?>
<!-- The gripper on its own (robot_state_publisher, RViz, display.launch.py):

  xacro octogripper.urdf.xacro [prefix:=left/] [parent:=world] [gripper:=alpha_4_5|alpha_9]

With parent:=NAME the description starts at an empty link NAME with the gripper bolted to it
(xyz:=, rpy:=). In a robot's own description include octogripper.macro.xacro instead and call
the macro with the robot's flange as parent (that file says how). -->
<robot name="octogripper" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="prefix" default=""/>
  <xacro:arg name="parent" default=""/>
  <xacro:arg name="gripper" default="alpha_4_5"/>
  <xacro:arg name="xyz" default="0 0 0"/>
  <xacro:arg name="rpy" default="0 0 0"/>
  <xacro:include filename="octogripper.macro.xacro"/>
  <xacro:if value="${'$(arg parent)' != ''}">
    <link name="$(arg parent)"/>
  </xacro:if>
  <xacro:octogripper prefix="$(arg prefix)" parent="$(arg parent)" gripper="$(arg gripper)"
                     xyz="$(arg xyz)" rpy="$(arg rpy)"/>
</robot>
