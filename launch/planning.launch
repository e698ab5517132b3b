<?xml version="1.0"?>
<!-- The ROSPlan-equivalent planning system with ROSPlan's node names:
     /rosplan_knowledge_base, /rosplan_problem_interface, /rosplan_planner_interface,
     /rosplan_parsing_interface, /rosplan_plan_dispatcher, simulated action interfaces
     (/rosplan_interface_simulated_actions) and the planning loop /rosplan_planning_loop.
     roslaunch agile_cell planning.launch domain_path:=$(pwd)/pddl/paper/domain.pddl problem_path:=$(pwd)/pddl/paper/problem.pddl -->
<!-- Faults: the knowledge base (it holds the state), the dispatcher (actions may be running) and
     the planning loop are required: if one dies, the launch ends, naming it. The problem, planner
     and parsing interfaces hold no state between calls and are respawned after 1 s; the loop
     waits for them (~peer_wait_s) without using up a replan. -->
<launch>
  <arg name="domain_path" doc="PDDL domain file (absolute path)"/>
  <arg name="problem_path" default="" doc="optional PDDL problem loaded into the KB at start"/>
  <arg name="planner_command" default="lpg -o DOMAIN -f PROBLEM -n 1000 -cputime TIMEOUT -seed SEED -out OUTPUT"
       doc="planner command template (no shell): DOMAIN PROBLEM TIMEOUT SEED OUTPUT"/>
  <arg name="max_planning_time_s" default="10" doc="anytime planning budget (wall s)"/>
  <arg name="workers" default="0" doc="parallel planner runs (0 = number of cores)"/>
  <arg name="restart_s" default="0" doc="budget of each planner run, then the next seed (0 = no restarts)"/>
  <arg name="order_search_s" default="0" doc="last s of the budget the plan improver of the domain gets (0 = off)"/>
  <arg name="plan_improvers" default="agile_cell.domains.order_search:CELL_ORDER_SEARCH,agile_cell.domains.order_search:PAPER_ORDER_SEARCH"
       doc="plan improvers to load, 'package.module:attribute' each, comma-separated ('' = none, as ROSPlan): the cell's and the seed paper's order searches"/>
  <arg name="allowed_planners" default="" doc="program basenames planner commands may run, e.g. 'lpg' ('' = any, as ROSPlan)"/>
  <arg name="plan_type" default="esterel" doc="esterel or simple"/>
  <arg name="use_simulated_actions" default="true" doc="start simulated action interfaces for every operator"/>
  <arg name="time_scale" default="1.0" doc="dispatcher and simulated actions run this many times faster than planned"/>
  <arg name="use_planning_loop" default="true" doc="start /rosplan_planning_loop"/>
  <arg name="autostart" default="true" doc="the loop runs as soon as the KB has goals"/>
  <arg name="max_replans" default="10"/>
  <arg name="output_dir" default="" doc="the loop saves the last problem.pddl and plan.pddl here"/>
  <arg name="data_path" default="/tmp/agile_cell_planning/" doc="folder for problem, plan and planner files"/>
  <arg name="timeout_actions" default="true"/>
  <arg name="action_probability" default="1.0" doc="simulated actions' success probability"/>
  <arg name="fail_once_on_args" default="[]" doc="simulated actions: YAML list of 'name arg...' that fail once"/>
  <arg name="resense_service" default="" doc="the loop calls this std_srvs/Trigger before a replan after 'no plan'"/>

  <include file="$(find agile_cell)/launch/includes/knowledge_base.launch">
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="problem_path" value="$(arg problem_path)"/>
  </include>
  <include file="$(find agile_cell)/launch/includes/problem_interface.launch">
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="problem_path" value="$(arg data_path)problem.pddl"/>
  </include>
  <include file="$(find agile_cell)/launch/includes/planner_interface.launch">
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="data_path" value="$(arg data_path)"/>
    <arg name="planner_command" value="$(arg planner_command)"/>
    <arg name="max_planning_time_s" value="$(arg max_planning_time_s)"/>
    <arg name="workers" value="$(arg workers)"/>
    <arg name="restart_s" value="$(arg restart_s)"/>
    <arg name="order_search_s" value="$(arg order_search_s)"/>
    <arg name="plan_improvers" value="$(arg plan_improvers)"/>
    <arg name="allowed_planners" value="$(arg allowed_planners)"/>
  </include>
  <include file="$(find agile_cell)/launch/includes/parsing_interface.launch">
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="plan_type" value="$(arg plan_type)"/>
  </include>
  <include file="$(find agile_cell)/launch/includes/plan_dispatcher.launch">
    <arg name="plan_type" value="$(arg plan_type)"/>
    <arg name="time_scale" value="$(arg time_scale)"/>
    <arg name="timeout_actions" value="$(arg timeout_actions)"/>
  </include>
  <include if="$(arg use_simulated_actions)" file="$(find agile_cell)/launch/includes/simulated_actions.launch">
    <arg name="time_scale" value="$(arg time_scale)"/>
    <arg name="action_probability" value="$(arg action_probability)"/>
    <arg name="fail_once_on_args" value="$(arg fail_once_on_args)"/>
  </include>
  <include if="$(arg use_planning_loop)" file="$(find agile_cell)/launch/includes/planning_loop.launch">
    <arg name="autostart" value="$(arg autostart)"/>
    <arg name="max_replans" value="$(arg max_replans)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="data_path" value="$(arg data_path)loop/"/>
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="resense_service" value="$(arg resense_service)"/>
  </include>
</launch>
