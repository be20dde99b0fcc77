"""Trim: a propeller whose RPM is not steady at the trim fails it; a steady one changes nothing.

Sources: the survey's C130 (a jet-type turbine_engine driving an FGPropeller: FGTurbine
passes its thrust, lbf, as the propeller's shaft power, ft lbf/s, so the RPM runs down in
flight while a zero-dt evaluation leaves it where it is) and FGPropeller::Calculate (the
RPM integrates excess torque / Ixx over the time step). Independent checks: the RPM's
first step when JSBSim flies the trim, and the trim with the check removed.
"""

from __future__ import annotations

import math

import numpy as np

import importlib

trim_module = importlib.import_module("jsblin.trim")
from jsblin.errors import TrimError
from jsblin.trim import RPM_RATE_TOL_PER_S, trim


def _session(root, name, **cond):
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    config, r = resolve_config(name, root)
    return Session(config, r, explicit_condition(config.name, gamma_deg=None, mach=None, **cond), "on")


def _garbage_trim(monkeypatch, s, check):
    """The trim as it was without the RPM check (its residuals converge), then the check."""
    monkeypatch.setattr(trim_module, "_check_propellers_steady", lambda session: None)
    tp = trim(s)
    monkeypatch.setattr(trim_module, "_check_propellers_steady", check)
    s.xdot(tp.x, tp.u)
    try:
        check(s)
    except TrimError as exc:
        return tp, exc
    raise AssertionError("an unsteady propeller passed the check")


def _first_step_rate_rad_s2(s, tp, engine):
    """The propeller's RPM rate over JSBSim's first flight step from the trim, rad/s^2."""
    _, rpm = s.simulate_recording(tp.x, np.tile(tp.u, (2, 1)), (f"propulsion/engine[{engine}]/propeller-rpm",))
    return (rpm[1, 0] - rpm[0, 0]) / s.dt_s * 2.0 * math.pi / 60.0, rpm[0, 0]


def test_windmilling_propeller_is_not_a_trim(test_root, monkeypatch):
    """jsblin-windmill at 5000 ft, 100 kt, its propellers turned by JSBSim's FGTrim first (so the
    trim converges on its residuals): the trim fails on the RPM axis with a one-line message, and
    JSBSim's first flight step from it moves the RPM the same way at over 100 times the tolerance
    (1e-3/s). (Its governor moves the pitch too, which the RPM rate leaves out, so not the same rate.)"""
    s = _session(test_root, "jsblin-windmill", altitude_ft=5000.0, vc_kt=100.0)
    u0 = np.zeros(len(s.controls))
    u0[s.throttle_index] = 0.6
    s.jsbsim_trim_seed(s.true_airspeed_m_s(vc_kt=100.0), 0.0, u0)
    tp, err = _garbage_trim(monkeypatch, s, trim_module._check_propellers_steady)
    message = str(err)
    assert err.axis == "rpm_dot"
    assert "\n" not in message and "propeller is not at a steady RPM" in message, message
    engine = int(message.split("engine ")[1].split("'")[0])
    flown_rad_s2, rpm0 = _first_step_rate_rad_s2(s, tp, engine)
    assert flown_rad_s2 * err.residual > 0.0, (flown_rad_s2, err.residual)
    assert abs(flown_rad_s2) * 60.0 / (2.0 * math.pi) / rpm0 > 100.0 * RPM_RATE_TOL_PER_S


def test_c130_trim_fails_at_its_propellers_flown_rate(monkeypatch):
    """The wheel's C130 at 1000 ft, 103 kt CAS (the survey's rung; its propellers at their pitch
    stop, so the RPM is their only moving state): the trim fails on the RPM axis, at the rate
    JSBSim's first flight step from the trim takes, within 1e-6 relative."""
    s = _session(None, "C130", altitude_ft=1000.0, vc_kt=103.0)
    tp, err = _garbage_trim(monkeypatch, s, trim_module._check_propellers_steady)
    assert err.axis == "rpm_dot" and "no shaft power" in str(err), str(err)
    engine = int(str(err).split("engine ")[1].split("'")[0])
    flown_rad_s2, _ = _first_step_rate_rad_s2(s, tp, engine)
    assert abs(err.residual - flown_rad_s2) <= 1e-6 * abs(flown_rad_s2), (err.residual, flown_rad_s2)


def test_steady_turboprop_trims_unchanged(test_root, monkeypatch):
    """jsblin-turboprop at 5000 ft, 100 kt (FGTurboProp, steady RPM): the trim with the RPM check
    equals, bit for bit, the trim with the check removed, and its propellers' rates are under
    the tolerance (1e-3/s), as JSBSim's first flight step from the trim confirms within 1e-9/s."""
    s = _session(test_root, "jsblin-turboprop", altitude_ft=5000.0, vc_kt=100.0)
    checked = trim(s, strict=True)
    rates = s.propeller_rpm_rates()
    monkeypatch.setattr(trim_module, "_check_propellers_steady", lambda session: None)
    s2 = _session(test_root, "jsblin-turboprop", altitude_ft=5000.0, vc_kt=100.0)
    plain = trim(s2, strict=True)
    for a, b in ((checked.x, plain.x), (checked.u, plain.u), (checked.xdot, plain.xdot),
                 (np.array(checked.thrust_n), np.array(plain.thrust_n))):
        assert np.array_equal(a, b), (a, b)
    assert len(rates) == 2 and all(r.relative_rate_per_s <= RPM_RATE_TOL_PER_S for r in rates)
    names = tuple(f"propulsion/engine[{r.engine}]/propeller-rpm" for r in rates)
    _, rpm = s.simulate_recording(checked.x, np.tile(checked.u, (2, 1)), names)
    assert np.all(np.abs(rpm[1] - rpm[0]) / s.dt_s / rpm[0] <= 1e-9), rpm
