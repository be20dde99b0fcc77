"""TM-78710 Eq. 12-16 (COEFF, INTEGRT) against closed-form LTI solutions, and the input grammar."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.signal import chirp, cont2discrete

from jsblin.errors import UnknownNameError, UsageError
from jsblin.response import (
    InputSpec,
    coeff,
    input_rate,
    input_signal,
    integrt,
    parse_input_spec,
)

# A damped oscillator x'' + 2 zeta w x' + w^2 x = w^2 u, states (x, x').
W_RAD_S, ZETA = 2.0, 0.3
WD = W_RAD_S * math.sqrt(1.0 - ZETA**2)
A_OSC = np.array([[0.0, 1.0], [-W_RAD_S**2, -2.0 * ZETA * W_RAD_S]])
B_OSC = np.array([[0.0], [W_RAD_S**2]])


def _exp_osc(t: float) -> np.ndarray:
    """Closed-form e^{At} of the oscillator: e^{-zeta w t}[cos(wd t) I + sin(wd t)/wd (A + zeta w I)]."""
    return math.exp(-ZETA * W_RAD_S * t) * (
        math.cos(WD * t) * np.eye(2) + math.sin(WD * t) / WD * (A_OSC + ZETA * W_RAD_S * np.eye(2)))


def _exact_osc(h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """TM-78710 Eq. 13-14 evaluated with A^-1 (the oscillator's A is invertible)."""
    e = _exp_osc(h)
    ai = np.linalg.inv(A_OSC)
    return e, ai @ (e - np.eye(2)) @ B_OSC, ai @ ai @ (e - A_OSC * h - np.eye(2)) @ B_OSC


def test_exact_coeff_matches_closed_form_oscillator():
    """Exact COEFF equals e^{Ah}, A^-1(e^{Ah}-I)B and A^-2(e^{Ah}-Ah-I)B (TM-78710 Eq. 13-14) to 1e-12."""
    for h in (1.0 / 120.0, 0.05, 0.3):
        e, p, q = _exact_osc(h)
        d = coeff(A_OSC, B_OSC, h, "exact")
        assert np.allclose(d.eah, e, rtol=0, atol=1e-12)
        assert np.allclose(d.p, p, rtol=0, atol=1e-12)
        assert np.allclose(d.q, q, rtol=0, atol=1e-12)
        assert np.allclose(d.drift, np.linalg.inv(A_OSC) @ (e - np.eye(2)), rtol=0, atol=1e-12)


def test_exact_step_and_ramp_responses_to_1e_10():
    """INTEGRT with the exact COEFF reproduces a damped oscillator's closed-form step and ramp responses
    within 1e-10."""
    # Step: x = 1 - e^{-zwt}(cos wd t + zw/wd sin wd t), input held (du_dot = 0). Ramp u = t: x = t -
    # 2z/w + e^{-zwt}(2z/w cos wd t + (2z^2-1)/wd sin wd t); the ramp is exactly du[k] + du_dot[k] tau
    # over each step with the forward difference.
    h = 1.0 / 120.0
    t = np.arange(1201) * h
    zw = ZETA * W_RAD_S
    d = coeff(A_OSC, B_OSC, h, "exact")
    step = np.ones((t.size, 1))
    x = integrt(d, np.zeros(2), None, step, input_rate(step, h, "zero"))
    x_step = 1.0 - np.exp(-zw * t) * (np.cos(WD * t) + zw / WD * np.sin(WD * t))
    assert np.max(np.abs(x[:, 0] - x_step)) < 1e-10
    ramp = t[:, None].copy()
    x = integrt(d, np.zeros(2), None, ramp, input_rate(ramp, h, "forward"))
    x_ramp = t - 2 * ZETA / W_RAD_S + np.exp(-zw * t) * (
        2 * ZETA / W_RAD_S * np.cos(WD * t) + (2 * ZETA**2 - 1) / WD * np.sin(WD * t))
    assert np.max(np.abs(x[:, 0] - x_ramp)) < 1e-10


def _pade_one_step_error(h: float) -> tuple[float, float, float]:
    """Errors of the Pade EAH, of P, and of one full step of Eq. 12 on a ramp, against closed form."""
    d = coeff(A_OSC, B_OSC, h, "pade")
    e, p, q = _exact_osc(h)
    dx, du, du_dot = np.array([0.3, -0.7]), np.array([0.4]), np.array([1.5])
    step_pade = d.eah @ dx + d.p @ du + d.q @ du_dot
    step_exact = e @ dx + p @ du + q @ du_dot
    return (float(np.max(np.abs(d.eah - e))), float(np.max(np.abs(d.p - p))),
            float(np.max(np.abs(step_pade - step_exact))))


def test_pade_local_error_is_third_order():
    """TM-78710 p. 5's Pade form has local error O(h^3): halving h divides the one-step errors by 7.6 to
    8.4, and the e^{Ah} error is |(Ah)^3|/12 within 20 %."""
    h = 0.01
    coarse, fine = _pade_one_step_error(h), _pade_one_step_error(h / 2)
    for c, f in zip(coarse, fine):
        assert 7.6 < c / f < 8.4, (c, f, c / f)
    # and the size is the leading term of the (1,1) Pade error, |(Ah)^3|/12, within 20 %
    lead = np.max(np.abs(np.linalg.matrix_power(A_OSC * h, 3))) / 12.0
    assert 0.8 * lead < coarse[0] < 1.2 * lead


def test_pade_q_matches_paper_series():
    """TM-78710 COEFF's Q = (h^2/2)(I + Ah/3)B matches A^-2(e^{Ah}-Ah-I)B to O(h^4): halving h divides the
    error by 15 to 17."""
    errs = []
    for h in (0.01, 0.005):
        errs.append(float(np.max(np.abs(coeff(A_OSC, B_OSC, h, "pade").q - _exact_osc(h)[2]))))
    assert 15.0 < errs[0] / errs[1] < 17.0


def test_singular_a_heading_like_integrator():
    """A singular A (an integrator on a lag, like psi): the exact form gives the closed-form held-input
    response within 1e-10 and the Pade form within 1e-3 (its O(h^2) global error)."""
    # x1' = x2, x2' = -a x2 + b u: x2 = (b/a)(1 - e^{-at}), x1 = (b/a)(t - (1 - e^{-at})/a).
    a, b, h = 0.8, 2.5, 1.0 / 120.0
    A = np.array([[0.0, 1.0], [0.0, -a]])
    B = np.array([[0.0], [b]])
    t = np.arange(2401) * h
    du = np.ones((t.size, 1))
    x = integrt(coeff(A, B, h, "exact"), np.zeros(2), None, du, None)
    x2 = b / a * (1 - np.exp(-a * t))
    x1 = b / a * (t - (1 - np.exp(-a * t)) / a)
    assert np.max(np.abs(x[:, 1] - x2)) < 1e-10
    assert np.max(np.abs(x[:, 0] - x1)) < 1e-10
    xp = integrt(coeff(A, B, h, "pade"), np.zeros(2), None, du, None)
    # global error of a third-order-local method is O(h^2): about 1e-4 over 20 s here
    assert np.max(np.abs(xp - x)) < 1e-3


def test_drift_term_integrates_trim_residual():
    """TM-78710 INTEGRT's X0DOTH term: with no input the exact form gives x0 + int_0^t e^{As} ds xdot0 in
    closed form within 1e-12, and the Pade form's drift matrix is exactly h I."""
    # For x1' = x2, x2' = -a x2 and xdot0 = (c1, c2): x2 = c2 (1 - e^{-at})/a, x1 = c1 t + c2 (t - (1 -
    # e^{-at})/a)/a.
    a, h = 0.8, 0.01
    A = np.array([[0.0, 1.0], [0.0, -a]])
    B = np.zeros((2, 1))
    c = np.array([0.02, -0.05])
    x0 = np.array([10.0, 3.0])
    t = np.arange(1001) * h
    du = np.zeros((t.size, 1))
    x = integrt(coeff(A, B, h, "exact"), x0, c, du, None)
    x2 = c[1] * (1 - np.exp(-a * t)) / a
    x1 = c[0] * t + c[1] * (t - (1 - np.exp(-a * t)) / a) / a
    assert np.max(np.abs(x - x0 - np.column_stack([x1, x2]))) < 1e-12
    d = coeff(A, B, h, "pade")
    assert np.allclose(d.drift, h * np.eye(2), rtol=0, atol=0)


def test_backward_rate_is_eq_15():
    """TM-78710 Eq. 15's backward difference du_dot[k] = (du[k] - du[k-1]) / h, the input zero before the
    run, exactly."""
    du = np.array([[0.0, 1.0], [2.0, 1.0], [2.0, -1.0]])
    r = input_rate(du, 0.5, "backward")
    assert np.allclose(r, [[0.0, 2.0], [4.0, 0.0], [0.0, -4.0]], rtol=0, atol=0)


_small = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, (4, 4), elements=_small), arrays(np.float64, (4, 2), elements=_small),
       st.floats(0.001, 0.2), st.booleans())
