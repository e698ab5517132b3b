"""PDDL 2.1 (temporal, numeric) model, parser, writer and validator. Pure python, no rospy."""
