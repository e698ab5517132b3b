<?xml version="1.0"?>
<!-- The simulated ARIAC-2018-style cell behind its GEAR-like interface (/ariac/...), on sim time. -->
<launch>
  <arg name="trial" default="$(find agile_cell)/config/trials/default.yaml" doc="trial YAML"/>
  <arg name="gui" default="false" doc="show the PyBullet GUI"/>
  <arg name="real_time_factor" default="1.0" doc="sim s per wall s; 0 = as fast as it can"/>
  <arg name="planning_real_time_factor" default="1.0" doc="no faster than this while the planner runs (0 = no cap): planning costs its wall time in sim time"/>
  <arg name="init_real_time_factor" default="0" doc="no faster than this until the competition starts (0 = no cap)"/>
  <arg name="score_log_path" default="" doc="also write the end-of-trial score block here"/>
  <arg name="print_score" default="true" doc="print the end-of-trial score block on stdout"/>
  <arg name="exit_on_done" default="false" doc="stop the node (and, required, the launch) at 'done'"/>
  <arg name="development_mode" default="true" doc="GEAR's development mode: submit_shipment, current_score, material_locations, clear_shipping_box (the node alone defaults to competition mode, as GEAR does)"/>
  <arg name="seed" default="0" doc="seed of the sensor noise"/>
  <arg name="rviz" default="false" doc="open RViz (config/cell.rviz; needs a display)"/>
  <arg name="robot_state" default="$(arg rviz)" doc="robot_state_publisher: the arm's links in TF"/>

  <param name="/use_sim_time" value="true"/>

  <node ns="ariac" name="cell" pkg="agile_cell" type="cell" output="screen" required="true">
    <param name="trial" value="$(arg trial)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="planning_real_time_factor" value="$(arg planning_real_time_factor)"/>
    <param name="init_real_time_factor" value="$(arg init_real_time_factor)"/>
    <param name="score_log_path" value="$(arg score_log_path)"/>
    <param name="print_score" value="$(arg print_score)"/>
    <param name="exit_on_done" value="$(arg exit_on_done)"/>
    <param name="development_mode" value="$(arg development_mode)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>

  <!-- RViz: the UR10 from robot_description (the URDF the cell generates) through
       robot_state_publisher on /ariac/joint_states, the scene on /ariac/cell/markers. -->
  <group if="$(arg robot_state)">
    <param name="robot_description" textfile="$(find agile_cell)/src/agile_cell/sim/urdf/ur10_rail.urdf"/>
    <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher">
      <remap from="joint_states" to="/ariac/joint_states"/>
    </node>
  </group>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find agile_cell)/config/cell.rviz"/>
</launch>
