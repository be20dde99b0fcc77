"""A trim whose thrust does not move with the throttle says why, in the model's terms.

Sources: the wheel's Pterosaur (its engine file ``dummy`` is an ``<electric_engine>`` of
``<power> 0 </power>``), x24b (``XLR99``, a liquid ``<rocket_engine>``: FGRocket::Calculate
takes the thrust as Isp times the propellant burnt over the time step, none in a zero-dt
evaluation) and p51d (its Packard V-1650 piston stops in FGPropulsion::InitRunning's
steady-state solve: see README's survey). Independent check: the engine files themselves.
"""

from __future__ import annotations

import pytest

from jsblin.errors import TrimError
from jsblin.trim import trim


def _session(name, **cond):
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    config, r = resolve_config(name, None)
    return Session(config, r, explicit_condition(config.name, gamma_deg=None, mach=None, **cond), "on")


@pytest.mark.parametrize("name, says", [
    ("x24b", "engine 0 'XLR99', a rocket engine whose thrust JSBSim computes from the propellant burnt"),
    ("p51d", "engine 0 'Packard-V-1650-7', a piston engine not running"),
])
def test_no_thrust_names_the_engine(name, says):
    """The one-line trim failure names the engine file and why it gives no thrust."""
    with pytest.raises(TrimError) as info:
        trim(_session(name, altitude_ft=5000.0, vc_kt=60.0), strict=True)
    message = str(info.value)
    assert "\n" not in message
    assert "the same thrust" in message and says in message


def test_an_electric_engine_of_no_power_is_named():
    """The Pterosaur's engine is the 0-W electric ``dummy``: the session says so (its trim takes
    tens of seconds to fail on every fallback, so only the description is checked here)."""
    s = _session("Pterosaur", altitude_ft=5000.0, vc_kt=30.0)
    assert s.engines_without_thrust() == "engine 0 'dummy', an electric engine of 0 W: the model gives it no power"
