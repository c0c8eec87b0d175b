# The previous version of KUAVO's footPoseTargetTrajectories, without swingHeightTrajectory, as
# robots of that generation run it: the paper's own robot tree (wine3603/Polygmap, commit
# 5e1444731143f7d5519d78b1c9e3886bc5729d09, src/kuavo_msgs/msg/footPoseTargetTrajectories.msg).
# ROS MD5 sum 69f7e48d9a18b5c4756f9577aeefff25, the literal in that tree's controller
# (installed/lib/libhumanoid_interface.so). footPose and footPoses are the current ones (msg/).
float64[]    timeTrajectory
int32[]      footIndexTrajectory
footPose[]   footPoseTrajectory
footPoses[]  additionalFootPoseTrajectory
