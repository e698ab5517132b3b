<?xml version="1.0"?>
<!-- The simulated ARIAC-2018-style cell behind its GEAR-like interface (/ariac/...), on sim time. -->
<launch>
  <arg name="trial" default="$(find agile_cell)/config/trials/default.yaml" doc="trial YAML"/>
  <arg name="gui" default="false" doc="show the PyBullet GUI"/>
  <arg name="real_time_factor" default="1.0" doc="sim s per wall s; 0 = as fast as it can"/>
  <arg name="score_log_path" default="" doc="also write the end-of-trial score block here"/>
  <arg name="print_score" default="true" doc="print the end-of-trial score block on stdout"/>
  <arg name="exit_on_done" default="false" doc="stop the node (and, required, the launch) at 'done'"/>
  <arg name="development_mode" default="true" doc="offer ARIAC's development-mode extras"/>
  <arg name="seed" default="0" doc="seed of the sensor noise"/>

  <param name="/use_sim_time" value="true"/>

  <node ns="ariac" name="cell" pkg="agile_cell" type="cell" output="screen" required="true">
    <param name="trial" value="$(arg trial)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="score_log_path" value="$(arg score_log_path)"/>
    <param name="print_score" value="$(arg print_score)"/>
    <param name="exit_on_done" value="$(arg exit_on_done)"/>
    <param name="development_mode" value="$(arg development_mode)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>
