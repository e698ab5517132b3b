# rosplan_dispatch_msgs/EsterelPlan
EsterelPlanNode[] nodes
EsterelPlanEdge[] edges
