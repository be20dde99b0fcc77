"""Mode naming on the cases that break naive rules, with A matrices of known eigenstructure.

Each A is built as ``V diag(lambda) V^-1`` from chosen roots and eigenvectors (written
in the scaled coordinates u/V, alpha = w/V, q, theta, beta = v/V, p, r, phi, psi, with
the kinematics theta_dot = q, phi_dot ~ p, psi_dot ~ r), so the right name of every root
is known before jsblin sees the matrix. Sources for the cases: TM-78710 Table VII note a
(split phugoid; condition V's t_half 5.1 s and t2 24.9 s), Table II (the TCV model, for
sub-models and coupling), and the usual light-aircraft / coupled roll-spiral cases.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from jsblin.modes import analyze_modes

from _data import REFERENCE_DIR

REF = REFERENCE_DIR
STATES = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
V = 60.0
SCALE = np.array([V, V, 1, 1, V, 1, 1, 1, 1], dtype=float)


def lon(lam, u_v, alpha, theta):
    """Scaled longitudinal eigenvector (u/V, alpha, q = lam theta, theta)."""
    return [u_v, alpha, lam * theta, theta, 0, 0, 0, 0, 0]


def lat(lam, beta, phi, psi, r=None):
    """Scaled lateral eigenvector (beta, p = lam phi, r = lam psi, phi, psi)."""
    return [0, 0, 0, 0, beta, lam * phi, lam * psi if r is None else r, phi, psi]


def build(spec, scale=SCALE):
    """Real A with the given roots (a complex root brings its conjugate) and eigenvectors."""
    lams, cols = [], []
    for lam, y in spec:
        x = np.asarray(y, dtype=complex) * scale
        lams.append(lam)
        cols.append(x)
        if np.imag(lam) != 0:
            lams.append(np.conj(lam))
            cols.append(np.conj(x))
    Vm = np.array(cols).T
    A = Vm @ np.diag(lams) @ np.linalg.inv(Vm)
    assert np.max(np.abs(A.imag)) <= 1e-10 * max(1.0, np.max(np.abs(A.real)))
    return A.real


SP, PH, DR = -1.0 + 2.0j, -0.02 + 0.2j, -0.1 + 1.2j
SHORT_PERIOD = (SP, lon(SP, 0.05j, 1.0, 0.8))
PHUGOID = (PH, lon(PH, 1.0, 0.02, 0.9j))
DUTCH_ROLL = (DR, lat(DR, 1.0, 0.8j, 0.7))
ROLL = (-2.0, lat(-2.0, 0.02, 1.0, 0.01, r=0.1))
SPIRAL = (-0.01, lat(-0.01, 0.01, 0.1, 1.0))
HEADING = (0.0, lat(0.0, 0, 0, 1.0, r=0))
BASE = [SHORT_PERIOD, PHUGOID, DUTCH_ROLL, ROLL, SPIRAL, HEADING]


def names_and_roots(table):
    return {m.name: sorted(m.eigenvalues, key=lambda x: (x.real, x.imag)) for m in table.modes}


def test_constructed_base_case():
    """A matrix built from chosen aircraft-like eigenpairs names every root as built, each root within
    1e-9, none split or mixed, all fully confident (construction is the reference)."""
    t = analyze_modes(build(BASE), STATES, trim_speed_m_s=V)
    assert t.names() == ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading")
    roots = names_and_roots(t)
    assert roots["short_period"][1] == pytest.approx(SP, abs=1e-9)
    assert roots["spiral"][0] == pytest.approx(-0.01, abs=1e-9)
    assert all(not m.split and not m.mixed and m.confidence == pytest.approx(1.0) for m in t)


def test_split_phugoid_table_vii_condition_v():
    """TM-78710 Table VII's split phugoid (condition V c.g. 0.1: t_half 5.1 s, t2 24.9 s) is one `phugoid`
    with split = true, its roots -ln2/5.1 and +ln2/24.9 within 1e-9 and its times within rel 1e-6."""
    # Table VII's note: a "complex conjugate pair splits into two simple poles".
    a, b = -math.log(2) / 5.1, math.log(2) / 24.9
    spec = [SHORT_PERIOD, (a, lon(a, 1.0, 0.05, 0.5)), (b, lon(b, 1.0, -0.02, 1.2))] + BASE[2:]
    t = analyze_modes(build(spec), STATES, trim_speed_m_s=V)
    ph = t.get("phugoid")
    assert ph.split and len(ph.eigenvalues) == 2
    assert sorted(x.real for x in ph.eigenvalues) == pytest.approx([a, b], abs=1e-9)
    assert ph.t_half_s == pytest.approx(5.1, rel=1e-6) and ph.t_double_s == pytest.approx(24.9, rel=1e-6)
    assert ph.damping_ratio is None and ph.period_s is None  # roots of both signs: no quadratic zeta
    assert t.get("short_period").eigenvalues[0] == pytest.approx(SP, abs=1e-9)
    assert not t.get("short_period").split
    assert ph.confidence == pytest.approx(1.0)  # speed-dominated, as a phugoid should be


def test_split_short_period_light_aircraft():
    """Two fast real longitudinal roots (-3, -6) beside a slow pair are a split short period with the
    quadratic's wn = sqrt(18) and zeta = 9 / (2 wn), by hand within rel 1e-6; the pair is the phugoid."""
    # The overdamped short period of a light propeller airplane.
    ph = -0.03 + 0.3j
    spec = [(-3.0, lon(-3.0, 0.05, 1.0, 0.3)), (-6.0, lon(-6.0, 0.02, 1.0, 0.1)),
            (ph, lon(ph, 1.0, 0.02, 0.9j))] + BASE[2:]
    t = analyze_modes(build(spec), STATES, trim_speed_m_s=V)
    sp = t.get("short_period")
    assert sp.split and sorted(x.real for x in sp.eigenvalues) == pytest.approx([-6.0, -3.0])
    assert sp.natural_frequency_rad_s == pytest.approx(math.sqrt(18.0))
    assert sp.damping_ratio == pytest.approx(9.0 / (2.0 * math.sqrt(18.0)))
    assert sp.t_half_s == pytest.approx(math.log(2) / 3.0)  # the slower root halves last
    assert not t.get("phugoid").split and t.get("phugoid").eigenvalues[0] == pytest.approx(ph)


