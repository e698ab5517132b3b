<?xml version="1.0"?>
<!-- The ROSPlan-equivalent parsing interface: planner text -> EsterelPlan (default) or CompletePlan. -->
<launch>
  <arg name="node_name" default="rosplan_parsing_interface" doc="node name (prefix of its services)"/>
  <arg name="knowledge_base" default="rosplan_knowledge_base"/>
  <arg name="domain_path" default="" doc="PDDL domain ('' = the KB's operators)"/>
  <arg name="planner_topic" default="/rosplan_planner_interface/planner_output"/>
  <arg name="plan_type" default="esterel" doc="esterel (EsterelPlan) or simple (CompletePlan)"/>
  <arg name="epsilon_time" default="0.01"/>

  <node name="$(arg node_name)" pkg="agile_cell" type="parsing_interface" output="screen"
        respawn="true" respawn_delay="1">
    <param name="knowledge_base" value="$(arg knowledge_base)"/>
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="planner_topic" value="$(arg planner_topic)"/>
    <param name="plan_type" value="$(arg plan_type)"/>
    <param name="epsilon_time" value="$(arg epsilon_time)"/>
  </node>
</launch>
