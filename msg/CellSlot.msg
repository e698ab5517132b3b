# agile_cell: one ordered product (PDDL slot <shipment_type>_p<i>) and its box
string name
string box
string shipment_type
string type
geometry_msgs/Pose pose        # in the box frame, as the order gives it
