<?xml version="1.0"?>
<!-- The ROSPlan-equivalent problem interface: KB state -> PDDL problem file and latched topic. -->
<launch>
  <arg name="node_name" default="rosplan_problem_interface" doc="node name (prefix of its services)"/>
  <arg name="knowledge_base" default="rosplan_knowledge_base" doc="name of the knowledge-base node"/>
  <arg name="domain_path" default="" doc="accepted for ROSPlan compatibility (the domain comes from the KB)"/>
  <arg name="problem_path" default="/tmp/agile_cell/problem.pddl" doc="problem file written on generation"/>
  <arg name="problem_topic" default="problem_instance" doc="topic of the problem text (~problem_topic)"/>

  <node name="$(arg node_name)" pkg="agile_cell" type="problem_interface" output="screen"
        respawn="true" respawn_delay="1">
    <param name="knowledge_base" value="$(arg knowledge_base)"/>
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
    <param name="problem_topic" value="$(arg problem_topic)"/>
  </node>
</launch>
