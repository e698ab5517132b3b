"""Exception base of the visualisation subpackage."""


class VizError(Exception):
    """Base class of every error raised by agile_cell.viz."""


class RenderError(VizError):
    """A picture could not be produced (graphviz missing or failing, output not writable...)."""
