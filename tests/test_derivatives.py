"""Measured lateral derivatives, the increment patch and the affine lateral model.

Sources and independent computations:

- the stock JSBSim 737 (``aircraft/737/737.xml`` of the jsbsim wheel): its constant
  coefficients CYb = -1, Clb = -0.09, Cnb = 0.26 per rad about the aerodynamic
  reference point, moved to the c.g. by ``M = r x F`` with the geometry read from the
  same XML, written out here;
- the 9-state linear model of :func:`jsblin.linearize.linearize` (TM-78710 JACMAT) for
  the lateral eigenvalues, and re-linearizations of the patched nonlinear model for the
  increment columns;
- AEDC-TR-75 Appendix A's coupling ``[Ix -Ixz; -Ixz Iz][p_dot r_dot] = [L N]`` and the
  definitions beta = atan2(v, sqrt(u^2 + w^2)), qbar = rho V^2 / 2 for the property tests.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jsblin import derivatives as D
from jsblin._numerics import bracketed_zero
from jsblin.errors import PropertyError, UnknownNameError, UsageError
from jsblin.linear import BODY_STATES
from jsblin.stability import lateral as L
from jsblin.stability.boundary import sample_boundary
from jsblin.stability.lateral import (
    LATERAL_BODY_STATES,
    LATERAL_DERIVATIVES,
    LateralAircraft,
    lateral_problem,
    lateral_sensitivities,
)


@pytest.fixture(scope="module")
def patched():
    """The 737 at Table VI condition VI (bare airframe), with the increment patch, trimmed."""
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("737")
    cond = named_condition(config, "VI")
    s = Session(config, root, cond, "off", D.increment_patch())
    tp = trim(s)
    model = linearize(s, tp)
    d = D.measure_lateral_derivatives(s, tp)
    return dict(config=config, root=root, condition=cond, session=s, trim=tp, model=model, derivs=d,
                problem=lateral_problem(model, d))


def _xml_constant(aero: ET.Element, name: str) -> float:
    f = aero.find(f".//function[@name='aero/coefficient/{name}']")
    return float(f.find("product/value").text)


def test_zero_increment_roots_equal_lateral_eigenvalues(patched):
    """At zero increments the lateral characteristic equation's roots are the 9-state model's
    lateral eigenvalues (dutch_roll, roll, spiral as named by jsblin.modes).

    Tolerance 1e-6 1/s: the lateral block neglects the lateral-longitudinal coupling of the
    9-state model (entries below 2e-4 with velocities scaled by V at this symmetric trim),
    which moves the roots by about 1e-7 1/s. It has no heading either: on JSBSim's WGS84
    ellipsoid a heading change turns the local horizon about the body x axis at
    V (1/R_m - 1/R_n) per radian (the two radii of curvature at the equator, 2.4e-7 1/s here,
    checked against that formula to 2 %), a heading-roll loop that moves the spiral root by
    1.0e-6 1/s; the 9-state eigenvalues are taken with that one entry out.
    """
    from jsblin.modes import analyze_modes

    prob = patched["problem"]
    eq = prob.equation(("Cnb", "Clb"))
    assert np.allclose(eq.base_values, [patched["derivs"].values["Cnb"], patched["derivs"].values["Clb"]])
    model, tp = patched["model"], patched["trim"]
    i_phi, i_psi = BODY_STATES.index("phi"), BODY_STATES.index("psi")
    a, f = 6378137.0, 1.0 / 298.257223563
    e2 = f * (2.0 - f)
    h = patched["session"].alt_m
    heading_roll = math.hypot(tp.x[0], tp.x[1]) * (1.0 / (a * (1.0 - e2) + h) - 1.0 / (a + h))
    assert model.A[i_phi, i_psi] == pytest.approx(heading_roll, rel=0.02)
    A = np.array(model.A, dtype=float)
    A[i_phi, i_psi] = 0.0
    table = analyze_modes(A, BODY_STATES, trim_speed_m_s=prob.derivatives.geometry.airspeed_m_s)
    ref = np.sort_complex(np.array([complex(z) for m in table.modes
                                    if m.name in ("dutch_roll", "roll", "spiral", "roll_spiral") for z in m.eigenvalues]))
    assert ref.size == 4
    assert prob.coupling < 2e-4
    got = np.sort_complex(eq.roots(eq.base_values))
    assert np.max(np.abs(got - ref)) < 1e-6
    # The polynomial's own roots (companion matrix of F_i), not the matrix eigenvalues.
    poly = np.sort_complex(np.roots(eq.coefficients(eq.base_values)[::-1]))
    assert np.max(np.abs(poly - ref)) < 1e-6


def test_measured_derivatives_match_the_xml_moved_to_the_cg(patched):
    """The 737's effective body-axis derivatives about the c.g. against its XML constants.

    Independent computation: 737.xml's CYb, Clb, Cnb about AERORP (x 625 in, z 24 in),
    the side force turned into body axes (``CY_body = CYb - CD`` per rad, CD the trim drag
    coefficient), and the moment of the side force about the c.g.
    ``L = -r_z F_y``, ``N = r_x F_y`` with r = AERORP - c.g. in body axes. Tolerance 5e-4
    per rad: the model's CD rises with |beta| (CDbeta table), so the 5-point slope
    differs from the linear transfer by its 5/3-point spread (1e-4).

    Against the bare XML constants (``|Cnb - 0.26| < 0.03``, ``|Clb + 0.09| < 0.07``): the
    XML's terms are linear in beta, but they are about a reference point 1.85 ft behind
    and 5.3 ft above this c.g., which adds +0.020 to Cnb and -0.058 to Clb.
    """
    d, s = patched["derivs"], patched["session"]
    aero = ET.parse(Path(s.runtime.root) / "aircraft" / "737" / "737.xml").getroot().find("aerodynamics")
    cyb, clb, cnb = (_xml_constant(aero, n) for n in ("CYb", "Clb", "Cnb"))
    assert (cyb, clb, cnb) == (-1.0, -0.09, 0.26)
    rp = ET.parse(Path(s.runtime.root) / "aircraft" / "737" / "737.xml").getroot().find(
        "metrics/location[@name='AERORP']")
    x_rp, z_rp = float(rp.find("x").text), float(rp.find("z").text)
    mp = s.mass_properties()
    r_x_ft = -(x_rp - mp.cg_x_in) / 12.0
    r_z_ft = -(z_rp - mp.cg_z_in) / 12.0
    b_ft = s.get_property("metrics/bw-ft")
    s.xdot(patched["trim"].x, patched["trim"].u)
    cd = s.get_property("forces/fwx-aero-lbs") / (s.get_property("aero/qbar-psf") * s.get_property("metrics/Sw-sqft"))
    assert 0.01 < cd < 0.05
    cy_body = cyb - cd
    expect = {"CYb": cy_body, "Clb": clb - r_z_ft / b_ft * cy_body, "Cnb": cnb + r_x_ft / b_ft * cy_body,
              "Clp": -0.4, "Clr": 0.09, "Cnr": -0.35, "CYp": 0.0, "CYr": 0.0, "Cnp": 0.0}
    for name, value in expect.items():
        assert abs(d.values[name] - value) < 5e-4, (name, d.values[name], value)
    assert abs(d.values["Cnb"] - cnb) < 0.03
    assert abs(d.values["Clb"] - clb) < 0.07


def test_patch_reproduces_predicted_change_of_A(patched):
    """Re-linearizing the patched nonlinear model with one increment set moves A by dA * X.

    Independent computation: the 9-state Jacobian of the patched JSBSim model (JACMAT,
    5 points) against the analytic columns of :func:`lateral_sensitivities`; tolerance 1e-3
    of the largest predicted change (measured: 1e-7). A wrong sign of the product of
    inertia gives 0.13 here.
    """
    from jsblin.linearize import linearize
    from jsblin.trim import trim

    s, a0 = patched["session"], patched["model"].A
    dA = lateral_sensitivities(patched["derivs"].geometry, BODY_STATES)
    try:
        for k, name in enumerate(LATERAL_DERIVATIVES):
            x = 0.05 if name[-1] == "b" else 0.2
            D.set_increments(s, {name: x})
            a1 = linearize(s, trim(s)).A
            D.set_increments(s, {name: 0.0})
            pred = dA[k] * x
            assert np.max(np.abs(a1 - a0 - pred)) < 1e-3 * np.max(np.abs(pred)), name
    finally:
        D.set_increments(s, {n: 0.0 for n in LATERAL_DERIVATIVES})


def test_zero_increments_fly_as_the_stock_model(patched):
    """The patched copy with every increment zero linearizes as the unpatched one (1e-12 of A)."""
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim

    stock = Session(patched["config"], patched["root"], patched["condition"], "off")
    a_stock = linearize(stock, trim(stock)).A
    assert np.max(np.abs(a_stock - patched["model"].A)) <= 1e-12 * np.max(np.abs(a_stock))
    assert D.get_increments(patched["session"]) == {n: 0.0 for n in LATERAL_DERIVATIVES}
    with pytest.raises(PropertyError):
        D.set_increments(stock, {"Cnb": 0.1})


def test_names_are_checked(patched):
    with pytest.raises(UnknownNameError, match="allowed: CYb"):
        D.increment_property("Cnbeta")
    with pytest.raises(UnknownNameError):
        patched["problem"].equation(("Cnb", "Clbeta"))
    with pytest.raises(UsageError, match="distinct"):
        patched["problem"].equation(("Cnb", "Cnb"))
    with pytest.raises(UsageError, match="finite"):
        D.set_increments(patched["session"], {"Cnb": float("nan")})


def _geometry(**kw) -> LateralAircraft:
    base = dict(name="737-like", wing_area_m2=108.8, span_m=28.9, qbar_pa=17600.0, airspeed_m_s=232.3, rho_kg_m3=0.65,
                mass_kg=40816.0, ixx_kg_m2=5.08e5, izz_kg_m2=1.627e6, ixz_kg_m2=1.06e5, alpha_rad=0.003,
                beta_rad=0.0, theta_rad=0.003, u_m_s=232.3, v_m_s=0.0, w_m_s=0.69, p_rad_s=0.0, r_rad_s=0.0)
    base.update(kw)
    # consistent air data: V from the velocities, rho from qbar
    base["airspeed_m_s"] = math.sqrt(base["u_m_s"] ** 2 + base["v_m_s"] ** 2 + base["w_m_s"] ** 2)
    base["rho_kg_m3"] = 2 * base["qbar_pa"] / base["airspeed_m_s"] ** 2
    return LateralAircraft(**base)


@settings(max_examples=40, deadline=None)
@given(ixx=st.floats(1e4, 1e7), izz=st.floats(1e4, 1e7), frac=st.floats(-0.9, 0.9),
       name=st.sampled_from(LATERAL_DERIVATIVES))
def test_moment_columns_satisfy_the_inertia_coupling(ixx, izz, frac, name):
    """[Ixx -Ixz; -Ixz Izz] applied to the p_dot, r_dot rows gives the bare moment rows
    (qbar S b per unit derivative in the one axis, zero in the other); side-force
    increments touch only v_dot, by qbar S / m per unit of beta."""
    ixz = frac * math.sqrt(ixx * izz)
    g = _geometry(ixx_kg_m2=ixx, izz_kg_m2=izz, ixz_kg_m2=ixz)
    dA = lateral_sensitivities(g, BODY_STATES, (name,))[0]
    iv, ip, ir = (BODY_STATES.index(s) for s in ("v", "p", "r"))
    L = ixx * dA[ip] - ixz * dA[ir]
    N = izz * dA[ir] - ixz * dA[ip]
    qsb = g.qbar_pa * g.wing_area_m2 * g.span_m
    col = {"b": iv, "p": ip, "r": ir}[name[-1]]
    per = 1.0 / g.airspeed_m_s if name[-1] == "b" else g.span_m / (2 * g.airspeed_m_s)
    if name.startswith("CY"):
        assert np.allclose(L, 0.0) and np.allclose(N, 0.0)
        assert math.isclose(dA[iv, col], g.qbar_pa * g.wing_area_m2 * per / g.mass_kg, rel_tol=1e-9)
        assert np.count_nonzero(np.delete(dA, iv, axis=0)) == 0
    else:
        own, other = (L, N) if name.startswith("Cl") else (N, L)
        assert math.isclose(own[col], qsb * per, rel_tol=1e-9)
        assert np.max(np.abs(other)) <= 1e-9 * qsb * per
        assert np.count_nonzero(dA[iv]) == 0


@settings(max_examples=40, deadline=None)
@given(u=st.floats(50, 300), v=st.floats(-30, 30), w=st.floats(-30, 30), p=st.floats(-0.5, 0.5),
       r=st.floats(-0.5, 0.5), var=st.sampled_from("bpr"))
def test_variable_gradient_matches_finite_differences(u, v, w, p, r, var):
    """The columns' chain rule against central differences of qbar(V) * s(u, v, w, p, r),
    s = atan2(v, sqrt(u^2+w^2)) (JSBSim's beta) or p b/2V, r b/2V; rho held. 1e-6 relative."""
    rho, b = 0.65, 28.9
    vt = math.sqrt(u * u + v * v + w * w)
    g = _geometry(u_m_s=u, v_m_s=v, w_m_s=w, p_rad_s=p, r_rad_s=r, qbar_pa=0.5 * rho * vt * vt)

    def f(x):
        uu, ww, vv, pp, rr = x[0], x[1], x[4], x[5], x[6]
        V = math.sqrt(uu * uu + vv * vv + ww * ww)
        s = {"b": math.atan2(vv, math.hypot(uu, ww)), "p": pp * b / (2 * V), "r": rr * b / (2 * V)}[var]
        return 0.5 * rho * V * V * s

    x0 = np.array([u, w, 0.0, 0.0, v, p, r, 0.0, 0.0])
    num = np.zeros(9)
    for i in range(9):
        h = 1e-4 * (1.0 if i in (0, 1, 4) else 0.01)
        e = np.zeros(9)
        e[i] = h
        num[i] = (f(x0 + e) - f(x0 - e)) / (2 * h)
    got = L._variable_gradient(g, var)
    scale = 0.5 * rho * vt * vt * (1.0 / vt if var == "b" else b / (2 * vt))
    assert np.max(np.abs(got - num)) < 1e-6 * scale + 1e-9


def test_problem_matrix_is_affine_in_absolute_coordinates(patched):
    """LateralProblem.matrix at absolute values X equals A0 + sum (X - X0) dA, and the
    characteristic equation's roots there equal its eigenvalues."""
    prob = patched["problem"]
    x0 = prob.derivatives.values
    vals = {"Cnb": x0["Cnb"] - 0.1, "Clb": x0["Clb"] + 0.05, "Cnr": x0["Cnr"] * 2}
    a = prob.matrix(vals)
    dA = lateral_sensitivities(prob.derivatives.geometry, LATERAL_BODY_STATES, tuple(vals))
    pred = prob.A + sum((vals[n] - x0[n]) * dA[k] for k, n in enumerate(vals))
    assert np.allclose(a, pred, rtol=0, atol=1e-14)
    eq = prob.equation(tuple(vals))
    got = np.sort_complex(eq.roots(np.array(list(vals.values()))))
    assert np.allclose(got, np.sort_complex(np.linalg.eigvals(a)), atol=1e-10)


def test_increment_columns_agree_with_the_lateral_equation_of_appendix_a(patched):
    """The body-state (v) columns, by the chain rule at the trim, against Appendix A's
    beta-state columns (L_beta, N_r, C1, C2, C3, written independently) for the same
    aircraft data moved to v = V beta (diag(V, 1, 1, 1) S diag(1/V, 1, 1, 1)); 1e-12 relative."""
    g = patched["derivs"].geometry
    ac = LateralAircraft(name="737", mass_kg=g.mass_kg, wing_area_m2=g.wing_area_m2, span_m=g.span_m,
                         ixx_kg_m2=g.ixx_kg_m2, izz_kg_m2=g.izz_kg_m2, ixz_kg_m2=g.ixz_kg_m2,
                         qbar_pa=g.qbar_pa, airspeed_m_s=g.airspeed_m_s, alpha_rad=g.alpha_rad,
                         theta_rad=g.theta_rad, derivatives=patched["derivs"].values)
    t = np.diag([g.airspeed_m_s, 1.0, 1.0, 1.0])
    theirs = t @ lateral_sensitivities(ac, ("beta", "p", "r", "phi")) @ np.linalg.inv(t)
    ours = lateral_sensitivities(g, LATERAL_BODY_STATES)
    for k, name in enumerate(LATERAL_DERIVATIVES):
        scale = np.max(np.abs(theirs[k]))
        assert scale > 0
        assert np.max(np.abs(ours[k] - theirs[k])) <= 1e-12 * scale, name


def test_sample_boundary_spreads_points_by_arc_length():
    """Five points on the perimeter of a 2 x 1 rectangle (drawn with axis scales 2 and 1,
    so a unit square of perimeter 4) sit at scaled arc lengths 0.4, 1.2, 2.0, 2.8, 3.6
    (worked by hand), with unit normals perpendicular to their side; 1e-12, and the same in to_dict."""
    rect = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0], [0.0, 0.0]])
    smp = sample_boundary([rect], 5, scales=(2.0, 1.0))
    expect = np.array([[0.8, 0.0], [2.0, 0.2], [2.0, 1.0], [0.4, 1.0], [0.0, 0.4]])
    assert np.allclose(smp.points, expect, atol=1e-12)
    assert smp.segment == (0, 1, 2, 2, 3)
    assert np.allclose(np.hypot(*smp.normals.T), 1.0)
    assert np.allclose(smp.normals[0], [0.0, 1.0]) and np.allclose(smp.normals[1], [-1.0, 0.0])
    doc = smp.to_dict()
    assert np.allclose(doc["points"], expect, atol=1e-12) and doc["segment"] == [0, 1, 2, 2, 3]
    with pytest.raises(UsageError, match="no segment"):
        sample_boundary([np.array([[0.0, 0.0]])], 3)


