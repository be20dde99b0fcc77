"""Appendix B perturbation sizes (TM-78710), checked by independent evaluations here."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jsblin.errors import UsageError
from jsblin.perturbation import FLOOR_FRACTION, appendix_b_state_steps, control_steps

from _data import REFERENCE_DIR

REF = REFERENCE_DIR
G = 9.80665


def _table_i():
    return json.loads((REF / "tcv_b737_approach.json").read_text())["trim_states"]


def test_table_i_steps_by_hand():
    """At Table I's trim (TM-78710, v = p = q = r = phi = 0) Appendix B reduces to
    du = 0.01 u - w da, dw = 0.01 w + u da, dv = V db, and, with phi raised to 2/57.3,
    dq = Da sin(2/57.3) cos(theta), dp = |Da sin(theta) + a cos(theta) db|,
    dr = Da cos(2/57.3) cos(theta). Evaluated here from those reduced forms.
    """
    t = _table_i()
    u, w, th = t["UB"], t["WB"], t["THETA"]
    vt = math.sqrt(u**2 + w**2)
    da, db, d1 = 0.2 / 57.3, 0.1 / 57.3, 1.0 / 57.3
    ph = 2.0 / 57.3
    a = G * math.tan(ph) / vt
    Da = G * d1 / (vt * math.cos(ph) ** 2) - 0.01 * a
    expected = {
        "u": 0.01 * u - w * da, "w": 0.01 * w + u * da, "v": vt * db,
        "q": Da * math.sin(ph) * math.cos(th), "p": abs(Da * math.sin(th) + a * math.cos(th) * db),
        "r": Da * math.cos(ph) * math.cos(th), "theta": d1, "phi": d1, "psi": d1,
    }
    s = appendix_b_state_steps(t["UB"], t["WB"], t["QB"], t["THETA"], t["VB"], t["PB"], t["RB"],
                               t["PHI"], t["PSI"])
    got = s.as_dict()
    for name, value in expected.items():
        assert got[name] == pytest.approx(value, rel=1e-12), name
    assert s.guards == ()
    assert s.phi_used_rad == pytest.approx(ph, rel=1e-15)
    assert s.vt_m_s == pytest.approx(63.1098, abs=1e-4)  # sqrt(63.04486^2 + 2.8632^2), by hand
    # Orders of magnitude worked by hand: dV_T = 0.631 m/s; du ~ 0.631 - 0.010; dv ~ 63.11 * 0.001745.
    assert got["u"] == pytest.approx(0.6205, abs=2e-4)
    assert got["v"] == pytest.approx(0.1101, abs=1e-4)


def _full_formulas(u, w, q, th, v, p, r, ph, g=G, k=1.0):
    """Appendix B transcribed line by line (with phi's 2/57.3 floor), sizes taken absolute."""
    vt = (u * u + v * v + w * w) ** 0.5
    al = math.atan(w / u)  # u > 0 in the cases used
    be = math.asin(v / vt)
    dV, dal, dbe, dth, dph = 0.01 * vt * k, 0.2 / 57.3 * k, 0.1 / 57.3 * k, k / 57.3, k / 57.3
    if abs(ph) < 2 / 57.3:
        ph = 2 / 57.3 if ph >= 0 else -2 / 57.3
    ah = g * math.tan(ph) / vt
    dah = g * dph / (vt * math.cos(ph) ** 2) - ah / vt * dV
    return {
        "u": abs(dV * u / vt - w * dal - v * math.cos(al) * dbe),
        "w": abs(dV * w / vt + u * dal - v * math.sin(al) * dbe),
        "q": abs(dah * math.sin(ph) * math.cos(th) + r * dph + p * math.sin(ph) * dth),
        "v": abs(dV * v / vt + vt * math.cos(be) * dbe),
        "p": abs(-dah * math.sin(th) - ah * math.cos(th) * dbe),
        "r": abs(dah * math.cos(ph) * math.cos(th) - q * dph + p * math.cos(ph) * dth),
    }


@pytest.mark.parametrize("state", [
    (200.0, 15.0, 0.02, 0.1, -8.0, 0.05, -0.03, 0.3, 1.0),
    (120.0, -4.0, -0.01, -0.05, 3.0, -0.2, 0.1, -0.6, -2.0),
    (63.0, 2.9, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0),
])
def test_general_state_matches_transcription(state):
    """Every body step equals TM-78710 Appendix B transcribed line by line (nonzero v, p, q, r, phi) within
    rel 1e-12."""
    u, w, q, th, v, p, r, ph, psi = state
    s = appendix_b_state_steps(u, w, q, th, v, p, r, ph, psi).as_dict()
    for name, value in _full_formulas(u, w, q, th, v, p, r, ph).items():
        assert s[name] == pytest.approx(value, rel=1e-12), name


def test_phi_floor_keeps_sign():
    """TM-78710 Appendix B's |phi| floor of 2/57.3 keeps phi's sign (phi = 0 counts as +), exactly, and a
    larger bank gives a larger q step."""
    base = (63.0, 2.9, 0.0, -0.007, 0.0, 0.0, 0.0)
    s0 = appendix_b_state_steps(*base, 0.0, 0.0)
    s1 = appendix_b_state_steps(*base, 1.0 / 57.3, 0.0)
    sm = appendix_b_state_steps(*base, -1.0 / 57.3, 0.0)
    s5 = appendix_b_state_steps(*base, 5.0 / 57.3, 0.0)
    assert s0.phi_used_rad == s1.phi_used_rad == 2.0 / 57.3
    assert sm.phi_used_rad == -2.0 / 57.3
    assert s5.phi_used_rad == 5.0 / 57.3
    assert s0.q_rad_s == s1.q_rad_s > 0.0
    assert s5.q_rad_s > s0.q_rad_s  # dq ~ Da sin(phi): larger bank, larger step


def test_step_scale_scales_everything():
    """--step-scale 0.25 multiplies every step by 0.25 (rel 1e-13) and equals TM-78710 Appendix B's
    formulas with scaled primary sizes (rel 1e-12)."""
    state = (200.0, 15.0, 0.02, 0.1, -8.0, 0.05, -0.03, 0.3, 1.0)
    a = appendix_b_state_steps(*state).as_array()
    b = appendix_b_state_steps(*state, scale=0.25).as_array()
    np.testing.assert_allclose(b, 0.25 * a, rtol=1e-13)
    expected = _full_formulas(*state[:8], k=0.25)
    got = appendix_b_state_steps(*state, scale=0.25).as_dict()
    for name, value in expected.items():
        assert got[name] == pytest.approx(value, rel=1e-12)


def test_guard_fires_where_the_terms_cancel():
    """Where TM-78710 Appendix B's du = 0.01 u - w da vanishes (u = 100 da w) the step is floored at
    FLOOR_FRACTION of 0.01 V_T (rel 1e-12) and the guard reported."""
    w = 50.0
    u = 100.0 * (0.2 / 57.3) * w
    s = appendix_b_state_steps(u, w, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert "u" in s.guards
    assert s.u_m_s == pytest.approx(FLOOR_FRACTION * 0.01 * math.hypot(u, w), rel=1e-12)


@settings(max_examples=200, deadline=None)
@given(u=st.floats(5.0, 300.0), w=st.floats(-60.0, 60.0), v=st.floats(-30.0, 30.0),
       q=st.floats(-1.0, 1.0), p=st.floats(-2.0, 2.0), r=st.floats(-1.0, 1.0),
       theta=st.floats(-1.3, 1.3), phi=st.floats(-1.3, 1.3), psi=st.floats(-3.2, 3.2),
       scale=st.floats(0.01, 10.0))
def test_no_step_is_zero(u, w, q, theta, v, p, r, phi, psi, scale):
    """Across a wide hypothesis envelope every TM-78710 Appendix B step is finite and > 0, exactly."""
    s = appendix_b_state_steps(u, w, q, theta, v, p, r, phi, psi, scale=scale).as_array()
    assert np.all(np.isfinite(s)) and np.all(s > 0.0)


@pytest.mark.parametrize("kw", [dict(u=0.0, w=0.0), dict(scale=0.0), dict(scale=-1.0), dict(u=math.nan)])
def test_bad_inputs(kw):
    """V_T = 0, a scale <= 0 or a non-finite state is a UsageError (TM-78710 Appendix B's formulas divide
    by V_T)."""
    args = dict(u=60.0, w=2.0, q=0.0, theta=0.0, v=0.0, p=0.0, r=0.0, phi=0.0, psi=0.0) | kw
    scale = args.pop("scale", 1.0)
    with pytest.raises(UsageError):
        appendix_b_state_steps(**args, scale=scale)


def test_control_steps_are_one_percent_of_range():
    """1 % of (max - min) (Appendix B), times the scale, in the order given."""
    np.testing.assert_allclose(control_steps({"elevator": (-25.0, 15.0), "throttle": (0.0, 1.0)}),
                               [0.40, 0.01], rtol=1e-15)
    np.testing.assert_allclose(control_steps([(-20.0, 20.0)], scale=0.5), [0.2], rtol=1e-15)
    assert control_steps([]).shape == (0,)


@pytest.mark.parametrize("bad", [{"x": (1.0, 1.0)}, {"x": (2.0, 1.0)}, {"x": (0.0, math.inf)}, {"x": (1.0,)}])
def test_control_steps_reject_bad_ranges(bad):
    """A control range that is not a finite (min, max) with max > min is a UsageError naming the control
    (Appendix B's 1 % of the range needs one)."""
    with pytest.raises(UsageError, match="'x'"):
        control_steps(bad)


@pytest.mark.parametrize("scale, ok", [(1e-3, True), (99.9, True), (0.0, False), (100.0, False),
                                       (-1.0, False), (float("nan"), False), (float("inf"), False)])
def test_step_scale_is_checked_in_the_open_interval(scale, ok):
    """check_step_scale accepts (0, 100), the CLI's documented --step-scale range, and rejects the ends,
    NaN and infinity with a UsageError whose parameter is step_scale, exactly."""
    from jsblin.perturbation import check_step_scale

    if ok:
        assert check_step_scale(scale) == scale
    else:
        with pytest.raises(UsageError) as info:
            check_step_scale(scale)
        assert info.value.parameter == ("step_scale",) and str(info.value).startswith("step_scale must be")
