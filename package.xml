<?xml version="1.0"?>
<package format="3">
  <name>agile_cell</name>
  <version>0.1.0</version>
  <description>
    An ARIAC-2018-style robot cell (PyBullet) behind a GEAR-like ROS interface, planned by a
    ROSPlan-equivalent PDDL 2.1 planning system (LPG-td 1.4) with automatic replanning.
  </description>
  <maintainer email="dev@agile-cell.example">agile_cell developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>rospy</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_msgs</depend>
  <exec_depend>osrf_gear</exec_depend>
  <exec_depend>rosplan_knowledge_msgs</exec_depend>
  <exec_depend>rosplan_dispatch_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>genpy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>image_view</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosservice</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
