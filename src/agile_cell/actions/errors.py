"""Exception base of the actions subpackage (knowledge population, action interfaces, demo)."""


class ActionsError(Exception):
    """Base class of every error raised by agile_cell.actions."""


class PopulationError(ActionsError):
    """The cell's configuration or a sensor snapshot cannot be turned into knowledge."""


class ActionFailure(ActionsError):
    """An action interface saw its action fail (the message says what the sensors reported)."""


class ActionCancelled(ActionsError):
    """The dispatcher cancelled the action while it ran."""


class ConfigError(ActionsError):
    """A node parameter or a configuration file is missing or invalid."""
