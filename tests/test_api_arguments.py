"""The public Python functions check their arguments: TypeError or UsageError naming the parameter.

Source: issue 16 item 5 (``linearize(None, None)`` raised AttributeError,
``stability_map(..., [0,1,0,1])`` "substring not found", ``tolerance=-1`` "zone_re must
be positive, got None", ``step_scale='1'`` was accepted) and "What to build" item 5.
Each case asserts the exception class and that the message names the parameter. The
functions named like their modules (linearize, trim, modes) are imported from the modules:
once a submodule is imported, ``jsblin.linearize`` is the module, not the function.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import jsblin
from jsblin.errors import UsageError
from jsblin.linearize import analyze_model, linearize
from jsblin.modes import modes
from jsblin.trim import trim
from jsblin.stability.polynomial import CharacteristicEquation
from jsblin.stability.region import stability_map


def _eq() -> CharacteristicEquation:
    # AEDC-TR-75 example 2's quadratic, as tests/test_stability_region.py builds it
    return CharacteristicEquation.from_coefficients(
        lambda x: (0.25 * (x[0] + x[1]), x[0] - x[1], np.ones_like(x[0])), ("x1", "x2"), (3.0, 2.0))


@pytest.fixture(scope="module")
def config():
    return jsblin.resolve_config("737")[0]


_MAP_CASES = [
    ("x", lambda eq: stability_map(eq, [0, 1, 0, 1], "x2", (-5, 5, -5, 5)), TypeError),
    ("limits", lambda eq: stability_map(eq, "x1", "x2", "-5,5,-5,5"), TypeError),
    ("limits", lambda eq: stability_map(eq, "x1", "x2", (-5, 5, -5)), UsageError),
    ("tolerance", lambda eq: stability_map(eq, "x1", "x2", (-5, 5, -5, 5), tolerance=-1), UsageError),
    ("tolerance", lambda eq: stability_map(eq, "x1", "x2", (-5, 5, -5, 5), tolerance="0.1"), TypeError),
    ("zone_re", lambda eq: stability_map(eq, "x1", "x2", (-5, 5, -5, 5), zone_re=math.nan), UsageError),
    ("lines", lambda eq: stability_map(eq, "x1", "x2", (-5, 5, -5, 5), lines="damping"), TypeError),
    ("max_steps", lambda eq: stability_map(eq, "x1", "x2", (-5, 5, -5, 5), max_steps=0), UsageError),
    ("eq", lambda eq: stability_map(None, "x1", "x2", (-5, 5, -5, 5)), TypeError),
]


@pytest.mark.parametrize("parameter, call, error", _MAP_CASES, ids=[f"{c[0]}-{c[2].__name__}" for c in _MAP_CASES])
def test_stability_map_checks_its_arguments(parameter, call, error):
    """stability_map with a wrong type or an out-of-range value raises that class, naming the parameter."""
    with pytest.raises(error, match=rf"\b{parameter}\b"):
        call(_eq())


def test_usage_errors_carry_the_parameter_for_the_cli():
    """A range error lists its parameter in UsageError.parameter (the CLI shows it as the flag)."""
    with pytest.raises(UsageError) as err:
        stability_map(_eq(), "x1", "x2", (-5, 5, -5, 5), tolerance=-1)
    assert err.value.parameter == ("tolerance",)


@pytest.mark.parametrize("parameter, call", [
    ("session", lambda c: linearize(None, None)),
    ("session", lambda c: trim(None)),
    ("name", lambda c: jsblin.resolve_config(737)),
    ("config", lambda c: jsblin.named_condition(None, "V")),
    ("condition_id", lambda c: jsblin.named_condition(c, 5)),
    ("cg", lambda c: jsblin.named_condition(c, "V", cg=0.2)),
    ("altitude_ft", lambda c: jsblin.explicit_condition("737", altitude_ft="1", mach=0.5, vc_kt=None,
                                                        gamma_deg=None)),
    ("model", lambda c: modes("x")),
    ("model", lambda c: analyze_model(None)),
    ("config", lambda c: jsblin.Session(None, None, None, "on")),
    ("text", lambda c: jsblin.parse_input_spec(None, [])),
    ("session", lambda c: jsblin.run_response(None, None, None, [], 5.0)),
    ("aircraft", lambda c: jsblin.build_points(None, conditions="V")),
    ("step_scale", lambda c: jsblin.build_points("737", conditions="V", step_scale="1")),
    ("points", lambda c: jsblin.run_sweep(None, "/nonexistent")),
    ("workers", lambda c: jsblin.run_sweep([], "/nonexistent", workers="2")),
    ("path", lambda c: jsblin.load_json(None)),
])
def test_public_functions_raise_type_error_naming_the_parameter(config, parameter, call):
    """Wrong types given to the package's entry points are a TypeError naming the parameter, raised before
    any work (no AttributeError from deep inside)."""
    with pytest.raises(TypeError, match=rf"\b{parameter}\b"):
        call(config)


def test_linearize_checks_values_before_the_work(trimmed):
    """linearize with points=4, axes='polar', step_scale='1' or steps='x' on a real trim: UsageError
    or TypeError naming the parameter (issue 16: step_scale='1' was accepted)."""
    session, tp = trimmed("737", condition="VI")
    for kwargs, error, name in (({"points": 4}, UsageError, "points"), ({"axes": "polar"}, UsageError, "axes"),
                                ({"step_scale": "1"}, TypeError, "step_scale"), ({"steps": "x"}, UsageError, "steps"),
                                ({"points": 5.0}, TypeError, "points")):
        with pytest.raises(error, match=rf"\b{name}\b"):
            linearize(session, tp, **kwargs)
    with pytest.raises(TypeError, match="trim_point"):
        linearize(session, None)
