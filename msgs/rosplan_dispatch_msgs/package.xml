<?xml version="1.0"?>
<package format="3">
  <name>rosplan_dispatch_msgs</name>
  <version>0.1.0</version>
  <description>
    ROSPlan's dispatch messages and services (KCL-Planning/ROSPlan master). Written for agile_cell from the published definitions: same fields, types, order and
    constants, so the MD5 sums equal the originals' and clients of the original package connect.
  </description>
  <maintainer email="dev@agile-cell.example">agile_cell developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <depend>diagnostic_msgs</depend>
</package>
