"""Seeing the plan: the seed paper's figures 5.1 and 5.2 as tools (matplotlib, Agg backend).

* ``timeline.build_timeline(plan, domain=None, problem=None, places=None) -> PlanTimeline``: the plan
  picture as data (arm and box paths, pick/place arrows, parallel-actions band); pure, no pixels.
  ``adapters`` says what each action of the cell model and of the paper model means.
* ``plan_picture.draw_plan(timeline, out_png, title=..., executed=None, active_action_id=None)``:
  the picture (figure 5.2), optionally with the executed schedule over the planned one.
* ``dot_render.render_dot(dot_text, out_png)``: the dispatcher's DOT plan graph through graphviz.
* ``plan_viz_node.PlanVizNode`` (``rosrun agile_cell plan_viz``): the picture redrawn live on each
  dispatch, published as ``~plan_image`` (the only module importing rospy).
* ``convergence`` (``rosrun agile_cell planner_convergence``): the LPG-td convergence study (figure 5.1).
* ``cli`` (``rosrun agile_cell plot_plan PLAN OUT.png [--domain D --problem P]``): draw a plan file.

Importing this package loads neither matplotlib nor rospy.
"""
