"""JSON-ready values: what every result's ``to_dict`` hands to :mod:`json` (private).

numpy scalars and arrays become Python numbers and lists, non-finite floats ``null``
(strict JSON has no NaN or Infinity), paths strings; dicts and sequences are converted
item by item. Python floats keep their shortest round-trip repr, so documents load back
bit for bit.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

__all__ = ["jsonable"]


def jsonable(obj: Any) -> Any:
    """Plain JSON types: numpy scalars and arrays to Python ones, non-finite floats to None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None  # strict JSON has no NaN or Infinity
    if isinstance(obj, (os.PathLike,)):
        return os.fspath(obj)
    return obj
