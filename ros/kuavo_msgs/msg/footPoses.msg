# KUAVO's footPoses (LejuRobotics/kuavo-ros-opensource, src/kuavo_msgs/msg/footPoses.msg, commit
# 0330875fa4f499f3f9003362017d671ea0d9c0fb; MD5 2fad89e6e8a2f3c5d0ec891cc7c76c35).
# The swing waypoints of one target (only footPose is read).
footPose[] data
