"""Mode figures and names against TM-78710 Table IV, and the figure identities as properties."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from jsblin.errors import UnknownNameError, UsageError
from jsblin.linear import LinearModel
from jsblin.modes import analyze_modes, format_mode_table, mode_figures, mode_table_csv, modes

from _data import REFERENCE_DIR

REF = REFERENCE_DIR


@pytest.fixture(scope="module")
def tcv():
    return json.loads((REF / "tcv_b737_approach.json").read_text())


@pytest.fixture(scope="module")
def table(tcv):
    return analyze_modes(tcv["A"], tcv["states"], trim_speed_m_s=tcv["flight_condition"]["airspeed_m_s"])


def _unit(printed: float, digits: int) -> float:
    """One unit in the last of ``digits`` significant digits of a printed value."""
    return 10.0 ** (math.floor(math.log10(abs(printed))) - digits + 1)


def _rounding_bound(A: np.ndarray, lam: complex) -> float:
    """First-order effect on ``lam`` of Table II's rounding (+-0.5e-5 on each printed entry)."""
    w, vl, vr = scipy.linalg.eig(A, left=True, right=True)
    k = int(np.argmin(np.abs(w - lam)))
    left, right = vl[:, k].conj(), vr[:, k]
    sens = np.abs(np.outer(left, right) / (left @ right))
    return float(np.sum(sens * 0.5e-5 * (A != 0)))


# Table IV, TM-78710 (TCV B-737, 457 m, 63.09 m/s, flaps 40, gear down):
# name -> (re, im, damping ratio, natural frequency, t_half, time constant)
TABLE_IV = {
    "short_period": (-0.6145, 1.110, 0.4845, 1.268, 1.128, None),
    "dutch_roll": (-0.07636, 1.138, 0.06694, 1.141, 9.077, None),
    "phugoid": (-0.01635, 0.1778, 0.09161, 0.1785, 42.38, None),
    "roll": (-2.016, 0.0, None, None, 0.3438, 0.4960),
    "spiral": (-0.005940, 0.0, None, None, 116.7, 168.4),
}


def test_table_iv_roots_and_names(tcv, table):
    """TM-78710 Table II's A gives Table IV's roots, each with its name, within one unit in the 4th
    significant digit or the effect of Table II's 5-decimal printing where larger."""
    # The printing bound is larger for the spiral root only: -0.005937 from the printed A against
    # -0.005940 printed; rounding A moves it by up to 3.5e-5.
    A = np.array(tcv["A"])
    assert table.names() == ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading")
    for name, (re, im, *_rest) in TABLE_IV.items():
        m = table.get(name)
        lam = m.eigenvalues[0]
        assert m.eigenvalues[0].imag >= 0
        bound = _rounding_bound(A, lam)
        assert abs(lam.real - re) <= max(_unit(re, 4), bound), (name, lam)
        if im:
            assert abs(lam.imag - im) <= max(_unit(im, 4), bound), (name, lam)
            assert m.eigenvalues[1] == lam.conjugate()
        else:
            assert lam.imag == 0.0 and len(m.eigenvalues) == 1
        assert not m.split and not m.mixed and m.confidence == pytest.approx(1.0)
    heading = table.get("heading")
    assert heading.eigenvalues == (0j,)
    assert heading.t_half_s is None and heading.time_constant_s is None
    # The heading root's eigenvector is psi alone (Table V, third column).
    assert heading.participation["PSI"] == pytest.approx(1.0, abs=1e-12)


def test_table_iv_figures_to_three_digits(table):
    """Damping ratio, natural frequency, t_half and time constant to 3 significant digits.

    Source: TM-78710 Table IV. Tolerance: one unit in the 3rd significant digit.
    """
    for name, (_re, _im, zeta, wn, t_half, tau) in TABLE_IV.items():
        m = table.get(name)
        for ours, printed in ((m.damping_ratio, zeta), (m.natural_frequency_rad_s, wn),
                              (m.t_half_s, t_half), (m.time_constant_s, tau)):
            if printed is None:
                assert ours is None, name
            else:
                assert abs(ours - printed) <= _unit(printed, 3), (name, ours, printed)
        assert m.t_double_s is None  # every Table IV root is convergent or zero


