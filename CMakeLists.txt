cmake_minimum_required(VERSION 3.0.2)
project(agile_cell)

find_package(catkin REQUIRED COMPONENTS
  rospy message_generation std_msgs std_srvs geometry_msgs sensor_msgs
  trajectory_msgs diagnostic_msgs rosgraph_msgs tf2_msgs)

catkin_python_setup()

# agile_cell's own messages (msg/). ARIAC's and ROSPlan's types are in their own packages with
# their original names (msgs/osrf_gear, msgs/rosplan_knowledge_msgs, msgs/rosplan_dispatch_msgs).
# Listed, not globbed: a new message file then changes this file, and CMake runs again.
add_message_files(DIRECTORY msg FILES
  CellBox.msg CellModel.msg CellPart.msg CellSlot.msg CellStray.msg PlanningCycle.msg WorldChange.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs trajectory_msgs diagnostic_msgs)

catkin_package(CATKIN_DEPENDS message_runtime rospy std_msgs std_srvs geometry_msgs
  sensor_msgs trajectory_msgs diagnostic_msgs rosgraph_msgs tf2_msgs)

# Python entry points: every executable file in scripts/ except shell helpers.
file(GLOB AGILE_CELL_SCRIPTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} scripts/*)
list(FILTER AGILE_CELL_SCRIPTS EXCLUDE REGEX "\\.sh$")
catkin_install_python(PROGRAMS ${AGILE_CELL_SCRIPTS}
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch config pddl DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB AGILE_CELL_ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/rostest/*.test)
  foreach(T ${AGILE_CELL_ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()
