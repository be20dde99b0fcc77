"""The step rule of jsblin.timestep: JSBSim's integrators on the linear model, and the choice."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jsblin.timestep import (ERROR_SHARE, Excitation, choose_time_step, finest_step_s, integration_error,
                             jsbsim_scheme_response)

_STATES = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")


def _model(A, B, x0=None):
    return SimpleNamespace(A=np.asarray(A, float), B=np.asarray(B, float), states=_STATES,
                           x0=np.zeros(9) if x0 is None else np.asarray(x0, float))


@settings(max_examples=30, deadline=None)
@given(a=st.floats(-5.0, -0.1), b=st.floats(0.1, 3.0), h=st.sampled_from([1 / 120, 1 / 480]))
def test_rates_are_rectangular_euler(a, b, h):
    """p_dot = a p + b du (a rate: rectangular Euler in FGPropagate) stepped from 0 under a unit step
    input is the geometric sum b ((1 + a h)^k - 1) / a, within 1e-9 relative."""
    A = np.zeros((9, 9))
    A[5, 5] = a
    B = np.zeros((9, 1))
    B[5, 0] = b
    dx = jsbsim_scheme_response(_model(A, B), np.ones((300, 1)), h)
    k = np.arange(300)
    np.testing.assert_allclose(dx[:, 5], b * ((1 + a * h) ** k - 1) / a, rtol=1e-9, atol=1e-14)


def test_velocities_are_adams_bashforth_2_and_turn_with_euler():
    """u_dot = a u + b du (force part: AB2, history starting at the first derivative) and
    v_dot = -u0 r with r driven by a rate equation (the kinematic part -omega x V: Euler), against an
    independent loop of the two schemes, within 1e-12."""
    u0, h = 200.0, 1 / 120
    A = np.zeros((9, 9))
    A[0, 0], A[6, 6] = -0.05, -1.0
    A[4, 6] = -u0
    B = np.zeros((9, 2))
    B[0, 0], B[6, 1] = 2.0, 0.3
    x0 = np.zeros(9)
    x0[0] = u0
    du = np.column_stack([np.ones(400), np.r_[np.zeros(10), np.ones(390)]])
    dx = jsbsim_scheme_response(_model(A, B, x0), du, h)
    u = np.zeros(400)
    r = np.zeros(400)
    v = np.zeros(400)
    f_prev = 2.0 * du[0, 0]
    for k in range(399):
        f = -0.05 * u[k] + 2.0 * du[k, 0]
        u[k + 1] = u[k] + h * (1.5 * f - 0.5 * f_prev)
        f_prev = f
        r[k + 1] = r[k] + h * (-r[k] + 0.3 * du[k, 1])
        v[k + 1] = v[k] + h * (-u0 * r[k])
    np.testing.assert_allclose(dx[:, 0], u, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(dx[:, 6], r, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(dx[:, 4], v, rtol=1e-12, atol=1e-12)


def _dutch_roll(sigma=-0.36, omega=3.02):
    """A lightly damped (r, phi)-like pair in the rate rows r and p, excited by a 1.5 s doublet."""
    A = np.zeros((9, 9))
    A[np.ix_([5, 6], [5, 6])] = [[sigma, omega], [-omega, sigma]]
    A[7, 5] = 1.0
    B = np.zeros((9, 1))
    B[6, 0] = 1.0

    def du(t):
        return (np.where((t >= 1.0) & (t < 1.75), 1.0, 0.0) - np.where((t >= 1.75) & (t < 2.5), 1.0, 0.0))[:, None]

    return _model(A, B), Excitation("rudder doublet", du, ("r", "phi"), 0.02)


def test_the_error_is_first_order_and_follows_the_mode_formula():
    """Forward Euler flies lambda - lambda^2 h / 2: the error of a mode's motion grows as
    |lambda|^2 h t / 2 while it lasts. For the 737-like Dutch roll (-0.36 +- 3.02j 1/s) the predicted
    error on r halves with the step (ratio 0.5 within 6 %: 0.479, the second-order rest) and is within 35 % of
    |lambda|^2 h / 2 * sqrt(int_0^T t^2 e^(2 sigma t) dt / T) (the free mode's RMS error over 15 s)."""
    model, exc = _dutch_roll()
    e120 = dict((s, v) for _, s, v, _ in integration_error(model, [exc], 1 / 120))
    e240 = dict((s, v) for _, s, v, _ in integration_error(model, [exc], 1 / 240))
    assert e240["r"] / e120["r"] == pytest.approx(0.5, rel=0.06)
    sigma, lam2, T = -0.36, 0.36**2 + 3.02**2, 15.0
    t = np.linspace(0.0, T, 20001)
    tau = math.sqrt(np.trapezoid(t**2 * np.exp(2 * sigma * t), t) / T)
    assert e120["r"] == pytest.approx(lam2 / 120 / 2 * tau, rel=0.35)


def test_the_rule_takes_the_coarsest_step_within_a_tenth_of_the_bound():
    """The chosen step is on the ladder 1/120 / 2^k, its predicted error is within a tenth of the 2 %
    bound and twice the step's is not (the coarsest that holds); the message names the state."""
    model, exc = _dutch_roll()
    step = choose_time_step(model, excitations=[exc])
    k = math.log2((1 / 120) / step.dt_s)
    assert k == pytest.approx(round(k), abs=1e-12) and k >= 1
    assert step.ok and not step.capped and step.worst_error[2] <= ERROR_SHARE * 0.02
    coarser = max(v for _, _, v, _ in integration_error(model, [exc], 2 * step.dt_s))
    assert coarser > ERROR_SHARE * 0.02
    assert "on r (rudder doublet)" in step.message and step.to_dict()["rate_hz"] == pytest.approx(1 / step.dt_s)


def test_the_cap_binds_and_says_so():
    """A run too long for the cap: 200 s at 65536 steps a run allows no finer step than 1/120 s halved
    once (1/240 s; exact binary fractions to 1e-15); the Dutch roll then stays over the bound, and the
    choice says the cap binds."""
    model, exc = _dutch_roll()
    assert finest_step_s(200.0) == pytest.approx(1 / 240, rel=1e-15)
    step = choose_time_step(model, excitations=[exc], duration_s=200.0)
    assert step.dt_s == pytest.approx(1 / 240, rel=1e-15) and step.capped and not step.ok
    assert "cap of 65536 steps per run binds" in step.message
