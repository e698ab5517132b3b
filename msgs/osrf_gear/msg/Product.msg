# ARIAC product: type and pose in the shipping-box frame (osrf_gear/Product)
string type
geometry_msgs/Pose pose
