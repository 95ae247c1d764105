"""The ``hwire`` command line (installed as the package ``hwire``)."""

from .main import main

__all__ = ["main"]
