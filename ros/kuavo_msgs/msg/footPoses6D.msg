# KUAVO's footPoses6D (LejuRobotics/kuavo-ros-opensource, branch dev, src/kuavo_msgs/msg/
# footPoses6D.msg, commit 81bf978c9fd7bb00063c9db07eefd82e255aa4d6; MD5
# 3e903804b9d53336feca78ed34b5b2fb).
footPose6D[] data
