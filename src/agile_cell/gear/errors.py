"""Exception base of the GEAR-like ROS interface subpackage."""


class GearError(Exception):
    """Base class of every error raised by agile_cell.gear (e.g. a bad ``~`` parameter)."""


class SimLoopUnavailable(GearError):
    """A ROS callback could not get an answer from the simulation loop in time (or it stopped)."""
