"""jsblin: trim a JSBSim aircraft and turn it into a linear model people trust.

The public surface is small and listed in ``__all__``. Names are imported on first use
(PEP 562), so ``import jsblin`` loads neither jsbsim, python-control nor matplotlib,
and the command line pays only for what a command uses.

- Flight conditions and aircraft: :func:`resolve_config`, :func:`named_condition`,
  :func:`explicit_condition`, :class:`FlightCondition`, :class:`Session`.
- Trim and linearization: :func:`trim`, :class:`TrimPoint`, :func:`linearize`,
  :class:`LinearModel` and its files (:func:`save_json`, :func:`load_json`, ...),
  :func:`jacmat` (TM-78710 JACMAT), :func:`appendix_b_state_steps`.
- Modes: :func:`modes`, :func:`analyze_modes`, :class:`ModeTable`,
  :func:`flying_qualities`, :func:`compare_modes`, :func:`linearity_report`.
- Responses: :func:`run_response`, :func:`coeff`, :func:`integrt` (TM-78710 COEFF and
  INTEGRT), :func:`parse_input_spec`.
- Stability maps (AEDC-TR-75): :class:`CharacteristicEquation`, :func:`root_locus`,
  :func:`stability_map`, :func:`measure_lateral_derivatives`.
- Sweeps: :func:`build_points`, :func:`run_sweep`.
"""

from __future__ import annotations

import importlib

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

_LAZY = {
    # conditions and aircraft
    "FlightCondition": "jsblin.conditions",
    "explicit_condition": "jsblin.conditions",
    "resolve_config": "jsblin.aircraft",
    "named_condition": "jsblin.aircraft",
    "load_config": "jsblin.aircraft",
    "known_aircraft": "jsblin.aircraft",
    "AircraftConfig": "jsblin.aircraft",
    "Control": "jsblin.aircraft",
    "Session": "jsblin.session",
    "MassProperties": "jsblin.session",
    # trim and linearization
    "trim": "jsblin.trim",
    "TrimPoint": "jsblin.trim",
    "linearize": "jsblin.linearize",
    "analyze_model": "jsblin.linearize",
    "ModelAnalysis": "jsblin.linearize",
    "jacmat": "jsblin.jacobian",
    "jacobian_with_error": "jsblin.jacobian",
    "JacobianEstimate": "jsblin.jacobian",
    "appendix_b_state_steps": "jsblin.perturbation",
    "control_steps": "jsblin.perturbation",
    "StateSteps": "jsblin.perturbation",
    "to_axes": "jsblin.linear",
    "to_control": "jsblin.linear",
    "save_json": "jsblin.linear",
    "load_json": "jsblin.linear",
    "save_npz": "jsblin.linear",
    "load_npz": "jsblin.linear",
    "save_mat": "jsblin.linear",
    "load_mat": "jsblin.linear",
    # modes
    "modes": "jsblin.modes",
    "analyze_modes": "jsblin.modes",
    "Mode": "jsblin.modes",
    "ModeTable": "jsblin.modes",
    "MODE_NAMES": "jsblin.modes",
    "flying_qualities": "jsblin.qualities",
    "flight_phase_category": "jsblin.qualities",
    "load_reference": "jsblin.reference",
    "compare_modes": "jsblin.reference",
    "linearity_report": "jsblin.linearity",
    # responses
    "parse_input_spec": "jsblin.response",
    "run_response": "jsblin.response",
    "coeff": "jsblin.response",
    "integrt": "jsblin.response",
    "simulate_linear": "jsblin.response",
    "validity_envelope": "jsblin.response",
    "ResponseRun": "jsblin.response",
    # stability maps
    "CharacteristicEquation": "jsblin.stability",
    "root_locus": "jsblin.stability",
    "stability_map": "jsblin.stability",
    "StabilityMap": "jsblin.stability",
    "RootLocus": "jsblin.stability",
    "measure_lateral_derivatives": "jsblin.derivatives",
    "lateral_problem": "jsblin.derivatives",
    "lateral_characteristic_equation": "jsblin.derivatives",
    "verify_boundary_points": "jsblin.derivatives",
    # sweeps
    "build_points": "jsblin.sweep",
    "run_sweep": "jsblin.sweep",
    "SweepPoint": "jsblin.sweep",
    "SweepSummary": "jsblin.sweep",
}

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
    *_LAZY,
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'jsblin' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