def test_all_real_longitudinal_roots():
    """Four constructed real longitudinal roots: the slower two (-0.2, -0.05) are the split phugoid and the
    faster (-6, -3) the split short period, within rel 1e-6."""
    spec = [(-3.0, lon(-3.0, 0.05, 1.0, 0.3)), (-6.0, lon(-6.0, 0.02, 1.0, 0.1)),
            (-0.05, lon(-0.05, 1.0, 0.02, 0.8)), (-0.2, lon(-0.2, 1.0, -0.05, 0.4))] + BASE[2:]
    t = analyze_modes(build(spec), STATES, trim_speed_m_s=V)
    assert sorted(x.real for x in t.get("short_period").eigenvalues) == pytest.approx([-6.0, -3.0])
    assert sorted(x.real for x in t.get("phugoid").eigenvalues) == pytest.approx([-0.2, -0.05])
    assert t.get("short_period").split and t.get("phugoid").split


def test_coupled_roll_spiral_oscillation():
    """Roll and spiral built as one p/phi pair (|phi/beta| = 50) beside a sideslip-heavy Dutch roll are
    `roll_spiral` and `dutch_roll`, roots as built and zeta 0.6 within rel 1e-6."""
    rs = -0.3 + 0.4j
    spec = BASE[:3] + [(rs, lat(rs, 0.02j, 1.0, 0.1)), HEADING]
    t = analyze_modes(build(spec), STATES, trim_speed_m_s=V)
    assert t.names() == ("short_period", "phugoid", "dutch_roll", "roll_spiral", "heading")
    assert t.get("roll_spiral").eigenvalues[0] == pytest.approx(rs)
    assert t.get("dutch_roll").eigenvalues[0] == pytest.approx(DR)
    assert t.get("roll_spiral").damping_ratio == pytest.approx(0.6)
    assert t.get("roll") is None and t.get("spiral") is None


def test_roll_spiral_with_split_dutch_roll():
    """A constructed p/phi pair and two yaw-dominated real roots (-0.8, 0.3) are `roll_spiral` and a split
    Dutch roll with t_double ln 2 / 0.3, within rel 1e-6."""
    rs = -0.3 + 0.4j
    spec = BASE[:2] + [(rs, lat(rs, 0.02j, 1.0, 0.1)), (-0.8, lat(-0.8, 1.0, 0.1, 0.5)),
                       (0.3, lat(0.3, 1.0, -0.05, 1.0)), HEADING]
    t = analyze_modes(build(spec), STATES, trim_speed_m_s=V)
    assert t.get("roll_spiral").eigenvalues[0] == pytest.approx(rs)
    dr = t.get("dutch_roll")
    assert dr.split and sorted(x.real for x in dr.eigenvalues) == pytest.approx([-0.8, 0.3])
    assert dr.t_double_s == pytest.approx(math.log(2) / 0.3)


