# KUAVO's footPose, field for field as the robot's SDK defines it (LejuRobotics/kuavo-ros-opensource,
# src/kuavo_msgs/msg/footPose.msg, commit 0330875fa4f499f3f9003362017d671ea0d9c0fb). Comments do
# not enter the ROS MD5 sum (b0acb7ad1ed1ee5a0a630b91b650f49a).
# One target: the swing foot's sole pose and the torso pose, each x, y, z (m), yaw (rad).
float64[4] footPose
float64[4] torsoPose
