"""Outputs C, D of a linear model (issue 15 item 1): the kinematic rows against their analytic
derivatives, gamma = theta - alpha in wings-level flight, h_dot against JSBSim's own h_dot row
(``--with altitude``), nz and ny against a finite difference of JSBSim's load factors, and every
file format and python-control carrying them with units."""

import math

import numpy as np
import pytest

from jsblin.linear import load_json, load_mat, load_npz, save_json, save_mat, save_npz
from jsblin.linearize import linearize
from jsblin.outputs import output_set


def _synthetic(u=200.0, w=15.0, v=3.0, theta=0.08, phi=0.0):
    states = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
    units = ("m/s", "m/s", "rad/s", "rad", "m/s", "rad/s", "rad/s", "rad", "rad")
    x0 = np.array([u, w, 0.0, theta, v, 0.0, 0.0, phi, 0.0])
    rng = np.random.default_rng(1)
    return states, units, x0, np.zeros(9), rng.normal(size=(9, 9)), rng.normal(size=(9, 2))


def test_kinematic_rows_are_the_analytic_derivatives():
    """d alpha/d w = u/(u^2+w^2), d alpha/d u = -w/(u^2+w^2), d beta/d v = sqrt(u^2+w^2)/V^2,
    dV/du = u/V (textbook relations; rel. 1e-12), D = 0 for them, y0 = atan2(w, u) etc."""
    states, units, x0, xd, A, B = _synthetic()
    out = output_set(states, units, x0, xd, A, B)
    u, w, v = 200.0, 15.0, 3.0
    V = math.sqrt(u * u + v * v + w * w)
    row = dict(zip(out.names, out.C))
    i = {s: k for k, s in enumerate(states)}
    assert row["alpha"][i["w"]] == pytest.approx(u / (u * u + w * w), rel=1e-12)
    assert row["alpha"][i["u"]] == pytest.approx(-w / (u * u + w * w), rel=1e-12)
    assert row["beta"][i["v"]] == pytest.approx(math.sqrt(u * u + w * w) / V ** 2, rel=1e-12)
    assert row["vt"][i["u"]] == pytest.approx(u / V, rel=1e-12)
    y0 = dict(zip(out.names, out.y0))
    assert y0["alpha"] == pytest.approx(math.atan2(w, u), rel=1e-14)
    assert y0["beta"] == pytest.approx(math.asin(v / V), rel=1e-14)
    for name in ("alpha", "beta", "gamma", "vt", "h_dot"):
        assert np.all(out.D[out.names.index(name)] == 0.0)


def test_gamma_is_theta_minus_alpha_wings_level():
    """At v = phi = 0, gamma = theta - alpha exactly, so its row is theta's minus alpha's (abs 1e-12)."""
    states, units, x0, xd, A, B = _synthetic(v=0.0)
    out = output_set(states, units, x0, xd, A, B)
    row = dict(zip(out.names, out.C))
    theta = np.eye(9)[3]
    assert np.max(np.abs(row["gamma"] - (theta - row["alpha"]))) < 1e-12
    y0 = dict(zip(out.names, out.y0))
    assert y0["gamma"] == pytest.approx(0.08 - math.atan2(15.0, 200.0), abs=1e-12)


@pytest.fixture(scope="module")
def model_vi(trimmed):
    session, tp = trimmed("737", condition="VI", fcs="off")
    return session, tp, linearize(session, tp)


def test_nz_ny_follow_jsbsim_load_factors(model_vi):
    """nz, ny (rows and trim values) against central differences of JSBSim's own
    ``accelerations/Nz`` and ``Ny`` at the model's steps (each point evaluated twice: Nz is
    read one pass late). 737 at TM-78710 condition VI. Tolerance: 0.5 % of the row's largest
    entry (the kink-aware steps of w differ from the plain central difference here, CD0's
    breakpoint at alpha = 0); trim values within 1e-5 g."""
    session, tp, model = model_vi

    def load(x):
        session.xdot(x, tp.u)
        session.xdot(x, tp.u)
        return np.array([session.get_property("accelerations/Nz"), session.get_property("accelerations/Ny")])

    fd = _central_differences(load, model, tp)
    at_trim = load(tp.x)
    for k, name in enumerate(("nz", "ny")):
        row = model.C[model.outputs.index(name)]
        scale = np.max(np.abs(fd[k]))
        assert np.max(np.abs(row - fd[k])) < 5e-3 * scale, (name, row, fd[k])
        assert model.y0[model.outputs.index(name)] == pytest.approx(at_trim[k], abs=1e-5)


def test_h_dot_row_is_jsbsim_h_dot(trimmed):
    """With the altitude state, A's h row is JSBSim's velocities/h-dot-fps differentiated; the
    analytic h_dot output must agree (abs 1e-6 per unit, 737 condition VI with --with altitude)."""
    from jsblin.api import open_session
    from jsblin.trim import trim

    session = open_session("737", condition="VI", fcs="off", with_states=("altitude",))
    tp = trim(session)
    model = linearize(session, tp)
    row = model.C[model.outputs.index("h_dot")]
    a_row = model.A[model.states.index("h")]
    assert np.max(np.abs(row[:9] - a_row[:9])) < 1e-6 * np.max(np.abs(a_row))


