<?xml version="1.0"?>
<!-- Simulated action interfaces: ONE process serving several operators (default: every operator of the
     KB's domain). For one operator per node, as ROSPlan, include this once per operator with
     node_name:=rosplan_interface_<action> pddl_action_names:=<action>. -->
<launch>
  <arg name="node_name" default="rosplan_interface_simulated_actions"/>
  <arg name="pddl_action_names" default="" doc="operators served, space separated ('' = all)"/>
  <arg name="knowledge_base" default="rosplan_knowledge_base"/>
  <arg name="action_dispatch_topic" default="/rosplan_plan_dispatcher/action_dispatch"/>
  <arg name="action_feedback_topic" default="/rosplan_plan_dispatcher/action_feedback"/>
  <arg name="action_duration" default="-1" doc="-1 = the dispatched (planned) duration"/>
  <arg name="action_duration_stddev" default="0.0"/>
  <arg name="action_probability" default="1.0"/>
  <arg name="time_scale" default="1.0" doc="simulated seconds per ROS second"/>
  <arg name="fail_action_ids" default="[]" doc="YAML list: these action ids fail once"/>
  <arg name="fail_once_on_args" default="[]" doc="YAML list of 'name arg...' prefixes that fail once"/>
  <arg name="restore_on_failure" default="true"/>

  <node name="$(arg node_name)" pkg="agile_cell" type="simulated_action" output="screen">
    <param name="pddl_action_names" type="str" value="$(arg pddl_action_names)"/>
    <param name="knowledge_base" value="$(arg knowledge_base)"/>
    <param name="action_dispatch_topic" value="$(arg action_dispatch_topic)"/>
    <param name="action_feedback_topic" value="$(arg action_feedback_topic)"/>
    <param name="action_duration" value="$(arg action_duration)"/>
    <param name="action_duration_stddev" value="$(arg action_duration_stddev)"/>
    <param name="action_probability" value="$(arg action_probability)"/>
    <param name="time_scale" value="$(arg time_scale)"/>
    <rosparam param="fail_action_ids" subst_value="true">$(arg fail_action_ids)</rosparam>
    <rosparam param="fail_once_on_args" subst_value="true">$(arg fail_once_on_args)</rosparam>
    <param name="restore_on_failure" value="$(arg restore_on_failure)"/>
  </node>
</launch>
