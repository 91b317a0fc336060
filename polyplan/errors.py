"""The one error hierarchy of the toolkit.

Every message names the offending value, says what is wrong with it and how to fix it,
so that a user never has to read a traceback from inside numpy or shapely.
"""

from __future__ import annotations

__all__ = ["PolyplanError", "InvalidMapError", "InvalidQueryError", "NoPathError"]


class PolyplanError(Exception):
    """Base class of every error raised on purpose by polyplan and gridbridge."""


class InvalidMapError(PolyplanError, ValueError):
    """The map cannot be built: an invalid ring, bad coordinates, an empty boundary."""


class InvalidQueryError(PolyplanError, ValueError):
    """A query or an option is out of range: a start inside an obstacle, a negative radius."""


class NoPathError(PolyplanError):
    """Raised only by :meth:`polyplan.PlanResult.raise_for_status` when no path was found."""
