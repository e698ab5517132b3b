cmake_minimum_required(VERSION 3.0.2)
project(osrf_gear)
# The ARIAC 2018 (GEAR 2.1.7) messages and services of the competition interface, and GEAR's
# entry point gear.py (scripts/), which runs agile_cell's cell node: GEAR's tests and launch files
# start the simulator as <node pkg="osrf_gear" type="gear.py">.
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs)
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)
catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs)
# The devel-space relay runs the script with the workspace's python, which finds agile_cell's
# python package in the same devel space. agile_cell is not declared a dependency: it depends on
# these messages, and catkin refuses the cycle.
catkin_install_python(PROGRAMS scripts/gear.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
