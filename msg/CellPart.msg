# agile_cell: a sensed part (PDDL object <type>_<bin>_<i>) and where it was last sensed
string name
string type
string bin
geometry_msgs/Pose pose        # world frame, the part frame (bottom centre)
