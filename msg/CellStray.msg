# agile_cell: a product lying in a box that fills no slot (PDDL object stray_<i>): at a wrong
# pose, not ordered, or faulty (quality control saw it). It must leave the box before the box
# ships.
string name
string box
string type                    # its ARIAC type (a faulty one too)
bool faulty                    # quality control reported it (its PDDL kind is then "faulty")
string blocks                  # the slot whose place it occupies, '' for none
geometry_msgs/Pose pose        # in the box frame, as last sensed
