"""ROSPlan's default node names, ROS-free so that node config modules can name them as defaults."""

DEFAULT_KNOWLEDGE_BASE = "rosplan_knowledge_base"
