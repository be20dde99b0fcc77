"""The lateral characteristic equation of AEDC-TR-75 Sec. 5.4 / Appendix A (twin-jet fighter).

Sources: ``tests/data/reference/twinjet_fighter_lateral.json`` (base derivatives, aircraft
data and the four base roots printed in Sec. 5.4) and Appendix A's coefficient functions
F_3 .. F_0, written out below with numpy from the report's formulas (print errors mended
as listed in aircraft/twinjet-fighter/aircraft.toml) as an independent computation.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from jsblin.errors import UnknownNameError, UsageError
from jsblin.stability.lateral import (
    LATERAL_DERIVATIVES,
    lateral_aircraft_names,
    lateral_equation,
    lateral_matrix,
    lateral_sensitivities,
    load_lateral_aircraft,
)
from jsblin.units import G0_M_S2, KG_PER_SLUG, M_PER_FT

from _data import REFERENCE_DIR

REF = REFERENCE_DIR
SOURCE = json.loads((REF / "twinjet_fighter_lateral.json").read_text())


@pytest.fixture(scope="module")
def fighter():
    return load_lateral_aircraft("twinjet-fighter")


def test_shipped_data_match_the_reference(fighter):
    """The packaged TOML holds Sec. 5.4's numbers (converted to SI by jsblin.units)."""
    ac = SOURCE["aircraft"]
    assert fighter.mass_kg == pytest.approx(ac["m_slug"] * KG_PER_SLUG, rel=1e-12)
    assert fighter.span_m == pytest.approx(ac["b_ft"] * M_PER_FT, rel=1e-12)
    assert fighter.airspeed_m_s == pytest.approx(ac["V_ft_s"] * M_PER_FT, rel=1e-12)
    assert fighter.alpha_rad == pytest.approx(math.radians(ac["alpha_deg"]))
    assert dict(fighter.derivatives) == SOURCE["design_parameters"]
    assert "twinjet-fighter" in lateral_aircraft_names()


def test_base_roots_of_section_5_4(fighter):
    """lambda = -0.106, -0.496, -0.18 +- 1.71j (Sec. 5.4), within half a unit of the
    printed last digit; spiral the smaller real root, roll the larger."""
    eq = lateral_equation(fighter)
    got = eq.roots(eq.base_values)
    want = np.array([complex(r["re"], r["im"]) for r in SOURCE["base_roots"]])
    for w in want:
        g = got[np.argmin(np.abs(got - w))]
        assert abs(g.real - w.real) <= _half_unit(w.real) and abs(g.imag - w.imag) <= _half_unit(w.imag), (g, w)
    spiral, roll = sorted(got[np.abs(got.imag) < 1e-12].real, reverse=True)
    assert spiral == pytest.approx(-0.106, abs=5e-4) and roll == pytest.approx(-0.496, abs=5e-4)


def _half_unit(value: float) -> float:
    """Half a unit in the last digit of a number as printed (its shortest repr)."""
    return 0.5 * 10.0 ** -len(repr(abs(float(value))).split(".")[1])


