# KUAVO's footstep command on /humanoid_mpc_foot_pose_target_trajectories, field for field as the
# robot's SDK defines it (LejuRobotics/kuavo-ros-opensource, src/kuavo_msgs/msg/
# footPoseTargetTrajectories.msg, commit 0330875fa4f499f3f9003362017d671ea0d9c0fb). ROS MD5 sum
# 1ead1f233650869a3c090250fbdd7b77, the literal in the controller that subscribes to the topic
# (installed/lib/libhumanoid_interface.so of the same commit).
# One entry per target: its time (s from receipt), foot index (0 left, 1 right, 2 double support),
# poses, swing waypoints (may be empty) and swing height (m).
float64[]    timeTrajectory
int32[]      footIndexTrajectory
footPose[]   footPoseTrajectory
footPoses[]  additionalFootPoseTrajectory
float64[]    swingHeightTrajectory
