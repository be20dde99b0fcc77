"""Trim: every Table VI condition at both c.g.s, agreement with JSBSim's own FGTrim, the
thrust-limited descent, --strict, and holding calibrated airspeed.

Sources: issue 2 item 5 and "Done when" (residuals <= 1e-6 m/s^2 and 1e-7 rad/s^2; the
stock model at 20000 ft Mach 0.735 --fcs on within 0.05 deg alpha and 0.002 throttle of
JSBSim's full trim), TM-78710 Table VI (conditions), DESIGN.md (the stock 737 at 20000 ft
Mach 0.90 needs a descent). The independent check throughout is JSBSim's own FGTrim
(``do_trim(1)``) on a plain FGFDMExec of the same socket-free runtime copy.
"""

from __future__ import annotations

import json
import math

import jsbsim
import numpy as np
import pytest

from jsblin.errors import TrimError
from jsblin.trim import trim

LINEAR_TOL_M_S2 = 1e-6
ANGULAR_TOL_RAD_S2 = 1e-7
_FT = 0.3048
_CONDITIONS = ("I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX")


def _check_residuals(session, tp):
    """Recompute f(x, u) at the trim (not trusting tp.residuals) and hold it to the bounds."""
    xd = session.xdot(tp.x, tp.u)
    lin = np.abs(xd[[0, 1, 4]])   # u_dot, w_dot, v_dot
    ang = np.abs(xd[[2, 5, 6]])   # q_dot, p_dot, r_dot
    assert lin.max() <= LINEAR_TOL_M_S2, lin
    assert ang.max() <= ANGULAR_TOL_RAD_S2, ang
    # Wings level and steady: no Euler-angle rates either.
    assert np.max(np.abs(xd[[3, 7, 8]])) <= ANGULAR_TOL_RAD_S2
    return lin.max(), ang.max()


@pytest.mark.parametrize("cg", ["fwd", "aft"])
@pytest.mark.parametrize("cid", _CONDITIONS)
def test_every_table_vi_condition_trims_within_bounds(trimmed, cid, cg):
    """Conditions I-IX at the forward and aft c.g. (Table VI), default (bare-airframe) FCS:
    converged, residuals <= 1e-6 m/s^2 and 1e-7 rad/s^2 recomputed from f(x, u), wings
    level, at the table's altitude and Mach (held: within 1e-6), or the thrust-limited
    descent, checked the same way with the throttle at full."""
    s, tp = trimmed("737", condition=cid, cg=cg)
    assert tp.converged
    _check_residuals(s, tp)
    assert tp.how in ("level", "descent_at_thrust_limit")
    if tp.how == "level":
        assert tp.gamma_deg == pytest.approx(0.0, abs=1e-9)
    else:
        assert tp.gamma_deg < 0 and tp.u[s.throttle_index] == s.controls[s.throttle_index].max
    assert tp.mach == pytest.approx(tp.condition.table_mach, abs=1e-6)
    assert tp.altitude_m == tp.condition.altitude_m
    assert abs(tp.x[7]) < 1e-12 and abs(tp.beta_deg) < 1e-6


def _jsbsim_full_trim(fdm, alt_ft: float, mach: float, gamma_deg: float = 0.0):
    fdm["ic/h-sl-ft"] = alt_ft
    fdm["ic/mach"] = mach
    fdm["ic/gamma-deg"] = gamma_deg
    fdm.run_ic()
    fdm.do_trim(1)
    return fdm["aero/alpha-deg"], fdm["fcs/throttle-cmd-norm[0]"]


def _start_engines(fdm, n):
    for i in range(n):
        fdm[f"propulsion/engine[{i}]/set-running"] = 1


