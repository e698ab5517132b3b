# rosplan_knowledge_msgs/ExprComposite: tokens in prefix notation
ExprBase[] tokens
