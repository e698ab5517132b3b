cmake_minimum_required(VERSION 3.0.2)
project(rosplan_dispatch_msgs)
# ROSPlan's dispatch messages, services and actions (KCL-Planning/ROSPlan master).
find_package(catkin REQUIRED COMPONENTS message_generation actionlib_msgs std_msgs diagnostic_msgs)
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES actionlib_msgs std_msgs diagnostic_msgs)
catkin_package(CATKIN_DEPENDS message_runtime actionlib_msgs std_msgs diagnostic_msgs)