def test_exact_coeff_agrees_with_scipy_zoh_and_semigroup(A, B, h, singular):
    """Exact COEFF: e^{Ah} and P equal scipy.signal.cont2discrete's zero-order hold; two steps of h
    compose into one of 2h (e^{2Ah} = e^{Ah}^2, P(2h) = (e^{Ah} + I) P(h),
    Q(2h) = Q(h) + h P(h) + e^{Ah} Q(h)), also for a singular A (a zero column)."""
    if singular:
        A = A.copy()
        A[:, -1] = 0.0
    d1, d2 = coeff(A, B, h, "exact"), coeff(A, B, 2 * h, "exact")
    ad, bd, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 2))), h, method="zoh")
    assert np.allclose(d1.eah, ad, rtol=1e-10, atol=1e-12)
    assert np.allclose(d1.p, bd, rtol=1e-10, atol=1e-12)
    assert np.allclose(d2.eah, d1.eah @ d1.eah, rtol=1e-10, atol=1e-12)
    assert np.allclose(d2.p, (d1.eah + np.eye(4)) @ d1.p, rtol=1e-10, atol=1e-12)
    assert np.allclose(d2.q, d1.q + h * d1.p + d1.eah @ d1.q, rtol=1e-10, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, (3, 3), elements=_small), st.floats(0.001, 0.05))
