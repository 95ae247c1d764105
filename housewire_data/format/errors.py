"""The housewire error tree.

Every error a user can cause derives from :class:`HousewireError`; the CLI turns
it into a one-line message and a non-zero exit. Subclasses also derive from the
built-in class a caller would expect (``ValueError`` for bad content,
``OSError`` for files that cannot be read), so ``except ValueError`` keeps
working for code that does not know housewire.
"""

from __future__ import annotations

__all__ = [
    "HousewireError",
    "FormatError",
    "VersionError",
    "PlanError",
    "GeometryError",
    "ReadError",
    "UsageError",
    "LockError",
    "ClusterError",
]


class HousewireError(Exception):
    """Base class of every error housewire raises on purpose."""


class FormatError(HousewireError, ValueError):
    """A file does not follow the housewire dataset format (or the published layout)."""


class VersionError(FormatError):
    """A file declares a format major version this reader does not know."""


class PlanError(HousewireError, ValueError):
    """An RPLAN floor-plan PNG violates the RPLAN format."""


class GeometryError(HousewireError, ValueError):
    """A plan is readable but its geometry cannot be turned into a house."""


class ReadError(HousewireError, OSError):
    """A file is missing, unreadable or truncated."""


class UsageError(HousewireError, ValueError):
    """Options or settings that cannot work together (a bad config key, a
    checkpoint of the wrong kind)."""


class LockError(HousewireError, OSError):
    """An output folder is being written by another running process."""


class ClusterError(HousewireError, ConnectionError):
    """A Dask scheduler that cannot be reached (or a cluster that cannot start)."""