def test_files_and_control_carry_outputs(model_vi, tmp_path):
    """JSON, NPZ and MAT round-trip C, D, y0 and the output names and units bit for bit; scipy.io
    and numpy read them in their natural form; python-control gets C, D, names and units."""
    import scipy.io

    _, _, model = model_vi
    for save, load, name in ((save_json, load_json, "m.json"), (save_npz, load_npz, "m.npz"),
                             (save_mat, load_mat, "m.mat")):
        back = load(save(model, tmp_path / name))
        assert back.outputs == model.outputs and back.output_units == model.output_units
        for key in ("C", "D", "y0"):
            assert np.array_equal(getattr(back, key), getattr(model, key)), (name, key)
    mat = scipy.io.loadmat(tmp_path / "m.mat")
    assert np.array_equal(mat["C"], model.C)
    assert [str(c[0]) for c in mat["outputs"].ravel()] == list(model.outputs)
    with np.load(tmp_path / "m.npz") as z:
        assert np.array_equal(z["D"], model.D)
        assert list(z["output_units"]) == list(model.output_units)
    sys = model.to_control()
    assert sys.output_labels == list(model.outputs)
    assert np.array_equal(np.asarray(sys.C), model.C)
    assert sys.output_units["nz"] == "g" and sys.state_units["u"] == "m/s" and sys.input_units["elevator"] == "deg"


def test_outputs_keep_their_meaning_in_wind_axes(model_vi):
    """C_wind dx_wind == C_body dx_body for dx_body = S dx_wind (rel 1e-12): an output is the same
    quantity in every axis system."""
    _, _, model = model_vi
    wind = model.to_axes("wind")
    S = np.asarray(wind.provenance["axes_transform"]["S"])
    dx = np.random.default_rng(3).normal(size=len(model.states))
    assert np.allclose(wind.C @ dx, model.C @ (S @ dx), rtol=1e-12, atol=1e-14)


def test_point_load_factors_follow_jsbsim_pilot_station(model_vi):
    """nz_p, ny_p at the 737's eyepoint (metrics/eyepoint-*-in less inertia/cg-*-in, structural
    inches to body metres) against central differences of JSBSim's own pilot-station load factors
    (-accelerations/n-pilot-z-norm, n-pilot-y-norm; evaluated three times, they read the previous
    pass's angular accelerations). Condition VI; tolerance 0.5 % of the row's largest entry, trim
    values within 1e-5 g."""
    session, tp, _ = model_vi
    g = session.get_property
    session.xdot(tp.x, tp.u)
    r_m = tuple(float(v) * 0.0254 for v in (-(g("metrics/eyepoint-x-in") - g("inertia/cg-x-in")),
                                             g("metrics/eyepoint-y-in") - g("inertia/cg-y-in"),
                                             -(g("metrics/eyepoint-z-in") - g("inertia/cg-z-in"))))
    model = linearize(session, tp, nz_at_m=r_m)

    def pilot(x):
        for _ in range(3):
            session.xdot(x, tp.u)
        return np.array([-g("accelerations/n-pilot-z-norm"), g("accelerations/n-pilot-y-norm")])

    fd = _central_differences(pilot, model, tp)
    at_trim = pilot(tp.x)
    for k, name in enumerate(("nz_p", "ny_p")):
        row = model.C[model.outputs.index(name)]
        assert np.max(np.abs(row - fd[k])) < 5e-3 * np.max(np.abs(fd[k])), (name, row, fd[k])
        assert model.y0[model.outputs.index(name)] == pytest.approx(at_trim[k], abs=1e-5)


def test_cli_outputs_flags(run_cli):
    """``--outputs`` with an unknown name and a bad ``--nz-at`` are one-line usage errors (exit 2,
    flags named); ``--split --outputs alpha,nz`` prints C and D for those and both blocks."""
    status, out, err = run_cli(["trim-and-linearize", "737", "--condition", "VI", "--outputs", "alpha,foo"])
    assert status == 2 and "unknown output 'foo'" in err and "--outputs" in err and len(err.strip().splitlines()) == 1
    status, out, err = run_cli(["trim-and-linearize", "737", "--condition", "VI", "--nz-at", "1,2"])
    assert status == 2 and "--nz-at takes three numbers" in err
    status, out, err = run_cli(["trim-and-linearize", "737", "--condition", "VI", "--outputs", "alpha,nz", "--split"])
    assert status == 0, err
    assert "outputs: alpha [rad], nz [g]" in out and "\nC:\n" in out
    assert "longitudinal block:" in out and "lateral block:" in out


def _central_differences(f, model, tp) -> np.ndarray:
    """Central differences of f (a vector of the state) at the trim with the model's own steps:
    one column per state."""
    fd = []
    for j, name in enumerate(model.states):
        h = model.steps[name]
        xp, xm = tp.x.copy(), tp.x.copy()
        xp[j] += h
        xm[j] -= h
        fd.append((f(xp) - f(xm)) / (2 * h))
    return np.array(fd).T
