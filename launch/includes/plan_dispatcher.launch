<?xml version="1.0"?>
<!-- The ROSPlan-equivalent plan dispatcher (esterel or simple), with per-action timeouts on by default. -->
<launch>
  <arg name="node_name" default="rosplan_plan_dispatcher" doc="node name (prefix of its services and topics)"/>
  <arg name="knowledge_base" default="rosplan_knowledge_base"/>
  <arg name="plan_topic" default="/rosplan_parsing_interface/complete_plan"/>
  <arg name="plan_type" default="esterel" doc="must match the parsing interface's plan_type"/>
  <arg name="timeout_actions" default="true"/>
  <arg name="action_timeout_factor" default="2.0" doc="an action may run factor x planned duration + margin"/>
  <arg name="action_timeout_margin_s" default="5.0"/>
  <arg name="precondition_wait_s" default="2.0" doc="how long a false precondition may stay false"/>
  <arg name="wait_for_planned_start" default="true"/>
  <arg name="time_scale" default="1.0" doc="plan seconds per ROS second (give simulated actions the same)"/>

  <node name="$(arg node_name)" pkg="agile_cell" type="plan_dispatcher" output="screen" required="true">
    <param name="knowledge_base" value="$(arg knowledge_base)"/>
    <param name="plan_topic" value="$(arg plan_topic)"/>
    <param name="plan_type" value="$(arg plan_type)"/>
    <param name="timeout_actions" value="$(arg timeout_actions)"/>
    <param name="action_timeout_factor" value="$(arg action_timeout_factor)"/>
    <param name="action_timeout_margin_s" value="$(arg action_timeout_margin_s)"/>
    <param name="precondition_wait_s" value="$(arg precondition_wait_s)"/>
    <param name="wait_for_planned_start" value="$(arg wait_for_planned_start)"/>
    <param name="time_scale" value="$(arg time_scale)"/>
  </node>
</launch>