@settings(max_examples=60, deadline=None)
@given(root=st.floats(-0.01, 0.01), slope=st.floats(0.05, 50.0) | st.floats(-50.0, -0.05),
       cubic=st.floats(0.0, 1e4), kink=st.floats(-0.02, 0.02), guess_error=st.floats(-0.9, 3.0))
def test_bracketed_zero_finds_the_zero_of_a_kinked_line(root, slope, cubic, kink, guess_error):
    """The crossing solve on f(s) = max(g1, g2), two monotone functions with the same single
    zero (the largest real part of two roots, with a kink where the larger one changes): from a
    first guess off by up to 300 %, it converges within xtol of the zero (worked out:
    f(root) = 0), inside the search range, in at most 60 evaluations, and says so."""
    def g(s, k):
        x = s - root
        return slope * x + math.copysign(cubic, slope) * x ** 3 + (k * x if x * slope > 0 else 0.0)

    f = lambda s: max(g(s, 0.0), g(s, kink * slope))  # noqa: E731
    f0 = f(0.0)
    guess = -f0 / slope * (1.0 + guess_error)
    out = bracketed_zero(f, f0, guess, xtol=1e-12, ftol=0.0, max_evals=60, max_distance=0.05, min_step=1e-6)
    assert out.converged, out.note
    assert abs(out.s - root) <= 1e-12 + 1e-15
    assert out.evaluations <= 60


