<?xml version="1.0"?>
<!-- The ROSPlan-equivalent planner interface: anytime LPG-td portfolio, validated plans on ~planner_output. -->
<launch>
  <arg name="node_name" default="rosplan_planner_interface" doc="node name (prefix of its services)"/>
  <arg name="domain_path" doc="PDDL domain file"/>
  <arg name="problem_path" default="" doc="problem file ('' = data_path/problem.pddl)"/>
  <arg name="data_path" default="/tmp/agile_cell_planning/" doc="folder of plan.pddl and the planner runs"/>
  <arg name="use_problem_topic" default="true" doc="plan for the latest text on problem_topic"/>
  <arg name="problem_topic" default="/rosplan_problem_interface/problem_instance"/>
  <arg name="planner_command" default="lpg -o DOMAIN -f PROBLEM -n 1000 -cputime TIMEOUT -seed SEED -out OUTPUT"
       doc="command template (no shell): DOMAIN PROBLEM TIMEOUT SEED OUTPUT"/>
  <arg name="max_planning_time_s" default="10" doc="wall-clock budget of one planning call"/>
  <arg name="workers" default="0" doc="parallel planner runs (0 = number of cores)"/>
  <arg name="restart_s" default="0" doc="budget of each planner run, then the next seed (0 = no restarts)"/>
  <arg name="order_search_s" default="0" doc="last s of the budget the plan improver of the domain gets (0 = off)"/>
  <arg name="plan_improvers" default="agile_cell.domains.order_search:CELL_ORDER_SEARCH,agile_cell.domains.order_search:PAPER_ORDER_SEARCH"
       doc="plan improvers to load, 'package.module:attribute' each, comma-separated ('' = none, as ROSPlan): the cell's and the seed paper's order searches"/>
  <arg name="allowed_planners" default="" doc="program basenames planner commands may run, e.g. 'lpg' ('' = any, as ROSPlan)"/>

  <node name="$(arg node_name)" pkg="agile_cell" type="planner_interface" output="screen"
        respawn="true" respawn_delay="1">
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
    <param name="data_path" value="$(arg data_path)"/>
    <param name="use_problem_topic" value="$(arg use_problem_topic)"/>
    <param name="problem_topic" value="$(arg problem_topic)"/>
    <param name="planner_command" type="str" value="$(arg planner_command)"/>
    <param name="max_planning_time_s" value="$(arg max_planning_time_s)"/>
    <param name="workers" value="$(arg workers)"/>
    <param name="restart_s" value="$(arg restart_s)"/>
    <param name="order_search_s" value="$(arg order_search_s)"/>
    <param name="plan_improvers" type="str" value="$(arg plan_improvers)"/>
    <param name="allowed_planners" type="str" value="$(arg allowed_planners)"/>
  </node>
</launch>
