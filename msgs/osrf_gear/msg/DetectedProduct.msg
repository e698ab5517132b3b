# osrf_gear/DetectedProduct
string type
bool is_faulty
geometry_msgs/Pose pose