def test_table_iv_periods_and_the_phugoid_print_error(table):
    """Short-period and Dutch-roll periods match TM-78710 Table IV to one unit in the 3rd digit; the
    phugoid period is 2 pi / 0.1778 = 35.34 s (rel 5e-4), not the printed 31.35 s."""
    # Table IV prints the phugoid period as .3135E+02 s, but its own root has Im = 0.1778 rad/s: a print
    # error in the source (also noted in tcv_b737_approach.json).
    assert abs(table.get("short_period").period_s - 5.663) <= _unit(5.663, 3)
    assert abs(table.get("dutch_roll").period_s - 5.520) <= _unit(5.520, 3)
    phugoid = table.get("phugoid").period_s
    assert phugoid == pytest.approx(2 * math.pi / 0.1778, rel=5e-4)  # 35.34 s
    assert abs(phugoid - 31.35) > 3.0


def test_table_iv_without_speed_estimates_it_from_kinematics(tcv):
    """Without a trim speed V comes from TM-78710 Table II's A[w,q] = 63.01435 m/s (rel 1e-6) and the names
    are Table IV's."""
    t = analyze_modes(tcv["A"], tcv["states"])
    assert t.trim_speed_source == "estimated from A[w,q]"
    assert t.trim_speed_m_s == pytest.approx(63.01435)
    assert t.names() == ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading")


def test_modes_of_linear_model_uses_x0_speed(tcv):
    """modes(LinearModel) scales by |V| of TM-78710 Table I's trim state, hypot(63.04486, 2.8632) m/s
    within rel 1e-6, with Table IV's names in either scaling."""
    states = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
    x0 = np.array([tcv["trim_states"][s] for s in tcv["states"]])
    model = LinearModel(aircraft="tcv", states=states, state_units=tuple(tcv["state_units"]), inputs=(),
                        input_units=(), x0=x0, u0=np.zeros(0), xdot0=np.zeros(9), A=np.array(tcv["A"]),
                        B=np.zeros((9, 0)), A_error=np.zeros((9, 9)), B_error=np.zeros((9, 0)),
                        steps={s: 0.01 for s in states})
    t = modes(model)
    assert t.trim_speed_source == "x0"
    assert t.trim_speed_m_s == pytest.approx(math.hypot(63.04486, 2.8632))
    assert t.names() == ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading")
    by_steps = modes(model, scaling="steps")
    assert by_steps.names() == t.names()
    with pytest.raises(UsageError):
        modes(model, scaling="bogus")


def test_records_follow_design_schema(table):
    """ModeTable.to_dict()['modes'] holds DESIGN.md's mode keys, [re, im] pairs, participation summing to 1
    within 1e-5, null where n/a, and Table IV's roll time constant 0.4960 s within 1e-3."""
    recs = json.loads(json.dumps(table.to_dict()["modes"]))
    keys = {"name", "eigenvalues", "damping_ratio", "natural_frequency_rad_s", "damped_frequency_rad_s",
            "period_s", "t_half_s", "t_double_s", "time_constant_s", "cycles_to_half", "split", "confidence",
            "mixed", "participation", "longitudinal_fraction", "eigenvectors"}
    for rec in recs:
        assert keys <= set(rec)
        assert all(len(pair) == 2 for pair in rec["eigenvalues"])
        assert sum(rec["participation"].values()) == pytest.approx(1.0, abs=1e-5)
    roll = next(r for r in recs if r["name"] == "roll")
    assert roll["damping_ratio"] is None and roll["period_s"] is None
    assert roll["time_constant_s"] == pytest.approx(0.4960, abs=1e-3)
    sp = next(r for r in recs if r["name"] == "short_period")
    assert sp["eigenvalues"][0][1] == -sp["eigenvalues"][1][1] > 0
    assert sp["time_constant_s"] is None
    # every root of A is in exactly one mode
    assert sum(len(r["eigenvalues"]) for r in recs) == 9


def test_text_and_csv_tables(table):
    """The text table has a line per mode and the CSV parses back to the names and, exactly, the
    short-period damping ratio of TM-78710 Table II's modes."""
    import csv
    import io

    text = format_mode_table(table)
    for name in table.names():
        assert any(line.startswith(name) for line in text.splitlines())
    rows = list(csv.DictReader(io.StringIO(mode_table_csv(table))))
    assert [r["name"] for r in rows] == list(table.names())
    sp = rows[0]
    assert float(sp["damping_ratio"]) == table.get("short_period").damping_ratio
    assert rows[3]["period_s"] == "" and rows[3]["eigenvalue_2_re"] == ""


