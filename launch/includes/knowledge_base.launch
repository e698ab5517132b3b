<?xml version="1.0"?>
<!-- The ROSPlan-equivalent knowledge base. Its node name fixes the API: /rosplan_knowledge_base/... -->
<launch>
  <arg name="node_name" default="rosplan_knowledge_base" doc="node name (prefix of every service)"/>
  <arg name="domain_path" doc="PDDL domain file (required)"/>
  <arg name="problem_path" default="" doc="optional PDDL problem loaded at start"/>
  <arg name="kb_rate" default="10" doc="rate (Hz) at which due timed initial literals are applied"/>

  <node name="$(arg node_name)" pkg="agile_cell" type="knowledge_base" output="screen" required="true">
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
    <param name="kb_rate" value="$(arg kb_rate)"/>
  </node>
</launch>