def _coupled_tcv(eps, seed=7):
    """Table II's A plus cross-axis terms of eps (1/s) in the scaled coordinates."""
    tcv = json.loads((REF / "tcv_b737_approach.json").read_text())
    A = np.array(tcv["A"])
    s = np.array([63.09, 63.09, 1, 1, 63.09, 1, 1, 1, 1])
    rng = np.random.default_rng(seed)
    Cs = np.zeros_like(A)
    Cs[:4, 4:] = eps * rng.standard_normal((4, 5))
    Cs[4:, :4] = eps * rng.standard_normal((5, 4))
    Cs[:, 8] = 0.0  # psi still feeds nothing: the heading root stays at zero
    return A + (s[:, None] * Cs) / s[None, :], tcv["states"]


def test_weak_longitudinal_lateral_coupling_keeps_names():
    """TM-78710 Table II's A with cross-axis terms of 0.02/s keeps every name, at least 90 % of each mode's
    energy in its axis, and the Dutch roll within 0.05 of Table IV's root."""
    # 0.02/s between scaled states is small beside Table II's own derivatives (0.07/s for p_dot from
    # beta), as at a banked or asymmetric trim.
    A, states = _coupled_tcv(0.02)
    t = analyze_modes(A, states, trim_speed_m_s=63.09)
    assert t.names() == ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading")
    lon_names = {"short_period", "phugoid"}
    for m in t:
        own = m.longitudinal_fraction if m.name in lon_names else 1 - m.longitudinal_fraction
        assert own > 0.9 and not m.mixed, (m.name, own)
    assert any(0.001 < m.longitudinal_fraction < 0.999 for m in t)  # the coupling is visible
    assert t.get("dutch_roll").eigenvalues[0] == pytest.approx(-0.07636 + 1.138j, abs=0.05)


@settings(max_examples=30, deadline=None)
@given(eps=st.floats(0.0, 0.3), seed=st.integers(0, 1000))
def test_any_coupling_flags_exactly_the_mixed_modes(eps, seed):
    """Under random cross-axis coupling of TM-78710 Table II's A every root (to 8 decimals) lands in one
    mode, a mode is mixed exactly when under 80 % of its energy is in its axis, and confidence <= min(1,
    share / 0.8) + 1e-12."""
    A, states = _coupled_tcv(eps, seed)
    t = analyze_modes(A, states, trim_speed_m_s=63.09)
    assert sum(len(m.eigenvalues) for m in t) == 9
    assert sorted(np.round(np.concatenate([m.eigenvalues for m in t]), 8), key=lambda x: (x.real, x.imag)) == \
        sorted(np.round(np.linalg.eigvals(A), 8), key=lambda x: (x.real, x.imag))
    lon_names = {"short_period", "phugoid"}
    for m in t:
        if m.name == "other":
            continue
        own = m.longitudinal_fraction if m.name in lon_names else 1 - m.longitudinal_fraction
        assert m.mixed == (own < 0.8)
        assert 0.0 <= m.confidence <= min(1.0, own / 0.8) + 1e-12


def _mixed_vector(lam, lon_part, lat_part, lon_share):
    """A scaled eigenvector whose longitudinal energy share is exactly lon_share."""
    a = np.array(lon_part[:4], dtype=complex)
    b = np.array(lat_part[4:], dtype=complex)
    a *= math.sqrt(lon_share) / np.linalg.norm(a)
    b *= math.sqrt(1 - lon_share) / np.linalg.norm(b)
    return np.concatenate([a, b])


def test_mixed_mode_is_named_flagged_and_less_confident():
    """A constructed Dutch roll with half its energy longitudinal is named, mixed, and has confidence
    min(1, 0.5 / 0.8) = 0.625 (jsblin.modes' definition), within 1e-9."""
    y = _mixed_vector(DR, lon(DR, 0.3, 1.0, 0.5j), lat(DR, 1.0, 0.8j, 0.7), 0.5)
    spec = BASE[:2] + [(DR, y)] + BASE[3:]
    t = analyze_modes(build(spec), STATES, trim_speed_m_s=V)
    dr = t.get("dutch_roll")
    assert dr.eigenvalues[0] == pytest.approx(DR)
    assert dr.mixed and dr.longitudinal_fraction == pytest.approx(0.5, abs=1e-9)
    assert dr.confidence == pytest.approx(0.5 / 0.8, abs=1e-9)
    assert not t.get("short_period").mixed and t.get("short_period").confidence == pytest.approx(1.0)