def test_bad_inputs_are_usage_errors(tcv):
    """Non-square A, a wrong state count, unknown or duplicate states, non-finite entries and a missing or
    negative trim speed are UsageErrors with the given words (errors.py's rule)."""
    A = np.array(tcv["A"])
    with pytest.raises(UsageError, match="square"):
        analyze_modes(A[:, :8], tcv["states"])
    with pytest.raises(UsageError, match="9x9 but 8"):
        analyze_modes(A, tcv["states"][:8])
    with pytest.raises(UnknownNameError, match="'alt'"):
        analyze_modes(A, tcv["states"][:8] + ["alt"])
    with pytest.raises(UsageError, match="same motion"):
        analyze_modes(A, ["u", "vt"] + tcv["states"][2:])
    bad = A.copy()
    bad[0, 0] = np.nan
    with pytest.raises(UsageError, match="non-finite"):
        analyze_modes(bad, tcv["states"])
    lat = A[4:8, 4:8]
    with pytest.raises(UsageError, match="trim speed"):
        analyze_modes(np.diag([-1.0, -2.0]), ["v", "p"])
    with pytest.raises(UsageError, match="positive"):
        analyze_modes(lat, ["v", "p", "r", "phi"], trim_speed_m_s=-5.0)
    with pytest.raises(UsageError, match="1 or 2"):
        mode_figures([])


# --------------------------------------------------------------------------- properties

_finite = st.floats(min_value=-20.0, max_value=20.0, allow_nan=False).filter(lambda x: abs(x) > 1e-3)
_freq = st.floats(min_value=1e-3, max_value=30.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(sigma=_finite, wd=_freq)
def test_pair_figures_are_consistent(sigma, wd):
    """For any pair sigma +- j wd the figures satisfy independent identities of a damped oscillation
    (zeta^2 + (wd/wn)^2 = 1, period wd = 2 pi, exp(sigma t_half) = 1/2, ...) within rel 1e-6."""
    f = mode_figures([complex(sigma, wd), complex(sigma, -wd)])
    assert f == mode_figures([complex(sigma, -wd)])  # either member gives the same figures
    assert f.damping_ratio ** 2 + (f.damped_frequency_rad_s / f.natural_frequency_rad_s) ** 2 == pytest.approx(1.0)
    assert f.period_s * f.damped_frequency_rad_s == pytest.approx(2 * math.pi)
    assert math.copysign(1.0, f.damping_ratio) == -math.copysign(1.0, sigma)
    if sigma < 0:
        assert f.t_double_s is None
        # the envelope exp(sigma t) halves in t_half
        assert math.exp(sigma * f.t_half_s) == pytest.approx(0.5)
        assert f.cycles_to_half * f.period_s == pytest.approx(f.t_half_s)
    else:
        assert f.t_half_s is None and f.cycles_to_half is None
        assert math.exp(sigma * f.t_double_s) == pytest.approx(2.0)
    assert f.time_constant_s is None


@settings(max_examples=200, deadline=None)
@given(lam=_finite)
def test_real_root_figures_are_consistent(lam):
    """For any real root exp(lam t_half) = 1/2 or exp(lam t_double) = 2 and tau lam = -1, within rel 1e-6
    (the definitions, independently)."""
    f = mode_figures([lam])
    assert f.damping_ratio is None and f.period_s is None and f.natural_frequency_rad_s is None
    assert f.time_constant_s * lam == pytest.approx(-1.0)
    if lam < 0:
        assert math.exp(lam * f.t_half_s) == pytest.approx(0.5) and f.t_double_s is None
    else:
        assert math.exp(lam * f.t_double_s) == pytest.approx(2.0) and f.t_half_s is None


@settings(max_examples=200, deadline=None)
@given(a=_finite, b=_finite)
def test_split_figures_match_the_quadratic(a, b):
    """For two real roots of one sign s^2 + 2 zeta wn s + wn^2 has them as roots (np.roots, rel 1e-6, abs
    1e-9), and t_half, t_double are the slowest and fastest ln 2 / |root| (rel 1e-6)."""
    f = mode_figures([a, b])
    if a * b > 0:
        wn, zeta = f.natural_frequency_rad_s, f.damping_ratio
        assert abs(zeta) >= 1.0 - 1e-12
        roots = np.sort(np.roots([1.0, 2 * zeta * wn, wn * wn]).real)
        assert roots == pytest.approx(np.sort([a, b]), rel=1e-6, abs=1e-9)
    else:
        assert f.damping_ratio is None and f.natural_frequency_rad_s is None
    convergent = [x for x in (a, b) if x < 0]
    divergent = [x for x in (a, b) if x > 0]
    assert (f.t_half_s is None) == (not convergent)
    assert (f.t_double_s is None) == (not divergent)
    if convergent:
        # the slowest convergent root is the last to halve
        assert f.t_half_s == pytest.approx(max(math.log(2) / -x for x in convergent))
    if divergent:
        assert f.t_double_s == pytest.approx(min(math.log(2) / x for x in divergent))
