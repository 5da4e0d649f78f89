"""gridnav's exceptions: every error the library reports is a GridnavError, and also the
built-in exception it is a case of (bad input is a ValueError, a file that cannot be read or
written an OSError), so that ``except ValueError`` keeps working."""


class GridnavError(Exception):
    """Any error gridnav reports."""


class InputError(GridnavError, ValueError):
    """An argument or an input that gridnav cannot use."""


class ParseError(InputError):
    """A file or text that does not parse: the message names the file, line and field."""


class GridError(InputError):
    """A grid that cannot be made, or a point outside it."""


class EndpointError(InputError):
    """A start or goal the robot cannot stand on."""


class PlanError(GridnavError):
    """A planning run that had to stop (a step limit); no path is not an error."""


class ReadError(GridnavError, OSError):
    """A file that cannot be read."""


class WriteError(GridnavError, OSError):
    """A file that cannot be written."""


class FigureError(GridnavError):
    """A figure that cannot be rendered."""