def test_bracketed_zero_says_why_it_did_not_converge():
    """No zero nearby, too few evaluations, a failed evaluation: not converged, with a reason."""
    out = bracketed_zero(lambda s: 1.0 + s * s, 1.0, 0.01, xtol=1e-9, ftol=0.0, max_evals=50,
                            max_distance=0.1, min_step=1e-4)
    assert not out.converged and math.isnan(out.s) and "both sides" in out.note
    out = bracketed_zero(lambda s: 1.0 - s, 1.0, 1e-3, xtol=1e-12, ftol=0.0, max_evals=2,
                            max_distance=10.0, min_step=1e-4)
    assert not out.converged and "no sign change after 2 evaluations" in out.note
    out = bracketed_zero(lambda s: 1.0 - s, 1.0, 1e-3, xtol=1e-12, ftol=0.0, max_evals=50,
                            max_distance=0.5, min_step=1e-4)
    assert not out.converged and "within 0.5" in out.note
    out = bracketed_zero(lambda s: math.nan, 1.0, 0.1, xtol=1e-9, ftol=0.0, max_evals=5,
                            max_distance=1.0, min_step=1e-4)
    assert not out.converged and "not finite" in out.note
    out = bracketed_zero(lambda s: 1.0 - (1e3 * s) ** 3, 1.0, 1e-3, xtol=1e-15, ftol=0.0, max_evals=4,
                            max_distance=1.0, min_step=1e-4)
    assert not out.converged and "bracket still" in out.note and 0.0 < out.s < 2e-3


