"""Exception base of the simulation subpackage."""


class SimError(Exception):
    """Base class of every error raised by agile_cell.sim."""


class TrialError(SimError):
    """A trial YAML file is malformed: names the file and the offending key."""

    def __init__(self, path: str, key: str, problem: str) -> None:
        super().__init__(f"{path}: key '{key}': {problem}")
        self.path = path
        self.key = key
        self.problem = problem


class CommandError(SimError):
    """A command to the cell was refused (bad joint names, out-of-range power, wrong state...)."""
