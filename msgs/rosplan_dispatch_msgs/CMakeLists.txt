cmake_minimum_required(VERSION 3.0.2)
project(rosplan_dispatch_msgs)
# ROSPlan's dispatch messages and services (KCL-Planning/ROSPlan master).
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs diagnostic_msgs)
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
generate_messages(DEPENDENCIES std_msgs diagnostic_msgs)
catkin_package(CATKIN_DEPENDS message_runtime std_msgs diagnostic_msgs)
