"""jsblin: trim a JSBSim aircraft and turn it into a linear model people trust.

The public surface is small and listed in ``__all__``; everything else is a module
detail. Importing :mod:`jsblin` does not import jsbsim, python-control or matplotlib.
"""

from __future__ import annotations

from jsblin.errors import (
    AircraftFileError,
    JsblinError,
    ModelLoadError,
    PropertyError,
    TrimError,
    UnknownNameError,
    UsageError,
)
from jsblin.linear import LinearModel

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "AircraftFileError",
    "JsblinError",
    "LinearModel",
    "ModelLoadError",
    "PropertyError",
    "TrimError",
    "UnknownNameError",
    "UsageError",
]