def _appendix_a(fighter, x: dict) -> np.ndarray:
    """F_0 .. F_4 of Appendix A with C1 = 1/(1 - Ixz^2/(Ix Iz)), C2 = Ixz/Ix, C3 = Ixz/Iz."""
    ac = fighter
    q, s, b, m, v = ac.qbar_pa, ac.wing_area_m2, ac.span_m, ac.mass_kg, ac.airspeed_m_s
    ix, iz, ixz = ac.ixx_kg_m2, ac.izz_kg_m2, ac.ixz_kg_m2
    c1, c2, c3 = 1 / (1 - ixz**2 / (ix * iz)), ixz / ix, ixz / iz
    yv = q * s * x["CYb"] / (m * v)
    yp = q * s * b * x["CYp"] / (2 * m * v * v)
    yr = q * s * b * x["CYr"] / (2 * m * v * v)
    lb, lp, lr = (q * s * b * x["Clb"] / ix, q * s * b * b * x["Clp"] / (2 * v * ix), q * s * b * b * x["Clr"] / (2 * v * ix))
    nb, n_p, nr = (q * s * b * x["Cnb"] / iz, q * s * b * b * x["Cnp"] / (2 * v * iz), q * s * b * b * x["Cnr"] / (2 * v * iz))
    sa, ca = math.sin(ac.alpha_rad), math.cos(ac.alpha_rad)
    st, ct = math.sin(ac.theta_rad), math.cos(ac.theta_rad)
    gv = G0_M_S2 / v
    f3 = -yv - c1 * (lp + c2 * n_p + nr + c3 * lr)
    f2 = c1 * (yv * (nr + c3 * lr + lp + c2 * n_p) + (nb + c3 * lb) * (ca - yr) - (lb + c2 * nb) * (sa + yp)
               + (nr + c3 * lr) * (lp + c2 * n_p) * c1 - c1 * (n_p + c3 * lp) * (lr + c2 * nr))
    f1 = c1 * (yv * c1 * ((n_p + c3 * lp) * (lr + c2 * nr) - (nr + c3 * lr) * (lp + c2 * n_p))
               + (nb + c3 * lb) * (c1 * yr * (lp + c2 * n_p) - c1 * ca * (lp + c2 * n_p) - gv * st
                                   - c1 * yp * (lr + c2 * nr) - c1 * sa * (lr + c2 * nr))
               + (lb + c2 * nb) * (-yr * c1 * (n_p + c3 * lp) + c1 * ca * (n_p + c3 * lp) - gv * ct
                                   + c1 * yp * (nr + c3 * lr) + c1 * sa * (nr + c3 * lr)))
    f0 = c1**2 * (gv * ct * ((nr + c3 * lr) * (lb + c2 * nb) - (nb + c3 * lb) * (lr + c2 * nr))
                  - gv * st * ((lb + c2 * nb) * (n_p + c3 * lp) - (lp + c2 * n_p) * (nb + c3 * lb)))
    return np.array([f0, f1, f2, f3, 1.0])


@pytest.mark.parametrize("overrides", [{}, {"Cnb": -0.2, "Clb": 0.1}, {"Cnp": 0.3, "CYr": -0.4, "Clr": 0.0},
                                       {"Cnr": 0.2, "Clp": -0.6, "CYp": 1.0}])
def test_polynomial_equals_appendix_a(fighter, overrides):
    """det(lambda I - A) of the body-axis model equals Appendix A's F_0 .. F_3 at the base
    point and elsewhere, 1e-12 relative to the largest coefficient."""
    x = dict(fighter.derivatives)
    x.update(overrides)
    eq = lateral_equation(fighter)
    got = eq.coefficients(eq.point(overrides))
    want = _appendix_a(fighter, x)
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))


def test_sensitivities_are_the_matrix_derivatives(fighter):
    """dA/dC of each derivative equals the change of lateral_matrix per unit change
    (the matrix is affine: the difference quotient is exact up to round-off)."""
    sens = lateral_sensitivities(fighter)
    a0 = lateral_matrix(fighter)
    for k, name in enumerate(LATERAL_DERIVATIVES):
        a1 = lateral_matrix(fighter, {name: fighter.derivatives[name] + 0.5})
        assert np.allclose((a1 - a0) / 0.5, sens[k], atol=1e-12 * (1 + np.max(np.abs(sens[k]))))


