cmake_minimum_required(VERSION 3.0.2)
project(osrf_gear)
# The ARIAC 2018 (GEAR 2.1.7) messages and services of the competition interface.
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs)
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)
catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs)
