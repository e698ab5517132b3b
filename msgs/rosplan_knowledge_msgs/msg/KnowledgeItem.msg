# rosplan_knowledge_msgs/KnowledgeItem
uint8 INSTANCE=0
uint8 FACT=1
uint8 FUNCTION=2
uint8 EXPRESSION=3
uint8 INEQUALITY=4
uint8 knowledge_type

# time at which this knowledge becomes true (> now: timed initial literal / fluent)
time initial_time

# true if the knowledge is explicitly false
bool is_negative

# INSTANCE
string instance_type
string instance_name

# FACT / FUNCTION
string attribute_name
diagnostic_msgs/KeyValue[] values
float64 function_value

uint8 AP_ASSIGN=0
uint8 AP_INCREASE=1
uint8 AP_DECREASE=2
uint8 AP_SCALE_UP=3
uint8 AP_SCALE_DOWN=4
uint8 AP_ASSIGN_CTS=5
uint8 assign_op

# EXPRESSION (metric)
string optimization
ExprComposite expr

# INEQUALITY
DomainInequality ineq