def test_pade_eah_error_bounded_by_leading_term(A, h):
    """For random A, h the (1,1) Pade e^{Ah} differs from expm by at most 1.5 |Ah|^3 / 12 + 1e-15 (its
    leading error term -(Ah)^3/12, TM-78710 p. 5)."""
    z = np.linalg.norm(A * h, 2)
    err = np.linalg.norm(coeff(A, np.zeros((3, 1)), h, "pade").eah - coeff(A, np.zeros((3, 1)), h, "exact").eah, 2)
    assert err <= 1.5 * z**3 / 12.0 + 1e-15


# ---------------------------------------------------------------- input grammar

CONTROLS = (
    SimpleNamespace(name="throttle", unit="norm", min=0.0, max=1.0),
    SimpleNamespace(name="elevator", unit="deg", min=-20.0, max=20.0),
    SimpleNamespace(name="aileron", unit="deg", min=-20.0, max=20.0),
    SimpleNamespace(name="rudder", unit="deg", min=-25.0, max=25.0),
)


def test_parse_examples_from_the_issue():
    """The examples of issue 5: elevator:doublet:0.5deg:2s, aileron:pulse:2deg:1s, throttle:step:5%."""
    s = parse_input_spec("elevator:doublet:0.5deg:2s", CONTROLS)
    assert (s.control, s.shape, s.amplitude, s.duration_s, s.start_s) == ("elevator", "doublet", 0.5, 2.0, 0.0)
    s = parse_input_spec("aileron:pulse:2deg:1s", CONTROLS)
    assert (s.shape, s.amplitude, s.duration_s) == ("pulse", 2.0, 1.0)
    s = parse_input_spec("throttle:step:5%", CONTROLS)
    assert s.shape == "step" and s.amplitude == pytest.approx(0.05, abs=1e-15) and s.duration_s is None


