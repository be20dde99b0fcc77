"""jsblin: trim a JSBSim aircraft and turn it into a linear model people trust.

The public surface is small and listed in ``__all__``; everything else is reached through
its module (``jsblin.linear.save_npz``, ``jsblin.jacobian.jacmat``, ...). Names are
imported on first use (PEP 562), so ``import jsblin`` loads neither jsbsim,
python-control nor matplotlib, and the command line pays only for what a command uses.

- Flight conditions and aircraft: :func:`resolve_config`, :func:`named_condition`,
  :func:`explicit_condition`, :class:`FlightCondition`, :class:`Session`.
- One call from an aircraft name: :func:`trim_and_linearize`, :func:`trim` and
  :func:`validate` (:mod:`jsblin.api`; ``trim`` also takes a loaded Session), returning
  a :class:`LinearModel`, a :class:`TrimPoint` and a :class:`Validation` that print as the
  command line's tables and render as HTML in a notebook.
- Trim and linearization: :class:`TrimPoint`, :func:`linearize`,
  :func:`analyze_model`, :class:`LinearModel` (``to_dict()``, files, outputs C and D,
  ``longitudinal()``, ``lateral()``), :func:`load_json`.
- Modes: :func:`modes`, :class:`ModeTable`.
- Responses: :func:`run_response`, :func:`parse_input_spec`, :class:`ResponseRun`.
- Stability maps (AEDC-TR-75): :func:`stability_map`, :class:`StabilityMap`.
- Sweeps: :func:`build_points`, :func:`run_sweep`, :class:`SweepSummary`;
  :func:`load_sweep` reads a sweep's stacked models as a :class:`ModelSchedule` (``.at(...)``).
- Errors: :class:`JsblinError` and the :class:`UsageError`, :class:`UnknownNameError`
  and :class:`TrimError` a caller most often catches (the rest are in :mod:`jsblin.errors`).
"""

from __future__ import annotations

import importlib
import sys
import types

from jsblin.errors import JsblinError, TrimError, UnknownNameError, UsageError
from jsblin.linear import LinearModel

__version__ = "0.1.0"

_LAZY = {
    # conditions and aircraft
    "resolve_config": "jsblin.aircraft",
    "named_condition": "jsblin.aircraft",
    "explicit_condition": "jsblin.conditions",
    "FlightCondition": "jsblin.conditions",
    "Session": "jsblin.session",
    # one call
    "trim_and_linearize": "jsblin.api",
    "trim": "jsblin.api",
    "validate": "jsblin.api",
    "Validation": "jsblin.validate",
    # trim and linearization
    "TrimPoint": "jsblin.trim",
    "linearize": "jsblin.linearize",
    "analyze_model": "jsblin.linearize",
    "load_json": "jsblin.linear",
    # modes
    "modes": "jsblin.modes",
    "ModeTable": "jsblin.modes",
    # responses
    "run_response": "jsblin.response",
    "parse_input_spec": "jsblin.response",
    "ResponseRun": "jsblin.response",
    # stability maps
    "stability_map": "jsblin.stability",
    "StabilityMap": "jsblin.stability",
    # sweeps
    "build_points": "jsblin.sweep",
    "run_sweep": "jsblin.sweep",
    "SweepSummary": "jsblin.sweep",
    "load_sweep": "jsblin.schedule",
    "ModelSchedule": "jsblin.schedule",
}

__all__ = [
    "__version__",
    "JsblinError",
    "UsageError",
    "UnknownNameError",
    "TrimError",
    "LinearModel",
    *_LAZY,
]


class _Package(types.ModuleType):
    """The package's module type: importing a submodule whose name is also a public function
    (``jsblin.trim``, ``jsblin.modes``, ``jsblin.validate``) must not replace the function
    in the package's namespace, as the import system otherwise does (reach such a module by
    ``from jsblin.trim import ...`` or ``importlib.import_module``)."""

    def __setattr__(self, name: str, value) -> None:
        if name in _LAZY and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'jsblin' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
