<?xml version="1.0"?>
<!-- The planning loop: generate, plan, parse, dispatch, replan until the KB's goals hold. -->
<launch>
  <arg name="node_name" default="rosplan_planning_loop"/>
  <arg name="knowledge_base" default="rosplan_knowledge_base"/>
  <arg name="autostart" default="true" doc="run when the peers are up (and again on new goals); false: call ~start"/>
  <arg name="max_replans" default="10"/>
  <arg name="wait_for_goals" default="true"/>
  <arg name="output_dir" default="" doc="if set, the last problem.pddl and plan.pddl are saved there"/>
  <arg name="data_path" default="" doc="folder for problem/plan files ('' = a fresh temporary folder)"/>
  <arg name="use_planning_params" default="true" doc="false: planning_server + parse_plan as the tutorials"/>
  <arg name="domain_path" default="" doc="the domain, to diagnose a problem without a plan"/>
  <arg name="resense_service" default="" doc="std_srvs/Trigger called before a replan after 'no plan'"/>

  <node name="$(arg node_name)" pkg="agile_cell" type="planning_loop" output="screen">
    <param name="knowledge_base" value="$(arg knowledge_base)"/>
    <param name="autostart" value="$(arg autostart)"/>
    <param name="max_replans" value="$(arg max_replans)"/>
    <param name="wait_for_goals" value="$(arg wait_for_goals)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="data_path" value="$(arg data_path)"/>
    <param name="use_planning_params" value="$(arg use_planning_params)"/>
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="resense_service" value="$(arg resense_service)"/>
  </node>
</launch>
