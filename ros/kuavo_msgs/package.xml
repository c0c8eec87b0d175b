<?xml version="1.0"?>
<!-- KUAVO's footstep messages, field for field as the robot's SDK defines them (sources in each
     .msg), so that polygmap_node's publisher and the robot's controller agree on the ROS MD5 sums.
     CMake generates the C++ headers and the Python module (cmake/PolygmapRosMsgs.cmake); this
     file lets `rosmsg show` find the definitions with <build>/ros_package on ROS_PACKAGE_PATH. -->
<package format="2">
  <name>kuavo_msgs</name>
  <version>0.1.0</version>
  <description>KUAVO humanoid footstep command messages (footPose, footPoses, footPoseTargetTrajectories and the 6-D variants).</description>
  <maintainer email="polygmap@example.org">polygmap</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
</package>
