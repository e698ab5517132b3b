# A model seen by a logical camera (osrf_gear/Model)
string type
geometry_msgs/Pose pose
