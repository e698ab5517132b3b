# Logical camera output: model poses in the camera frame, camera pose in world (osrf_gear/LogicalCameraImage)
Model[] models
geometry_msgs/Pose pose