def test_parse_units_and_defaults():
    """Input specs as the INPUT_GRAMMAR says, computed by hand: rad to deg by 180/pi, % of the range, N
    through thrust per throttle, ms, @START and the sweep range, within rel 1e-6."""
    assert parse_input_spec("elevator:step:0.01rad", CONTROLS).amplitude == pytest.approx(0.01 * 180 / math.pi)
    assert parse_input_spec("elevator:pulse:10%", CONTROLS).amplitude == pytest.approx(4.0)
    s = parse_input_spec("throttle:step:5000N", CONTROLS, newton_per_unit={"throttle": 50000.0})
    assert s.amplitude == pytest.approx(0.1)
    s = parse_input_spec("rudder:doublet:-1.5@1.5s", CONTROLS)
    assert (s.amplitude, s.duration_s, s.start_s) == (-1.5, 2.0, 1.5)
    assert parse_input_spec("aileron:pulse:1deg:500ms", CONTROLS).duration_s == pytest.approx(0.5)
    s = parse_input_spec("rudder:sweep:1deg", CONTROLS)
    assert (s.duration_s, s.f0_hz, s.f1_hz) == (20.0, 0.1, 2.0)
    s = parse_input_spec("rudder:sweep:1deg:30s:0.2-3Hz", CONTROLS)
    assert (s.duration_s, s.f0_hz, s.f1_hz) == (30.0, 0.2, 3.0)


@pytest.mark.parametrize("text, words", [
    ("elevatr:doublet:1deg", ["unknown control 'elevatr'", "elevator"]),
    ("elevator:wiggle:1deg", ["SHAPE must be", "doublet", "'wiggle'"]),
    ("elevator:doublet", ["needs an AMPLITUDE"]),
    ("elevator:doublet:1psi", ["unit 'psi'", "deg", "%"]),
    ("elevator:step:1deg:2s", ["step takes no DURATION"]),
    ("elevator:pulse:1deg:0s", ["DURATION must be > 0"]),
    ("elevator:pulse:1deg:two", ["DURATION must be a time", "'two'"]),
    ("rudder:sweep:1deg:10s:fast", ["F0-F1", "'fast'"]),
    ("throttle:step:1000N", ["needs throttle's thrust"]),
    ("elevator", ["CONTROL:SHAPE:AMPLITUDE"]),
    ("elevator:doublet:1deg@-1s", ["START must be >= 0"]),
    ("elevator:csv=/nonexistent/x.csv", ["cannot read", "/nonexistent/x.csv"]),
])
def test_parse_errors_are_one_line_and_name_the_problem(text, words):
    """Every malformed spec is a one-line UsageError holding the given words (errors.py's rule; an unknown
    control is an UnknownNameError)."""
    with pytest.raises(UsageError) as info:
        parse_input_spec(text, CONTROLS)
    msg = str(info.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)
    if text.startswith("elevatr"):
        assert isinstance(info.value, UnknownNameError)


def test_shapes_sampled():
    """Doublet, pulse and step sampled on a 0.01 s grid are the INPUT_GRAMMAR's shapes exactly: +A then -A
    for D/2 each, A for D, A from START, zero before."""
    h = 0.01
    t = np.arange(501) * h
    specs = [parse_input_spec("elevator:doublet:0.5deg:2s@1s", CONTROLS),
             parse_input_spec("aileron:pulse:2deg:1s", CONTROLS),
             parse_input_spec("throttle:step:5%@0.5", CONTROLS)]
    du = input_signal(specs, CONTROLS, t)
    assert du.shape == (501, 4)
    e = du[:, 1]
    assert np.all(e[t < 1 - 1e-9] == 0) and np.all(e[(t > 1 - 1e-9) & (t < 2 - 1e-9)] == 0.5)
    assert np.all(e[(t > 2 - 1e-9) & (t < 3 - 1e-9)] == -0.5) and np.all(e[t > 3 - 1e-9] == 0)
    assert np.count_nonzero(e == 0.5) == 100 and np.count_nonzero(e == -0.5) == 100
    assert np.count_nonzero(du[:, 2] == 2.0) == 100 and du[0, 2] == 2.0
    assert np.all(du[t < 0.5 - 1e-9, 0] == 0) and np.all(du[t > 0.5 - 1e-9, 0] == pytest.approx(0.05))
    assert np.all(du[:, 3] == 0)


