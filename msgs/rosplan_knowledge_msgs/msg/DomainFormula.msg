# rosplan_knowledge_msgs/DomainFormula: key = ?label, value = type (or object once grounded)
string name
diagnostic_msgs/KeyValue[] typed_parameters