def test_stock_737_agrees_with_jsbsims_full_trim(trimmed, plain_fdm):
    """`jsblin trim 737 --altitude-ft 20000 --mach 0.735 --fcs on` against JSBSim's own full
    trim (do_trim(1)) on a plain FGFDMExec of the same socket-free runtime copy of the
    stock model: alpha within 0.05 deg, throttle within 0.002 (issue 2's bounds; JSBSim's
    trim itself stops at 1e-3 ft/s^2)."""
    s, tp = trimmed("737", altitude_ft=20000.0, mach=0.735, fcs="on")
    assert tp.how == "level"
    _check_residuals(s, tp)
    fdm = plain_fdm(s.runtime)
    _start_engines(fdm, s.n_engines)
    alpha_deg, throttle = _jsbsim_full_trim(fdm, 20000.0, 0.735)
    assert tp.alpha_deg == pytest.approx(alpha_deg, abs=0.05)
    assert tp.u[s.throttle_index] == pytest.approx(throttle, abs=0.002)


def test_stock_737_at_mach_0_90_needs_the_thrust_limited_descent(trimmed, plain_fdm):
    """Stock 737 at 20000 ft Mach 0.90 (DESIGN.md: "needs about a 4 deg descent"): level
    flight is out of thrust, so trim.how is descent_at_thrust_limit, gamma < 0, the axial
    deficit at full throttle is negative, residuals within bounds. Independent checks:
    JSBSim's FGTrim fails level at that Mach, and at jsblin's gamma it converges with the
    throttle within 0.002 of full and alpha within 0.05 deg of jsblin's."""
    s, tp = trimmed("737", altitude_ft=20000.0, mach=0.90, fcs="on")
    assert tp.how == "descent_at_thrust_limit"
    assert -6.0 < tp.gamma_deg < -1.0
    assert tp.level_deficit_m_s2 is not None and tp.level_deficit_m_s2 < 0
    assert tp.u[s.throttle_index] == 1.0
    _check_residuals(s, tp)
    assert any("needs more thrust" in n for n in tp.notes)
    fdm = plain_fdm(s.runtime)
    _start_engines(fdm, s.n_engines)
    with pytest.raises(jsbsim.TrimFailureError):
        _jsbsim_full_trim(fdm, 20000.0, 0.90, 0.0)
    fdm = plain_fdm(s.runtime)
    _start_engines(fdm, s.n_engines)
    alpha_deg, throttle = _jsbsim_full_trim(fdm, 20000.0, 0.90, tp.gamma_deg)
    assert throttle == pytest.approx(1.0, abs=0.002)
    assert tp.alpha_deg == pytest.approx(alpha_deg, abs=0.05)


def test_strict_refuses_the_descent_naming_u_dot(trimmed):
    """With strict=True the same point raises TrimError on the u_dot axis, with the axial
    acceleration left at full throttle (negative, and equal to the fallback's deficit
    within 1e-6 m/s^2)."""
    s, tp = trimmed("737", altitude_ft=20000.0, mach=0.90, fcs="on")
    with pytest.raises(TrimError, match="u_dot") as err:
        trim(s, strict=True)
    assert err.value.axis == "u_dot"
    assert err.value.residual < 0
    assert err.value.residual == pytest.approx(tp.level_deficit_m_s2, abs=1e-6)
    assert f"{err.value.residual:+.3f}" in str(err.value)


def test_condition_v_at_table_weight_flies_level(trimmed, plain_fdm):
    """A measured fact, not a wish: at Table VI condition V's weight (40 816 kg, much lighter
    than the stock 48 500 kg), c.g. 0.10 MAC, the JSBSim 737 does fly level at Mach 0.90,
    6096 m, with the throttle near 0.92. Independent check: JSBSim's FGTrim on the same
    patched runtime copy (flaps and gear as the trim's properties set them) converges
    level with the throttle within 0.002 and alpha within 0.05 deg of jsblin's."""
    s, tp = trimmed("737", condition="V")
    assert tp.how == "level"
    thr = tp.u[s.throttle_index]
    assert 0.85 < thr < 0.99
    fdm = plain_fdm(s.runtime)
    for name, value in tp.properties.items():
        if not name.startswith("ic/") or name == "ic/terrain-elevation-ft":
            fdm[name] = value
    alpha_deg, throttle = _jsbsim_full_trim(fdm, 6096.0 / _FT, 0.90)
    assert throttle == pytest.approx(thr, abs=0.002)
    assert tp.alpha_deg == pytest.approx(alpha_deg, abs=0.05)