def test_v_states_and_nine_state_embedding(fighter):
    """With v = V beta the matrix is diag(V, 1, 1, 1) A diag(1/V, 1, 1, 1): same roots; the
    9-state sensitivities (u, w, q, theta, v, p, r, phi, psi) hold the v, p, r block of the
    4-state ones and zeros elsewhere."""
    v = fighter.airspeed_m_s
    t = np.diag([v, 1.0, 1.0, 1.0])
    a_beta = lateral_matrix(fighter)
    a_v = lateral_matrix(fighter, states=("v", "p", "r", "phi"))
    assert np.allclose(a_v, t @ a_beta @ np.linalg.inv(t), rtol=1e-12, atol=1e-14)
    states9 = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
    s9 = lateral_sensitivities(fighter, states9)
    s4 = lateral_sensitivities(fighter, ("v", "p", "r", "phi"))
    idx = [4, 5, 6, 7]
    assert np.allclose(s9[:, idx][:, :, idx], s4)
    mask = np.ones((9, 9), dtype=bool)
    mask[np.ix_(idx, idx)] = False
    assert np.all(s9[:, mask] == 0.0)
    # a measured base matrix in v states with its derivatives: the same equation
    eq_v = lateral_equation(fighter, base_matrix=a_v, states=("v", "p", "r", "phi"))
    eq_b = lateral_equation(fighter)
    x = eq_b.point({"Cnb": 0.01, "Clr": 0.5})
    assert np.allclose(np.sort_complex(eq_v.roots(x)), np.sort_complex(eq_b.roots(x)), atol=1e-12)
    assert eq_v.crossing_modes == {"real": "spiral", "complex": "dutch_roll", "complex_low": "roll_spiral"}
    # the lower of two complex pairs is the roll-spiral oscillation, a lone pair the Dutch roll
    two_pairs = np.array([0.0 + 1.2j, 0.0 - 1.2j, 0.0 + 0.13j, 0.0 - 0.13j])
    assert eq_v.crossing_mode(two_pairs, 0) == "dutch_roll" and eq_v.crossing_mode(two_pairs, 2) == "roll_spiral"
    assert eq_v.crossing_mode(np.array([0.0, -0.5, -0.2 + 1j, -0.2 - 1j]), 0) == "spiral"
    assert eq_v.crossing_mode(np.array([1j, -1j, -0.5, -0.1]), 1) == "dutch_roll"


def test_lateral_errors(fighter):
    """Unknown aircraft, states without beta/v and unknown derivatives are one-line errors."""
    with pytest.raises(UnknownNameError, match="allowed: .*twinjet-fighter"):
        load_lateral_aircraft("f-16")
    with pytest.raises(UnknownNameError, match="'beta' or 'v'"):
        lateral_sensitivities(fighter, ("u", "p", "r"))
    with pytest.raises(UnknownNameError, match="unknown lateral derivative 'Cmq'"):
        lateral_matrix(fighter, {"Cmq": 1.0})
    with pytest.raises(UsageError, match="must be 4x4"):
        lateral_equation(fighter, base_matrix=np.eye(3))


def test_lateral_data_set_in_the_aircraft_path_is_found(tmp_path, monkeypatch):
    """A lateral data set in a ``$JSBLIN_AIRCRAFT_PATH`` folder is found the way the JSBSim
    aircraft folders are (one lookup serves both): a copy of the twin-jet fighter under
    another name lists and loads with the same derivatives."""
    import shutil

    from jsblin.aircraft import aircraft_file
    from jsblin.stability.lateral import lateral_aircraft_names, load_lateral_aircraft

    shutil.copytree(aircraft_file("twinjet-fighter").parent, tmp_path / "my-fighter")
    monkeypatch.setenv("JSBLIN_AIRCRAFT_PATH", str(tmp_path))
    assert "my-fighter" in lateral_aircraft_names()
    assert load_lateral_aircraft("my-fighter").derivatives == load_lateral_aircraft("twinjet-fighter").derivatives


def test_data_set_trim_state_defaults(fighter):
    """A data set gives V, alpha and qbar only: its body velocities are V (cos a, 0, sin a)
    and its density 2 qbar / V^2 (definitions; 1e-12 relative), wings level."""
    v, a = fighter.airspeed_m_s, fighter.alpha_rad
    assert fighter.u_m_s == pytest.approx(v * math.cos(a), rel=1e-12)
    assert fighter.w_m_s == pytest.approx(v * math.sin(a), rel=1e-12)
    assert fighter.v_m_s == 0.0 and fighter.beta_rad == 0.0 and fighter.p_rad_s == 0.0 and fighter.r_rad_s == 0.0
    assert fighter.rho_kg_m3 == pytest.approx(2 * fighter.qbar_pa / v**2, rel=1e-12)
