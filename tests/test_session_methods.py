"""The SI methods Session offers the rest of the package in JSBSim's place.

Each is checked against plain JSBSim (a bare FGFDMExec of the same runtime copy, driven by
property names and converted with this file's own ft -> m factor) or against a measured
JSBSim behaviour.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsblin.aircraft import named_condition, resolve_config
from jsblin.session import Session

_M_PER_FT = 0.3048
_XDOT = ("accelerations/udot-ft_sec2", "accelerations/wdot-ft_sec2", "accelerations/qdot-rad_sec2",
         "velocities/thetadot-rad_sec", "accelerations/vdot-ft_sec2", "accelerations/pdot-rad_sec2",
         "accelerations/rdot-rad_sec2", "velocities/phidot-rad_sec", "velocities/psidot-rad_sec")
_XDOT_SI = np.array([_M_PER_FT, _M_PER_FT, 1.0, 1.0, _M_PER_FT, 1.0, 1.0, 1.0, 1.0])


def test_jsbsim_trim_seed_is_fgtrims_own_answer(plain_fdm):
    """Session.jsbsim_trim_seed at Table VI condition VI gives what FGTrim (do_trim(1)) gives on a
    plain FGFDMExec started alike, to 1e-12 (rad, control units), with the pitch trim folded into
    the elevator and zeroed; its accelerations are within FGTrim's own tolerances (FGTrim.cpp:
    1e-3 ft/s^2, and a tenth of it for the rates)."""
    config, root = resolve_config("737")
    s = Session(config, root, named_condition(config, "VI"), "off")
    vt_m_s = s.true_airspeed_m_s(mach=s.condition.mach)
    u_start = np.array([0.0 if c.min <= 0.0 <= c.max else c.min for c in s.controls])
    seed = s.jsbsim_trim_seed(vt_m_s, 0.0, u_start)
    assert seed.converged and seed.status == "converged"
    assert s.get_property("fcs/pitch-trim-cmd-norm") == 0.0

    fdm = plain_fdm(s.runtime)
    fdm["ic/terrain-elevation-ft"] = s.get_property("ic/terrain-elevation-ft")
    for i in range(s.n_engines):
        fdm[f"propulsion/engine[{i}]/set-running"] = 1
    for name in (config.flap_property, config.gear_property, *s.kinematic_outputs):
        if name:  # the condition's flap and gear commands, and where they put the parts
            fdm[name] = s.get_property(name)
    fdm["ic/h-sl-ft"] = s.alt_m / _M_PER_FT
    fdm["ic/vt-fps"] = vt_m_s / _M_PER_FT
    fdm["ic/gamma-deg"] = 0.0
    for c, value in zip(s.controls, u_start):
        for p in c.properties:
            fdm[p] = value / c.per_property
    fdm.run_ic()
    fdm.do_trim(1)
    assert seed.alpha_rad == pytest.approx(fdm["aero/alpha-rad"], abs=1e-12)
    assert seed.beta_rad == pytest.approx(fdm["aero/beta-rad"], abs=1e-12)
    assert fdm["fcs/pitch-trim-cmd-norm"] != 0.0  # so the folding is exercised
    for c, value in zip(s.controls, seed.u):
        plain = fdm[c.properties[0]] + (fdm["fcs/pitch-trim-cmd-norm"] if c.name == "elevator" else 0.0)
        assert value == pytest.approx(plain * c.per_property, abs=1e-12), c.name

    a, b = seed.alpha_rad, seed.beta_rad
    x = np.array([vt_m_s * math.cos(a) * math.cos(b), vt_m_s * math.sin(a) * math.cos(b), 0.0, a,
                  vt_m_s * math.sin(b), 0.0, 0.0, 0.0, 0.0])
    xd = s.xdot(x, seed.u)
    assert np.all(np.abs(xd[[0, 1, 4]]) <= 1e-3 * _M_PER_FT), xd
    assert np.all(np.abs(xd[[2, 5, 6]]) <= 1e-4), xd


def test_recreate_properties_recreate_any_point_in_plain_jsbsim(fresh_trimmed, plain_fdm):
    """Session.recreate_properties at a point well off the trim (every state and the three surfaces
    moved; condition I with flaps 40 and gear down, and condition VI clean), set on a plain
    FGFDMExec followed by run_ic(), gives the nine derivatives JSBSim gives in the session
    (Session.read_xdot after Session.xdot, whose Euler-angle rates are relative to the turning
    horizon) to 1e-10 SI."""
    for cid in ("I", "VI"):
        s, tp = fresh_trimmed("737", condition=cid)
        x = tp.x + np.array([2.0, -1.0, 0.01, 0.02, 1.5, 0.02, -0.01, 0.05, 0.3])
        u = tp.u.copy()
        for name, du in (("elevator", 0.5), ("aileron", -0.8), ("rudder", 1.0)):
            u[s.control_index(name)] += du
        s.xdot(x, u)
        xd = s.read_xdot()
        fdm = plain_fdm(s.runtime)
        for name, value in s.recreate_properties(x, u).items():
            fdm[name] = value
        fdm.run_ic()
        plain = np.array([fdm[n] for n in _XDOT]) * _XDOT_SI
        np.testing.assert_allclose(plain, xd, rtol=0, atol=1e-10, err_msg=cid)


def test_constant_mass_keeps_the_fuel_and_restores_the_setting(fresh_trimmed):
    """Inside Session.constant_mass a 2 s flight at Table VI condition VI leaves the weight exactly
    as it was and the fuel-freeze setting is restored after; the control, the same flight outside
    it and with simulate's own freeze off (constant_mass=False), burns fuel (about 2 lb/s measured,
    so more than 0.5 kg in 2 s)."""
    s, tp = fresh_trimmed("737", condition="VI")
    u = np.tile(tp.u, (241, 1))
    before_kg = s.mass_properties().weight_kg
    with s.constant_mass():
        s.simulate(tp.x, u)
    assert s.mass_properties().weight_kg == before_kg
    assert s.get_property("propulsion/fuel_freeze") == 0.0
    s.simulate(tp.x, u, constant_mass=False)
    assert before_kg - s.mass_properties().weight_kg > 0.5


def test_a_failed_jsbsim_trim_says_so_and_leaves_the_controls():
    """Where FGTrim fails (measured: the stock 737 at 35000 ft, Mach 0.84, which jsblin's own Newton
    trims), jsbsim_trim_seed returns no answer, a status naming the failure, and the controls and
    pitch trim exactly where they started (FGTrim.cpp DoTrim restores its commands on failure)."""
    from jsblin.conditions import explicit_condition

    config, root = resolve_config("737")
    s = Session(config, root, explicit_condition("737", altitude_ft=35000.0, mach=0.84, vc_kt=None,
                                                 gamma_deg=0.0), "on")
    u_start = np.array([0.3, -0.1, 0.0, 0.0, 0.0])
    seed = s.jsbsim_trim_seed(s.true_airspeed_m_s(mach=0.84), 0.0, u_start)
    assert not seed.converged and seed.u is None and seed.alpha_rad is None
    assert seed.status.startswith("failed (") and len(seed.status) > len("failed ()")
    assert [s.get_property(c.properties[0]) * c.per_property for c in s.controls] == u_start.tolist()
    assert s.get_property("fcs/pitch-trim-cmd-norm") == 0.0


def test_simulate_derivatives_reads_what_the_flight_integrates():
    """The wheel's c172p at 5000 ft, 80 kt, an elevator step of 0.02 after 20 steps: the states
    are simulate's within 1e-12 relative (a second flight from the same trim); JSBSim steps the
    body rates by rectangular Euler, so (x[k+1] - x[k]) / h is the recorded p, q, r derivative
    within 1e-6 of its scale (the Earth-relative rates of the integrated inertial ones); row 0 is
    the zero-dt evaluation at the trim (within 1e-12 on the rates); one propeller, from 1524 m."""
    from jsblin.conditions import explicit_condition
    from jsblin.trim import trim

    config, root = resolve_config("c172p", None)
    s = Session(config, root, explicit_condition(config.name, altitude_ft=5000.0, mach=None, vc_kt=80.0,
                                                 gamma_deg=None), config.default_fcs)
    tp = trim(s)
    u = np.tile(tp.u, (241, 1))
    u[20:, s.control_index("elevator")] += 0.02
    x = s.simulate(tp.x, u)
    x2, xdot, rpm, alt_m = s.simulate_derivatives(tp.x, u)
    assert np.all(np.abs(x - x2) <= 1e-12 * (1.0 + np.abs(x)))
    for i in (2, 5, 6):
        assert np.max(np.abs((x2[1:, i] - x2[:-1, i]) / s.dt_s - xdot[:-1, i])) <= 1e-6 * np.max(np.abs(xdot[:, i]))
    assert np.max(np.abs(xdot[0, [0, 1, 2, 4, 5, 6]] - s.xdot(tp.x, tp.u)[[0, 1, 2, 4, 5, 6]])) < 1e-12
    assert rpm.shape == (241, 1) and alt_m[0] == pytest.approx(1524.0, abs=1e-6)