def test_session_reads_the_reference_data_and_coefficients_in_si(patched):
    """Session's SI readings at the trim against JSBSim's own English-unit properties
    converted here with the exact foot and pound (0.3048 m, 0.45359237 kg, g0 9.80665), and
    qbar against 0.5 rho V^2 of JSBSim's atmosphere; 1e-12 relative (1e-9 for qbar)."""
    s, tp = patched["session"], patched["trim"]
    s.xdot(tp.x, tp.u)
    ft, lbf = 0.3048, 0.45359237 * 9.80665
    slug = lbf / ft
    ref = s.reference_geometry()
    assert ref.span_m == pytest.approx(s.get_property("metrics/bw-ft") * ft, rel=1e-12)
    assert ref.area_m2 == pytest.approx(s.get_property("metrics/Sw-sqft") * ft * ft, rel=1e-12)
    assert ref.chord_m == pytest.approx(s.get_property("metrics/cbarw-ft") * ft, rel=1e-12)
    rho = s.get_property("atmosphere/rho-slugs_ft3") * slug / ft**3
    vt = s.get_property("velocities/vt-fps") * ft
    assert s.dynamic_pressure_pa() == pytest.approx(0.5 * rho * vt * vt, rel=1e-9)
    assert s.mass_kg() == pytest.approx(s.get_property("inertia/mass-slugs") * slug, rel=1e-12)
    q_n_m2 = s.dynamic_pressure_pa()
    fy_n = s.get_property("forces/fby-aero-lbs") * lbf
    l_nm = s.get_property("moments/l-aero-lbsft") * lbf * ft
    n_nm = s.get_property("moments/n-aero-lbsft") * lbf * ft
    want = np.array([fy_n / (q_n_m2 * ref.area_m2), l_nm / (q_n_m2 * ref.area_m2 * ref.span_m),
                     n_nm / (q_n_m2 * ref.area_m2 * ref.span_m)])
    got = s.lateral_aero_coefficients()
    assert np.allclose(got, want, rtol=1e-12, atol=1e-15)
    assert np.allclose(s.lateral_aero_coefficients(qbar_pa=2.0 * q_n_m2), want / 2.0, rtol=1e-12, atol=1e-15)


def test_measured_trim_data_are_a_lateral_aircraft(patched):
    """The measured derivatives' trim data: airspeed sqrt(u^2+v^2+w^2) and alpha, beta, rho
    from the trim state and qbar by their definitions (1e-12 relative), the measured values
    as the aircraft's derivatives (exact)."""
    g, x = patched["derivs"].geometry, patched["trim"].x
    u, w, v = x[0], x[1], x[4]
    vt = math.sqrt(u * u + v * v + w * w)
    assert g.airspeed_m_s == pytest.approx(vt, rel=1e-12)
    assert g.alpha_rad == pytest.approx(math.atan2(w, u), rel=1e-12, abs=1e-15)
    assert g.beta_rad == pytest.approx(math.asin(v / vt), rel=1e-12, abs=1e-15)
    assert g.rho_kg_m3 == pytest.approx(2 * g.qbar_pa / vt**2, rel=1e-12)
    assert dict(g.derivatives) == patched["derivs"].values
