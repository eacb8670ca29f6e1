<?xml version="1.0"?>
<!-- The octopus-arm gripper as a xacro macro, to include in a robot's description:

  <xacro:include filename="$(find octogripper_ros)/urdf/octogripper.macro.xacro"/>
  <xacro:octogripper prefix="" parent="tool0" gripper="alpha_4_5" xyz="0 0 0" rpy="0 0 0"/>

  prefix   put before every link and joint name: two grippers on one robot ("left/", "right/").
           The base link is ${prefix}octogripper: the driver's frame_id (its default,
           <namespace>/octogripper, is this link with prefix:=<namespace>/).
  parent   the link it is bolted to (a flange); "" = none (the base link is a root).
  gripper  alpha_4_5 or alpha_9: which arm (urdf/octogripper_dimensions.yaml, from the model).
  xyz rpy  where the arm's base sits on the parent.

Frames: x along the unbent arm (base to tip), y toward the suckers, the side it curls to; the
frame of the driver's arm_shape marker. The arm is a chain of segments (cylinders of the
silicone's mean radius, mass and inertia of Mold Star 30), each hinged about z at its base on
${prefix}octogripper_bend_<i> (1 = at the base), limits 0 .. the model's bend at its highest
pressure; driver_node publishes them on joint_states from the measured inflation.
${prefix}octogripper_joint [0, 1] is the gripper action's position (0 open, 1 curled: measured
inflation / the wrap pressure); its child link is a frame with no geometry. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- read now, while this file is the one being read: the path is relative to it -->
  <xacro:property name="octogripper_dims" lazy_eval="false"
                  value="${xacro.load_yaml('octogripper_dimensions.yaml')}"/>

  <xacro:macro name="octogripper_segments" params="prefix parent segments index">
    <xacro:if value="${len(segments) > 0}">
      <xacro:property name="seg" value="${segments[0]}"/>
      <joint name="${prefix}octogripper_bend_${index}" type="revolute">
        <parent link="${parent}"/>
        <child link="${prefix}octogripper_segment_${index}"/>
        <xacro:if value="${index == 1}">
          <origin xyz="0 0 0" rpy="0 0 0"/>
        </xacro:if>
        <xacro:unless value="${index == 1}">
          <origin xyz="${seg['length']} 0 0" rpy="0 0 0"/>
        </xacro:unless>
        <axis xyz="0 0 1"/>
        <limit lower="0.0" upper="${seg['bend_limit']}" effort="10.0" velocity="20.0"/>
      </joint>
      <link name="${prefix}octogripper_segment_${index}">
        <visual>
          <origin xyz="${seg['length'] / 2} 0 0" rpy="0 ${pi / 2} 0"/>
          <geometry><cylinder radius="${seg['radius']}" length="${seg['length']}"/></geometry>
          <material name="${prefix}octogripper_silicone"/>
        </visual>
        <collision>
          <origin xyz="${seg['length'] / 2} 0 0" rpy="0 ${pi / 2} 0"/>
          <geometry><cylinder radius="${seg['radius']}" length="${seg['length']}"/></geometry>
        </collision>
        <inertial>
          <origin xyz="${seg['com_x']} 0 0" rpy="0 0 0"/>
          <mass value="${seg['mass']}"/>
          <inertia ixx="${seg['ixx']}" ixy="0" ixz="0" iyy="${seg['iyy']}" iyz="0"
                   izz="${seg['iyy']}"/>
        </inertial>
      </link>
      <xacro:octogripper_segments prefix="${prefix}" segments="${segments[1:]}"
                                  parent="${prefix}octogripper_segment_${index}"
                                  index="${index + 1}"/>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="octogripper" params="prefix:='' parent:='' gripper:=alpha_4_5
                                          xyz:='0 0 0' rpy:='0 0 0'">
    <xacro:if value="${gripper not in octogripper_dims}">
      ${xacro.fatal("octogripper: gripper '" + gripper + "' is not one of "
                    + ', '.join(python.sorted(octogripper_dims)))}
    </xacro:if>
    <!-- one per prefix: urdfdom (robot_state_publisher, MoveIt, RViz) refuses a robot whose
         top-level materials share a name, so two grippers need two -->
    <material name="${prefix}octogripper_silicone"><color rgba="0.90 0.45 0.35 1.0"/></material>
    <link name="${prefix}octogripper"/>
    <xacro:if value="${parent != ''}">
      <joint name="${prefix}octogripper_mount" type="fixed">
        <parent link="${parent}"/>
        <child link="${prefix}octogripper"/>
        <origin xyz="${xyz}" rpy="${rpy}"/>
      </joint>
    </xacro:if>
    <joint name="${prefix}octogripper_joint" type="revolute">
      <parent link="${prefix}octogripper"/>
      <child link="${prefix}octogripper_wrap"/>
      <axis xyz="0 0 1"/>
      <limit lower="0.0" upper="1.0" effort="10.0" velocity="10.0"/>
    </joint>
    <link name="${prefix}octogripper_wrap"/>
    <xacro:octogripper_segments prefix="${prefix}" parent="${prefix}octogripper" index="1"
                                segments="${octogripper_dims[gripper]['segments']}"/>
  </xacro:macro>
</robot>
