"""``python -m agile_cell.sim.check_trial [--parts] TRIAL``: load a trial and say in one line what
is wrong; with ``--parts``, also list its bin parts by the names GEAR gives them.

``make demo`` runs it before roslaunch, so a malformed trial stops the demo with the file and the
key before any node starts (the cell node reports the same error if launched directly). The list
(bin, name, type, position in the bin frame, faulty or not) is for cross-checking a file's
``faulty_products`` and ``part_moves`` against its parts: the names follow GEAR's order, which is
not the file's (``config/trials/README.md``).
"""
import sys
from typing import List, Optional

from agile_cell.cell.layout import BIN_NAMES
from agile_cell.sim.errors import TrialError
from agile_cell.sim.trial import load_trial
from agile_cell.sim.trial_model import Trial

USAGE = "usage: python -m agile_cell.sim.check_trial [--parts] TRIAL.yaml"


def parts_table(trial: Trial) -> List[str]:
    """One line per bin part, bin by bin: bin, name, type, x y z in the bin frame (m), faulty."""
    lines = []
    for bin_name in BIN_NAMES:
        for part in trial.parts_in_bin(bin_name):
            x, y, z = part.xyz_in_bin
            flag = "  faulty" if trial.is_faulty(part.name) else ""
            lines.append(f"{bin_name}  {part.name:<22} {part.type:<16} {x:7.3f} {y:7.3f} {z:6.3f}{flag}")
    return lines


def main(argv: Optional[List[str]] = None) -> int:
    args = sys.argv[1:] if argv is None else list(argv)
    show_parts = "--parts" in args
    args = [a for a in args if a != "--parts"]
    if len(args) != 1:
        print(USAGE, file=sys.stderr)
        return 2
    try:
        trial = load_trial(args[0])
    except TrialError as error:
        print(f"trial error: {error}", file=sys.stderr)
        return 1
    problems = list(trial.warnings) + trial.satisfiability_problems()
    for problem in problems:
        print(f"trial warning: {args[0]}: {problem}", file=sys.stderr)
    if show_parts:
        print("\n".join(parts_table(trial)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