def test_mode_with_more_lateral_than_longitudinal_energy_still_counts_as_longitudinal():
    """A constructed phugoid with 40 % longitudinal energy (within 1e-9) stays `phugoid`, mixed with
    confidence 0.5: the longitudinal group holds 4 roots, where a plain 0.5 threshold would leave no
    phugoid."""
    y = _mixed_vector(PH, lon(PH, 1.0, 0.02, 0.9j), lat(PH, 0.1, 1.0, 2.0), 0.4)
    spec = [SHORT_PERIOD, (PH, y)] + BASE[2:]
    t = analyze_modes(build(spec), STATES, trim_speed_m_s=V)
    ph = t.get("phugoid")
    assert ph is not None and ph.eigenvalues[0] == pytest.approx(PH)
    assert ph.mixed and ph.longitudinal_fraction == pytest.approx(0.4, abs=1e-9)
    assert ph.confidence == pytest.approx(0.4 / 0.8, abs=1e-9)
    assert t.names() == ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading")


@pytest.fixture(scope="module")
def tcv_table():
    tcv = json.loads((REF / "tcv_b737_approach.json").read_text())
    return tcv, analyze_modes(tcv["A"], tcv["states"], trim_speed_m_s=63.09)


def test_eight_states_without_psi(tcv_table):
    """TM-78710 Table II without psi names the same five modes with the 9-state roots within 1e-12, and no
    heading."""
    tcv, full = tcv_table
    A = np.array(tcv["A"])[:8, :8]
    t = analyze_modes(A, ["u", "w", "q", "theta", "v", "p", "r", "phi"], trim_speed_m_s=63.09)
    assert t.names() == ("short_period", "phugoid", "dutch_roll", "roll", "spiral")
    for m in t:
        assert m.eigenvalues[0] == pytest.approx(full.get(m.name).eigenvalues[0], abs=1e-12)


def test_lateral_and_longitudinal_submodels(tcv_table):
    """TM-78710 Table II's 4-state blocks, in either state order, name their modes on their own with the
    9-state model's roots within 1e-12."""
    tcv, full = tcv_table
    A = np.array(tcv["A"])
    lat_t = analyze_modes(A[4:8, 4:8], ["VB", "PB", "RB", "PHI"], trim_speed_m_s=63.09)
    assert lat_t.names() == ("dutch_roll", "roll", "spiral")
    lon_t = analyze_modes(A[:4, :4], ["u", "w", "q", "theta"], trim_speed_m_s=63.09)
    assert lon_t.names() == ("short_period", "phugoid")
    for t in (lat_t, lon_t):
        for m in t:
            assert m.eigenvalues[0] == pytest.approx(full.get(m.name).eigenvalues[0], abs=1e-12)
            assert m.confidence == pytest.approx(1.0)
    # in reversed order the lateral block names the same roots
    rev = A[4:8, 4:8][::-1, ::-1]
    rev_t = analyze_modes(rev, ["phi", "r", "p", "v"], trim_speed_m_s=63.09)
    assert rev_t.names() == lat_t.names()


def test_wind_axis_longitudinal_states():
    """A matrix built in (vt, alpha, q, theta) from chosen eigenpairs gives the built short-period and
    phugoid roots within rel 1e-6."""
    scale = np.array([V, 1, 1, 1, 1, 1, 1, 1, 1], dtype=float)  # vt in m/s, alpha in rad
    spec = [SHORT_PERIOD, PHUGOID]
    lams, cols = [], []
    for lam, y in spec:
        x = np.asarray(y[:4], dtype=complex) * scale[:4]
        lams += [lam, np.conj(lam)]
        cols += [x, np.conj(x)]
    Vm = np.array(cols).T
    A = (Vm @ np.diag(lams) @ np.linalg.inv(Vm)).real
    t = analyze_modes(A, ["vt", "alpha", "q", "theta"], trim_speed_m_s=V)
    assert t.get("short_period").eigenvalues[0] == pytest.approx(SP)
    assert t.get("phugoid").eigenvalues[0] == pytest.approx(PH)


# --------------------------------------------------------------------------- properties


