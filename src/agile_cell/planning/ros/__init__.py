"""ROS glue of the planning system: message conversion and the ROSPlan-equivalent nodes."""
