# KUAVO's 6-D footstep command on /humanoid_mpc_foot_pose_6d_target_trajectories
# (LejuRobotics/kuavo-ros-opensource, branch dev, src/kuavo_msgs/msg/
# footPose6DTargetTrajectories.msg, commit 81bf978c9fd7bb00063c9db07eefd82e255aa4d6). ROS MD5 sum
# 0d3083075c75f61a03150e42af0846c2, the literal in that commit's controller
# (installed/lib/libhumanoid_interface.so). insertTime: the time a command is inserted while
# climbing continuously (0: not given).
float64[]      timeTrajectory
int32[]        footIndexTrajectory
footPose6D[]   footPoseTrajectory
footPoses6D[]  additionalFootPoseTrajectory
float64[]      swingHeightTrajectory
float64        insertTime