@settings(max_examples=40, deadline=None)
@given(perm=st.permutations(range(9)))
def test_names_do_not_depend_on_state_order(tcv_table, perm):
    """Permuting TM-78710 Table II's states changes no name, and roots and participations stay within 1e-9."""
    tcv, full = tcv_table
    p = list(perm)
    A = np.array(tcv["A"])[np.ix_(p, p)]
    t = analyze_modes(A, [tcv["states"][i] for i in p], trim_speed_m_s=63.09)
    assert t.names() == full.names()
    for m in t:
        ref = full.get(m.name)
        assert m.eigenvalues[0] == pytest.approx(ref.eigenvalues[0], abs=1e-9)
        assert m.participation == pytest.approx(ref.participation, abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(factors=st.lists(st.floats(min_value=1e-3, max_value=1e3), min_size=9, max_size=9))
def test_names_do_not_depend_on_units(tcv_table, factors):
    """TM-78710 Table II in other units (x' = k x, A' = K A K^-1, scales in those units) changes no name,
    and participations stay within 1e-6."""
    tcv, full = tcv_table
    k = np.array(factors)
    A = np.array(tcv["A"])
    A2 = (k[:, None] * A) / k[None, :]
    base = np.array([63.09, 63.09, 1, 1, 63.09, 1, 1, 1, 1])
    scales = dict(zip(tcv["states"], base * k))
    t = analyze_modes(A2, tcv["states"], state_scales=scales)
    assert t.names() == full.names()
    for m in t:
        assert m.participation == pytest.approx(full.get(m.name).participation, abs=1e-6)


# Phases away from 0 and pi: with all-real eigenvector shapes the pairs' imaginary
# parts would be parallel and V singular.
_phase = st.floats(min_value=0.3, max_value=2.8)


@settings(max_examples=60, deadline=None)
@given(
    sp_wn=st.floats(1.0, 6.0), sp_zeta=st.floats(0.2, 0.9),
    ph_wn=st.floats(0.04, 0.3), ph_zeta=st.floats(-0.1, 0.3),
    dr_wn=st.floats(0.6, 3.0), dr_zeta=st.floats(-0.05, 0.4),
    roll=st.floats(-6.0, -0.8), spiral=st.floats(-0.05, 0.05).filter(lambda x: abs(x) > 1e-4),
    phases=st.lists(_phase, min_size=6, max_size=6),
    gains=st.lists(st.complex_numbers(min_magnitude=0.2, max_magnitude=5.0), min_size=3, max_size=3),
    real_gains=st.lists(st.floats(0.2, 5.0) | st.floats(-5.0, -0.2), min_size=2, max_size=2),
)
def test_random_aircraft_like_modes_are_named_by_construction(sp_wn, sp_zeta, ph_wn, ph_zeta, dr_wn, dr_zeta,
                                                              roll, spiral, phases, gains, real_gains):
    """Random roots in the usual bands with random eigenvector phases and gains are named as built, roots
    within rel 1e-6 (1e-5 for phugoid and spiral): a complex gain on an eigenvector leaves A unchanged."""
    def pair(wn, zeta):
        return complex(-zeta * wn, wn * math.sqrt(1 - zeta * zeta))

    sp, ph, dr = pair(sp_wn, sp_zeta), pair(ph_wn, ph_zeta), pair(dr_wn, dr_zeta)
    e = [complex(math.cos(x), math.sin(x)) for x in phases]
    spec = [
        (sp, np.array(lon(sp, 0.05 * e[0], 1.0, 0.8 * e[1])) * gains[0]),
        (ph, np.array(lon(ph, 1.0, 0.03 * e[2], 0.9 * e[3])) * gains[1]),
        (dr, np.array(lat(dr, 1.0, 0.8 * e[4], 0.7 * e[5])) * gains[2]),
        (roll, np.array(lat(roll, 0.02, 1.0, 0.01, r=0.1 * roll)) * real_gains[0]),
        (spiral, np.array(lat(spiral, 0.01, 0.1, 1.0)) * real_gains[1]),
        HEADING,
    ]
    cols = []
    for lam, y in spec:
        x = np.asarray(y, dtype=complex) * SCALE
        cols += [x, np.conj(x)] if np.imag(lam) else [x]
    assume(np.linalg.cond(np.array(cols).T) < 1e7)
    t = analyze_modes(build(spec), STATES, trim_speed_m_s=V)
    roots = names_and_roots(t)
    assert set(roots) == {"short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading"}
    assert roots["short_period"][1] == pytest.approx(sp, rel=1e-6)
    assert roots["phugoid"][1] == pytest.approx(ph, rel=1e-5, abs=1e-8)
    assert roots["dutch_roll"][1] == pytest.approx(dr, rel=1e-6)
    assert roots["roll"][0].real == pytest.approx(roll, rel=1e-6)
    assert roots["spiral"][0].real == pytest.approx(spiral, rel=1e-5, abs=1e-8)