def test_hold_vc_at_condition_v_holds_403_kt(trimmed):
    """--hold vc at condition V holds Table VI's 403 kt CAS: achieved (JSBSim's
    velocities/vc-kts) within 0.5 kt, and the Mach it gives is the ISA's Mach for 403 kt
    within 0.002 (DESIGN.md: 403 kt is Mach 0.859 at 6096 m)."""
    from jsblin.conditions import vc_kt_to_mach

    s, tp = trimmed("737", condition="V", hold="vc")
    assert tp.converged
    _check_residuals(s, tp)
    assert tp.vc_kt == pytest.approx(403.0, abs=0.5)
    assert tp.mach == pytest.approx(vc_kt_to_mach(403.0, 6096.0), abs=0.002)
    # Both the table's values and the achieved ones are reported.
    assert tp.condition.table_mach == 0.9 and tp.condition.table_vc_kt == 403.0
    assert any("403 kt" in n for n in tp.notes)


def test_gamma_flag_trims_a_steady_climb(trimmed):
    """--gamma-deg 3 on the stock model at 10000 ft Mach 0.5: how == "gamma", flight-path
    angle 3 deg (1e-9), residuals within bounds, and theta - alpha = gamma for wings-level
    flight without sideslip (1e-9 rad)."""
    s, tp = trimmed("737", altitude_ft=10000.0, mach=0.5, gamma_deg=3.0, fcs="on")
    assert tp.how == "gamma"
    assert tp.gamma_deg == pytest.approx(3.0, abs=1e-9)
    _check_residuals(s, tp)
    alpha = math.atan2(tp.x[1], tp.x[0])
    assert tp.x[3] - alpha == pytest.approx(math.radians(3.0), abs=1e-9)


def test_trim_properties_recreate_the_trim_in_plain_jsbsim(trimmed, plain_fdm):
    """The trim's `properties` (DESIGN.md: "the JSBSim property values that recreate the trim
    point in plain JSBSim"), set on a fresh FGFDMExec of the runtime copy followed by one
    run_ic(), give body accelerations within 1e-6 (ft/s^2 and rad/s^2, JSBSim's units):
    condition I (flaps 40, gear down, at 0 m: the terrain must be moved away), V (gear up,
    which the stock model starts with down) and the stock model with the FCS on."""
    accel = ("accelerations/udot-ft_sec2", "accelerations/wdot-ft_sec2", "accelerations/vdot-ft_sec2",
             "accelerations/pdot-rad_sec2", "accelerations/qdot-rad_sec2", "accelerations/rdot-rad_sec2")
    for flags in (dict(condition="I"), dict(condition="V", cg="aft"),
                  dict(altitude_ft=20000.0, mach=0.735, fcs="on")):
        s, tp = trimmed("737", **flags)
        fdm = plain_fdm(s.runtime)
        for name, value in tp.properties.items():
            fdm[name] = value
        fdm.run_ic()
        worst = max(abs(fdm[a]) for a in accel)
        assert worst <= 1e-6, (flags, {a: fdm[a] for a in accel})


def test_trim_command_says_where_it_departs_from_level_flight(run_cli):
    """`jsblin trim 737 --altitude-ft 20000 --mach 0.9 --fcs on` says in plain words that
    level flight needs more thrust, with the axial deficit and the flight-path angle it
    flew (issue 2 item 5); `--json` carries the same numbers in DESIGN.md's `trim` part."""
    argv = ["trim", "737", "--altitude-ft", "20000", "--mach", "0.9", "--fcs", "on"]
    status, text, _ = run_cli(argv)
    assert status == 0
    status, out, _ = run_cli(argv + ["--json"])
    assert status == 0
    doc = json.loads(out)
    t = doc["trim"]
    assert t["how"] == "descent_at_thrust_limit" and t["converged"] is True
    assert "NOT LEVEL" in text and "needs more thrust" in text
    assert f"{t['level_deficit_m_s2']:+.3f} m/s^2" in text
    assert f"gamma {t['gamma_deg']:.2f} deg" in text
    assert set(t["residuals"]) == {"u_dot", "w_dot", "q_dot", "v_dot", "p_dot", "r_dot"}


