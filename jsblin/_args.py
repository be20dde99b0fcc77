"""Argument checks of the public Python functions (private).

A public function checks what it is given before it works: a value of the wrong type is
a :class:`TypeError`, a value of the right type out of its range a
:class:`~jsblin.errors.UsageError`; both name the parameter (and the UsageError lists it
in ``parameter``, so the CLI shows it as its flag). One helper per kind of value, so
every function says it the same way.
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Iterable, Sequence

from jsblin.errors import UsageError

__all__ = ["check_real", "check_int", "check_bool", "check_choice", "check_reals", "check_has", "check_text",
           "check_path"]


def _type_name(value: Any) -> str:
    return "None" if value is None else f"{type(value).__name__} {value!r}" if isinstance(value, (str, bytes)) \
        else type(value).__name__


def check_real(value: Any, parameter: str, *, lo: float = -math.inf, hi: float = math.inf,
               open_lo: bool = False, open_hi: bool = False, unit: str = "", none: bool = False) -> float | None:
    """``value`` as a float: a real number (not a bool, not a string), finite, within lo..hi.

    ``open_lo``/``open_hi`` exclude the bound; ``none=True`` lets None through.
    """
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{parameter} must be a real number, got {_type_name(value)}")
    x = float(value)
    inside = (lo < x if open_lo else lo <= x) and (x < hi if open_hi else x <= hi)
    if not (math.isfinite(x) and inside):
        lo_text = "" if lo == -math.inf else f"{'>' if open_lo else '>='} {lo:g}"
        hi_text = "" if hi == math.inf else f"{'<' if open_hi else '<='} {hi:g}"
        rng = " and ".join(t for t in (lo_text, hi_text) if t)
        raise UsageError(f"{parameter} must be a finite number{' ' + rng if rng else ''}"
                         f"{' ' + unit if unit else ''}, got {x:g}", parameter=parameter)
    return x


def check_int(value: Any, parameter: str, *, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an int (not a bool, not a float), within lo..hi."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{parameter} must be an integer, got {_type_name(value)}")
    n = int(value)
    if (lo is not None and n < lo) or (hi is not None and n > hi):
        rng = " to ".join(str(b) for b in (lo, hi) if b is not None)
        raise UsageError(f"{parameter} must be an integer {'from ' + rng if lo is not None and hi is not None else ('>= ' + str(lo) if lo is not None else '<= ' + str(hi))}"
                         f", got {n}", parameter=parameter)
    return n


def check_bool(value: Any, parameter: str) -> bool:
    """``value`` if it is True or False (a number or a string is not a flag)."""
    if not isinstance(value, bool):
        raise TypeError(f"{parameter} must be True or False, got {_type_name(value)}")
    return value


def check_choice(value: Any, parameter: str, choices: Iterable[Any]) -> Any:
    """``value`` if it is one of ``choices`` (a TypeError when its type is not theirs)."""
    choices = tuple(choices)
    kinds = {type(c) for c in choices}
    if not any(isinstance(value, k) and not (isinstance(value, bool) and k is not bool) for k in kinds):
        raise TypeError(f"{parameter} must be one of {', '.join(map(repr, choices))}, got {_type_name(value)}")
    if value not in choices:
        raise UsageError(f"{parameter} must be one of {', '.join(map(repr, choices))}, got {value!r}",
                         parameter=parameter)
    return value


def check_reals(value: Any, parameter: str, *, length: int | None = None) -> tuple[float, ...]:
    """``value`` as a tuple of finite floats: a sequence (not a string) of real numbers."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) and not hasattr(value, "__array__"):
        raise TypeError(f"{parameter} must be a sequence of numbers, got {_type_name(value)}")
    items = list(value)
    if length is not None and len(items) != length:
        raise UsageError(f"{parameter} takes {length} numbers, got {len(items)}", parameter=parameter)
    return tuple(check_real(v, f"{parameter}[{i}]") for i, v in enumerate(items))


def check_has(value: Any, parameter: str, what: str, attributes: Sequence[str]) -> Any:
    """``value`` if it has every one of ``attributes`` (duck typing: a TypeError naming the
    parameter and the type expected instead of an AttributeError deep inside)."""
    missing = [a for a in attributes if not hasattr(value, a)]
    if missing:
        raise TypeError(f"{parameter} must be {what}, got {_type_name(value)}")
    return value


def check_text(value: Any, parameter: str, *, none: bool = False) -> str | None:
    """``value`` if it is a string (``none=True``: or None)."""
    if value is None and none:
        return None
    if not isinstance(value, str):
        raise TypeError(f"{parameter} must be a string, got {_type_name(value)}")
    return value


def check_path(value: Any, parameter: str, *, none: bool = False):
    """``value`` if it is a path (str or os.PathLike; ``none=True``: or None)."""
    import os

    if value is None and none:
        return None
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{parameter} must be a path (str or os.PathLike), got {_type_name(value)}")
    return value