def test_inputs_on_one_control_add():
    """Two inputs on one control add, as INPUT_GRAMMAR says: step 1 plus a 0.5 s pulse of 2 is 3 then 1
    (np.allclose, rel 1e-5)."""
    t = np.arange(11) * 0.1
    a = parse_input_spec("rudder:step:1", CONTROLS)
    b = parse_input_spec("rudder:pulse:2:0.5", CONTROLS)
    du = input_signal([a, b], CONTROLS, t)
    assert np.allclose(du[:, 3], [3, 3, 3, 3, 3, 1, 1, 1, 1, 1, 1])


def test_sweep_is_scipy_linear_chirp():
    """The sweep equals scipy.signal.chirp(method='linear', phi=-90) from F0 to F1 over DURATION within
    1e-9, and is exactly zero outside."""
    s = parse_input_spec("aileron:sweep:1.5deg:10s:0.2-3@2s", CONTROLS)
    t = np.arange(0, 14, 1 / 120)
    sig = s.signal(t)
    tau = t - 2.0
    inside = (tau >= 0) & (tau < 10 - 1e-9)
    ref = 1.5 * chirp(tau, f0=0.2, t1=10.0, f1=3.0, method="linear", phi=-90)
    assert np.max(np.abs(sig[inside] - ref[inside])) < 1e-9
    assert np.all(sig[~inside] == 0)


def test_csv_input(tmp_path):
    """csv=FILE is interpolated linearly with end values held, as np.interp by hand (np.allclose, rel
    1e-5); times that do not increase strictly are a UsageError."""
    f = tmp_path / "stick.csv"
    f.write_text("time_s,elevator_deg\n0,0\n1,2\n2,0\n3,-1\n")
    s = parse_input_spec(f"elevator:csv={f}", CONTROLS)
    v = s.signal(np.array([-1.0, 0.5, 1.0, 1.5, 2.5, 5.0]))
    assert np.allclose(v, [0.0, 1.0, 2.0, 1.0, -0.5, -1.0])
    assert np.allclose(s.scaled(2.0).signal(np.array([0.5])), [2.0])
    bad = tmp_path / "bad.csv"
    bad.write_text("0,0\n1,1\n1,2\n")
    with pytest.raises(UsageError, match="increase strictly"):
        parse_input_spec(f"elevator:csv={bad}", CONTROLS)


@settings(max_examples=50, deadline=None)
@given(st.floats(-5, 5).filter(lambda a: abs(a) > 1e-3), st.integers(2, 40), st.integers(0, 50))
def test_doublet_has_zero_mean_and_peak_amplitude(amp, half_steps, start_steps):
    """A doublet on a grid holding its edges sums to zero within 1e-9 |A| N and peaks exactly at |A| over
    exactly 2 x half-steps samples (hypothesis)."""
    h = 1 / 120
    spec = InputSpec(text="x", control="elevator", unit="deg", shape="doublet", amplitude=amp,
                     duration_s=2 * half_steps * h, start_s=start_steps * h)
    t = np.arange(start_steps + 2 * half_steps + 20) * h
    v = spec.signal(t)
    assert abs(v.sum()) < 1e-9 * abs(amp) * t.size
    assert np.max(np.abs(v)) == abs(amp)
    assert np.count_nonzero(v) == 2 * half_steps
