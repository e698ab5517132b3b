#!/usr/bin/env python3
"""GEAR 2.1.7's ``gear.py``: runs agile_cell's cell node on a GEAR configuration (see
agile_cell.gear.gear_cli). ``rosrun osrf_gear gear.py -f trial.yaml --development-mode --no-gui``."""
import sys

from agile_cell.gear.gear_cli import main


def run_cell_node(argv):
    """The cell node in this process (rospy is imported only once the command line is good)."""
    from agile_cell.gear.cell_node import main as cell_main
    cell_main(argv)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:], run_cell_node, program=sys.argv[0]))
