"""``python -m agile_cell.sim.check_trial TRIAL``: load a trial and say in one line what is wrong.

``make demo`` runs it before roslaunch, so a malformed trial stops the demo with the file and the
key before any node starts (the cell node reports the same error if launched directly).
"""
import sys
from typing import List, Optional

from agile_cell.sim.errors import TrialError
from agile_cell.sim.trial import load_trial


def main(argv: Optional[List[str]] = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m agile_cell.sim.check_trial TRIAL.yaml", file=sys.stderr)
        return 2
    try:
        trial = load_trial(args[0])
    except TrialError as error:
        print(f"trial error: {error}", file=sys.stderr)
        return 1
    problems = list(trial.warnings) + trial.satisfiability_problems()
    for problem in problems:
        print(f"trial warning: {args[0]}: {problem}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
