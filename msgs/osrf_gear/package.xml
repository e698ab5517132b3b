<?xml version="1.0"?>
<package format="3">
  <name>osrf_gear</name>
  <version>0.1.0</version>
  <description>
    The ARIAC 2018 (GEAR 2.1.7) messages and services of the competition interface. Written for agile_cell from the published definitions: same fields, types, order and
    constants, so the MD5 sums equal the originals' and clients of the original package connect.
    Also GEAR's entry point scripts/gear.py (GEAR's command line), which runs agile_cell's cell node:
    it needs agile_cell built in the same workspace (not declared: agile_cell depends on this package).
  </description>
  <maintainer email="dev@agile-cell.example">agile_cell developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
</package>
