<?xml version="1.0"?>
<!-- The product end to end: the simulated cell (GEAR-like interface), the planning system on
     pddl/domain.pddl, the knowledge population (KB filled from the sensors and orders), the
     cell's action interfaces, the live plan picture and the demo supervisor. The supervisor is
     required: when the trial is over it writes the outputs and stops the launch (as Ctrl-C would),
     so the launch ends cleanly; if it crashes, roslaunch reports it and ends too.
     roslaunch agile_cell demo.launch trial:=$(pwd)/config/trials/default.yaml output_dir:=$(pwd)/output -->
<launch>
  <arg name="trial" default="$(find agile_cell)/config/trials/default.yaml" doc="trial YAML"/>
  <arg name="output_dir" default="/tmp/agile_cell_demo" doc="score.log, kpi.json, problem.pddl, plan.pddl, plan.png"/>
  <arg name="gui" default="false" doc="show the PyBullet GUI"/>
  <arg name="viz" default="true" doc="draw the live plan picture (plan.png in output_dir)"/>
  <arg name="real_time_factor" default="1.0" doc="sim s per wall s (0 = as fast as it can); planning time counts in sim time, at real time"/>
  <arg name="max_planning_time_s" default="3" doc="wall s of anytime planning per cycle (LPG-td finds its best default-trial plan well within it)"/>
  <arg name="replan_planning_time_s" default="1.5" doc="wall s of planning for a replan (time from a failure or change to the new plan)"/>
  <arg name="planner_workers" default="0" doc="parallel planner runs (0 = number of cores)"/>
  <arg name="planner_restart_s" default="0" doc="budget of each planner run, then the next seed (0 = no restarts: where the runs share the cores with the cell, short runs gave no better plan)"/>
  <arg name="planner_order_search_s" default="1.5" doc="last s of the planning budget the cell's order search (planning.launch's plan_improvers) spends reordering arm work and belt moves, from the constructive plan and then from the best plan (0 = off; docs/plans_and_bounds.md)"/>
  <arg name="duration_model" default="$(find agile_cell)/config/duration_model.yaml" doc="calibrated duration factors"/>
  <arg name="seed" default="0" doc="seed of the sensor noise"/>
  <arg name="max_replans" default="10"/>
  <arg name="max_wall_time_s" default="1800" doc="the supervisor ends the competition after this many wall s"/>
  <arg name="supervisor_required" default="true" doc="false in rostests: the test node, not the supervisor, ends the launch"/>
  <arg name="planning_clock" default="/ariac/cell/clock_coarse" doc="the clock topic of the planning system, the knowledge population, the plan picture and the supervisor: the cell's 100 Hz copy of /clock (/clock: the 500 Hz one every node then takes)"/>

  <include file="$(find agile_cell)/launch/cell.launch">
    <arg name="trial" value="$(arg trial)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <!-- real time while the planner plans (its budget is wall time) and while the nodes start up -->
    <arg name="planning_real_time_factor" value="1.0"/>
    <arg name="init_real_time_factor" value="1.0"/>
    <arg name="score_log_path" value="$(arg output_dir)/score.log"/>
    <arg name="print_score" value="false"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <!-- The planning system, the plan picture and the supervisor need no 2 ms clock: they take the
       cell's 100 Hz copy (fewer /clock messages for the cell to send and for them to read). -->
  <group>
    <remap from="/clock" to="$(arg planning_clock)"/>
    <include file="$(find agile_cell)/launch/planning.launch">
      <arg name="domain_path" value="$(find agile_cell)/pddl/domain.pddl"/>
      <arg name="max_planning_time_s" value="$(arg max_planning_time_s)"/>
      <arg name="workers" value="$(arg planner_workers)"/>
      <arg name="restart_s" value="$(arg planner_restart_s)"/>
      <arg name="order_search_s" value="$(arg planner_order_search_s)"/>
      <arg name="use_simulated_actions" value="false"/>
      <arg name="max_replans" value="$(arg max_replans)"/>
      <arg name="output_dir" value="$(arg output_dir)"/>
      <arg name="data_path" value="$(arg output_dir)/planning/"/>
      <arg name="resense_service" value="/knowledge_population/resense"/>
    </include>

    <!-- drawing yields the CPU to the cell and the planner (nice 10): the picture may lag, the run does not -->
    <node if="$(arg viz)" name="plan_viz" pkg="agile_cell" type="plan_viz" output="log" launch-prefix="nice -n 10">
      <param name="output_dir" value="$(arg output_dir)"/>
      <param name="title" value="$(arg trial)"/>
    </node>

    <node name="demo_supervisor" pkg="agile_cell" type="demo_supervisor" output="screen"
          required="$(arg supervisor_required)">
      <param name="output_dir" value="$(arg output_dir)"/>
      <param name="trial" value="$(arg trial)"/>
      <param name="real_time_factor" value="$(arg real_time_factor)"/>
      <param name="duration_model_path" value="$(arg duration_model)"/>
      <param name="max_wall_time_s" value="$(arg max_wall_time_s)"/>
      <param name="end_launch" value="$(arg supervisor_required)"/>
    </node>
  </group>
  <!-- A halted belt move finishes at the next logical position (up to ~4 s) before the actions
       report: the dispatcher waits for them, so the next problem sees the re-sensed world. -->
  <param name="/rosplan_plan_dispatcher/cancel_wait_s" value="15.0"/>
  <!-- Dispatch each action as soon as the plan's causal order allows (the esterel edges), not at
       its planned start time: an action that ran shorter than planned does not leave the arm idle. -->
  <param name="/rosplan_plan_dispatcher/wait_for_planned_start" value="false"/>
  <!-- A quality-control check waits out a sensor blackout (cell_actions' ~max_blackout_s, 90 s)
       instead of failing at its usual timeout (0.3 s x 2 + 5 s): the rest of the plan goes on. -->
  <param name="/rosplan_plan_dispatcher/action_timeout_extra_s" value="qc_check:90"/>
  <!-- Continuous sensing: the population watches the sensors and says when the world differs from
       the knowledge base where the running plan relies on it; the loop then replans. -->
  <param name="/rosplan_planning_loop/world_change_topic" value="/knowledge_population/world_changed"/>
  <!-- A replan (a cycle after the first) gets a shorter planning budget: the cell waits for it. -->
  <param name="/rosplan_planner_interface/replan_planning_time_s" value="$(arg replan_planning_time_s)"/>
  <param name="/rosplan_planner_interface/cycle_topic" value="/rosplan_planning_loop/cycle"/>

  <!-- The population senses at the cameras' 10 Hz and confirms changes over seconds: the 100 Hz
       clock is fine enough for it too (400 fewer messages a sim-s for the cell to send and for it
       to read; cell_actions, the cell's ARIAC client, keeps the 500 Hz /clock: it stamps its
       trajectories with it). -->
  <node name="knowledge_population" pkg="agile_cell" type="knowledge_population" output="log" required="true">
    <remap from="/clock" to="$(arg planning_clock)"/>
    <!-- it reads the gripper's state only when it senses: the cell's latched on-change copy
         (500 fewer messages a sim-s than /ariac/gripper/state, the same values) -->
    <remap from="/ariac/gripper/state" to="/ariac/cell/gripper_state_changes"/>
    <param name="duration_model_path" value="$(arg duration_model)"/>
  </node>

  <node name="cell_actions" pkg="agile_cell" type="cell_actions" output="log" required="true">
    <!-- it only asks whether a part is attached (its latest value): the on-change copy too, so
         /ariac/gripper/state, 500 messages a sim-s, has no subscriber left in the demo -->
    <remap from="/ariac/gripper/state" to="/ariac/cell/gripper_state_changes"/>
  </node>
</launch>
