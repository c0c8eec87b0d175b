# KUAVO's footPose6D (LejuRobotics/kuavo-ros-opensource, branch dev, src/kuavo_msgs/msg/
# footPose6D.msg, commit 81bf978c9fd7bb00063c9db07eefd82e255aa4d6; MD5
# 58ba1672b41a691b628118f3d11a4edd). Sole and torso pose: x, y, z (m), yaw, pitch, roll (rad), the
# order the SDK's own stair planner fills ([x, y, z, yaw] + [pitch, roll]).
float64[6] footPose6D
float64[6] torsoPose6D
