<?xml version="1.0"?>
<!-- Lets roslaunch find polygmap's launch files, RViz config and executables: CMake links this
     folder's launch/ and rviz/ and the built binaries into <build>/ros_package (README, "Running
     on a robot"); put that folder on ROS_PACKAGE_PATH. Not a catkin build: CMake builds polygmap. -->
<package format="2">
  <name>polygmap</name>
  <version>0.1.0</version>
  <description>Perceptive stair climbing for humanoid robots: the ROS 1 node around the polygmap pipeline.</description>
  <maintainer email="polygmap@example.org">polygmap</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>roscpp</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
</package>