def test_trim_command_hold_vc_prints_table_and_achieved(run_cli):
    """`jsblin trim 737 --condition V --hold vc --json`: the document says airspeed was
    held, the table's Mach 0.900 and 403 kt, and the achieved airspeed within 0.5 kt of
    403 kt with the Mach it gave (about 0.859, DESIGN.md)."""
    status, out, _ = run_cli(["trim", "737", "--condition", "V", "--hold", "vc", "--json"])
    assert status == 0
    doc = json.loads(out)
    cond = doc["condition"]
    assert cond["hold"] == "vc" and cond["table_mach"] == 0.9 and cond["table_vc_kt"] == 403.0
    assert cond["achieved"]["vc_kt"] == pytest.approx(403.0, abs=0.5)
    assert cond["achieved"]["mach"] == pytest.approx(0.859, abs=0.002)


def test_engine_that_does_not_run_is_not_trimmed_as_a_glide():
    """A trim whose engines give no thrust at any throttle is a failure, not a thrust limit:
    the c172p with its magnetos switched off (its engine stops) must not come back as a
    14-degree 'descent at the thrust limit' but raise TrimError saying the engines give the
    same thrust at every throttle (independent check: thrust at idle and full throttle are
    read back equal before the trim)."""
    import numpy as np

    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.errors import TrimError
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("c172p")
    s = Session(config, root, explicit_condition("c172p", altitude_ft=4000.0, mach=None, vc_kt=100.0,
                                                 gamma_deg=None), "on")
    s.set_property("propulsion/magneto_cmd", 0)
    x = np.array([51.0, 2.0, 0, 0.04, 0, 0, 0, 0, 0])
    thrusts = []
    for throttle in (0.0, 1.0):
        s.xdot(x, np.array([throttle, 0.0, 0.0, 0.0]))
        thrusts.append(s.thrust_n())
    assert thrusts[0] == pytest.approx(thrusts[1], abs=1e-6)
    with pytest.raises(TrimError, match="same thrust .* at every throttle"):
        trim(s)


@pytest.mark.parametrize("altitude_ft, vc_kt", [(8000.0, 300.0), (5000.0, 280.0)])
def test_turbine_with_zero_thrust_slope_at_idle_trims_level(test_root, plain_fdm, altitude_ft, vc_kt):
    """The jsblin-afterburner test aircraft (the wheel's F100 turbine, throttle doubled into
    the engine as in the f16): Newton's first step, taken in the afterburner's steep range,
    lands at idle, where FGTurbine's trim thrust (idle + mil N2norm^2) has no slope. It must
    still trim level, below the afterburner; independent check: JSBSim's own FGTrim at the
    same Mach, alpha within 0.05 deg and throttle within 0.002 (the 737 test's bounds)."""
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    config, root = resolve_config("jsblin-afterburner", test_root)
    s = Session(config, root, explicit_condition(config.name, altitude_ft=altitude_ft, mach=None, vc_kt=vc_kt,
                                                 gamma_deg=None), config.default_fcs)
    tp = trim(s, strict=True)
    assert tp.how == "level"
    _check_residuals(s, tp)
    assert 0.0 < tp.u[s.throttle_index] < 0.5
    fdm = plain_fdm(s.runtime)
    _start_engines(fdm, s.n_engines)
    alpha_deg, throttle = _jsbsim_full_trim(fdm, altitude_ft, tp.mach)
    assert tp.alpha_deg == pytest.approx(alpha_deg, abs=0.05)
    assert tp.u[s.throttle_index] == pytest.approx(throttle, abs=0.002)


def test_a_model_that_is_not_finite_at_the_seed_is_a_one_line_trim_error(run_cli):
    """The wheel's paraglider at 1000 ft, 17 kt gives non-finite accelerations where Newton starts:
    the trim fails on exit 1 with one line saying so (it raised numpy's LinAlgError from the
    Newton step before, or reported an infinite thrust deficit), exact text for the condition."""
    status, out, err = run_cli(["trim", "paraglider", "--altitude-ft", "1000", "--vc-kts", "17"])
    assert status == 1 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "no trim at 1000 ft, 17 kt CAS: the model's accelerations are not finite" in err
