"""The package and format versions, and the one check every reader makes."""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import VersionError

__all__ = ["__version__", "FORMAT_NAME", "FORMAT_VERSION", "check_version"]

__version__ = "0.1.0"

FORMAT_NAME = "housewire"
FORMAT_VERSION = "1.1"


def check_version(version: Any, where: str) -> None:
    """Refuse a format version whose major part this reader does not know."""
    version = str(version.item() if isinstance(version, np.ndarray) else version)
    major = version.split(".")[0]
    if major != FORMAT_VERSION.split(".")[0]:
        raise VersionError(
            f"{where}: format version {version!r} is not supported "
            f"(this housewire reads {FORMAT_VERSION.split('.')[0]}.x); upgrade housewire"
        )
