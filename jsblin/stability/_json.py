"""JSON conversions the stability results share (private).

Complex numbers are written as ``[re, im]`` pairs, points as ``[x, y]`` lists and
non-finite numbers as null, as every ``stability_map.json`` and ``root_locus.json``
document does (docs/DESIGN.md, JSON schemas).
"""

from __future__ import annotations

import math

__all__ = ["pairs", "num", "nums", "points"]


def pairs(values) -> list[list[float]]:
    """Complex numbers as ``[re, im]`` pairs."""
    return [[float(complex(z).real), float(complex(z).imag)] for z in values]


def num(value: float) -> float | None:
    """A float, or None when it is not finite."""
    value = float(value)
    return value if math.isfinite(value) else None


def nums(values) -> list[float | None]:
    """:func:`num` of each."""
    return [num(v) for v in values]


def points(arr) -> list[list[float]]:
    """Rows of an (n, 2) array as ``[x, y]`` lists."""
    return [[float(p[0]), float(p[1])] for p in arr]

