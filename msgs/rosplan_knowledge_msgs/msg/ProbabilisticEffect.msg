# rosplan_knowledge_msgs/ProbabilisticEffect
ExprComposite probability
DomainFormula[] add_effects
DomainFormula[] del_effects
DomainAssignment[] assign_effects
