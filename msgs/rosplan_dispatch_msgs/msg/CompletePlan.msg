# rosplan_dispatch_msgs/CompletePlan
ActionDispatch[] plan
