"""MIL-F-8785C levels for a Class III airplane, and the flight-phase category of a condition.

Limits from MIL-F-8785C (5 Nov 1980): 3.2.1.2 (phugoid), 3.2.2.1.2 Table IV (short
period), 3.3.1.1 Table VI (Dutch roll), 3.3.1.2 Table VIII (roll), 3.3.1.3 Table IX
(spiral), 3.3.1.4 (roll-spiral). Each expected level below is read off those tables by
hand for the chosen value; the models are small A matrices with known roots.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from jsblin.errors import UsageError
from jsblin.modes import analyze_modes
from jsblin.qualities import flight_phase_category, flying_qualities, format_qualities

from _data import REFERENCE_DIR

REF = REFERENCE_DIR


def _pair_matrix(zeta, wn):
    """Companion form with roots -zeta wn +- j wn sqrt(1 - zeta^2)."""
    return np.array([[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]])


def _level(table, category, mode):
    return flying_qualities(table, category).levels[mode]


@pytest.mark.parametrize("zeta, category, level", [
    (0.50, "C", 1), (0.34, "C", 2), (0.30, "B", 1), (0.29, "B", 2), (0.24, "A", 3), (0.19, "B", 3),
    (0.14, "B", None), (1.20, "A", 1), (1.50, "A", 2), (1.50, "B", 1),
])
def test_short_period_damping_table_iv(zeta, category, level):
    """MIL-F-8785C 3.2.2.1.2 Table IV short-period damping limits give the exact level per category (A and
    C 0.35-1.30 / 0.25-2.00 / 0.15; B 0.30-2.00 / 0.20-2.00 / 0.15), zeta built within rel 1e-6."""
    if zeta < 1:
        A, states = _pair_matrix(zeta, 2.0), ["w", "q"]
    else:  # an overdamped (split) short period: real roots with this quadratic zeta
        wn = 3.0
        r1, r2 = -zeta * wn + wn * math.sqrt(zeta ** 2 - 1), -zeta * wn - wn * math.sqrt(zeta ** 2 - 1)
        A, states = np.diag([r1, r2]), ["w", "q"]
    t = analyze_modes(A, states, trim_speed_m_s=100.0)
    assert t.get("short_period").damping_ratio == pytest.approx(zeta)
    assert _level(t, category, "short_period") == level


@pytest.mark.parametrize("zeta, level", [(0.09161, 1), (0.04, 1), (0.03, 2), (0.0, 2), (-0.01, 3), (-0.05, None)])
def test_phugoid_3_2_1_2(zeta, level):
    """MIL-F-8785C 3.2.1.2: zeta >= 0.04 Level 1, >= 0 Level 2, T2 >= 55 s Level 3, exact levels (wn 0.18:
    zeta -0.01 gives T2 = 385 s, -0.05 gives 77 s; wn 1.0 gives 13.9 s)."""
    wn = 0.18 if zeta > -0.05 else 1.0
    t = analyze_modes(_pair_matrix(zeta, wn), ["u", "theta"], trim_speed_m_s=100.0)
    assert t.get("phugoid") is not None
    assert _level(t, "B", "phugoid") == level


@pytest.mark.parametrize("zeta, wn, category, level", [
    (0.06694, 1.141, "C", 2),  # Table IV's Dutch roll at approach: zeta < 0.08, zeta*wn = 0.076 < 0.10
    (0.09, 1.2, "C", 1),       # zeta >= 0.08 and zeta*wn = 0.108 >= 0.10 (Category C, Class III)
    (0.09, 1.2, "B", 2),       # but zeta*wn < 0.15 for Category B
    (0.20, 2.0, "A", 1),
    (0.15, 2.0, "A", 2),       # zeta < 0.19
    (0.01, 2.0, "B", 3),       # zeta < 0.02
    (-0.01, 2.0, "B", None),
    (0.30, 0.3, "B", 3),       # wn < 0.4 rad/s: below every level's frequency minimum
    (0.75, 0.45, "A", 1),      # zeta*wn = 0.34 < 0.35, but zeta >= 0.7 suffices for Class III
])
def test_dutch_roll_table_vi(zeta, wn, category, level):
    """MIL-F-8785C 3.3.1.1 Table VI, Class III rows (zeta, zeta wn, wn per level and category) give the
    exact level; below wn 0.4 the frequency check is excepted."""
    t = analyze_modes(_pair_matrix(zeta, wn), ["v", "r"], trim_speed_m_s=100.0)
    assert t.get("dutch_roll") is not None
    if wn < 0.4:
        report = flying_qualities(t, category)
        freq = next(c for c in report.checks if c.criterion == "natural frequency")
        assert freq.level is None and "excepted" in freq.note
        assert report.levels["dutch_roll"] is None
    else:
        assert _level(t, category, "dutch_roll") == level


def test_dutch_roll_phi_beta_raises_the_zeta_omega_minimum():
    """With wn^2 |phi/beta| = 3^2 * 5 = 45 > 20 the Level 1 minimum zeta*wn (Category B)
    rises from 0.15 by 0.014 * 25 to 0.50 and Level 2's from 0.05 by 0.009 * 25 to 0.275:
    zeta 0.15, wn 3 (zeta*wn 0.45) is Level 2 though Table VI alone would say Level 1.
    """
    dr = complex(-0.15 * 3.0, 3.0 * math.sqrt(1 - 0.15 ** 2))
    V = 100.0
    scale = np.array([V, 1, 1, 1])
    y = [np.array([1.0, 5j * dr, 0.3 * dr, 5j]), None, np.array([0.02, -2.0, -0.2, 1.0]),
         np.array([0.01, -0.0003, 0.03, 0.1])]
    lams = [dr, np.conj(dr), -2.0, -0.003]
    y[1] = np.conj(y[0])
    Vm = np.array([v * scale for v in y]).T
    A = (Vm @ np.diag(lams) @ np.linalg.inv(Vm)).real
    t = analyze_modes(A, ["v", "p", "r", "phi"], trim_speed_m_s=V)
    report = flying_qualities(t, "B")
    zw = next(c for c in report.checks if c.mode == "dutch_roll" and c.criterion == "damping x frequency")
    assert zw.value == pytest.approx(0.45)
    assert zw.level == 2 and "45" in zw.note
    assert "0.5 rad/s" in zw.limits and "0.275" in zw.limits
    assert report.levels["dutch_roll"] == 2
    assert report.levels["roll"] == 1 and report.levels["spiral"] == 1


@pytest.mark.parametrize("tau, level", [(0.496, 1), (1.4, 1), (2.0, 2), (3.0, 2), (9.0, 3), (12.0, None)])
def test_roll_time_constant_table_viii(tau, level):
    """MIL-F-8785C 3.3.1.2 Table VIII, Class III: tau_R <= 1.4, 3.0, 10 s give Levels 1, 2, 3 exactly (tau
    built within rel 1e-6)."""
    t = analyze_modes(np.array([[-1.0 / tau]]), ["p"])
    assert t.get("roll").time_constant_s == pytest.approx(tau)
    assert _level(t, "C", "roll") == level


@pytest.mark.parametrize("t2, level", [(None, 1), (25.0, 1), (20.0, 1), (10.0, 2), (5.0, 3), (3.0, None)])
def test_spiral_time_to_double_table_ix(t2, level):
    """MIL-F-8785C 3.3.1.3 Table IX: T2 >= 20, 8, 4 s give Levels 1, 2, 3 and a convergent spiral Level 1,
    exactly."""
    lam = -0.006 if t2 is None else math.log(2) / t2
    t = analyze_modes(np.array([[lam]]), ["r"])
    assert t.get("spiral") is not None
    assert _level(t, "B", "spiral") == level


@pytest.mark.parametrize("zeta, wn, category, level", [
    (0.6, 1.0, "B", 1), (0.6, 0.6, "C", 2), (0.4, 0.5, "B", 3), (0.2, 0.5, "B", None), (0.9, 1.0, "A", None),
])
def test_roll_spiral_3_3_1_4(zeta, wn, category, level):
    """MIL-F-8785C 3.3.1.4: zeta wn >= 0.5, 0.3, 0.15 rad/s give Levels 1, 2, 3 in Categories B and C and
    none in A, exactly."""
    t = analyze_modes(_pair_matrix(zeta, wn), ["p", "phi"])
    assert t.get("roll_spiral") is not None
    assert _level(t, category, "roll_spiral") == level


def test_table_iv_model_at_approach():
    """TM-78710 Table II's approach model (Category C) grades exactly as MIL-F-8785C says by hand: short
    period, phugoid, roll and spiral Level 1, Dutch roll Level 2 (zeta 0.067 < 0.08)."""
    tcv = json.loads((REF / "tcv_b737_approach.json").read_text())
    t = analyze_modes(tcv["A"], tcv["states"], trim_speed_m_s=63.09)
    phase = flight_phase_category(tcv["flight_condition"])
    assert phase.category == "C"
    report = flying_qualities(t, phase.category)
    assert report.levels == {"short_period": 1, "phugoid": 1, "dutch_roll": 2, "roll": 1, "spiral": 1}
    assert all(c.paragraph.startswith("MIL-F-8785C 3.") for c in report.checks)
    text = format_qualities(report)
    assert text.startswith("MIL-F-8785C, Class III, Category C")


def test_flight_phase_of_table_vi_conditions():
    """TM-78710 Table VI's condition I (approach, flaps 40, gear down) is MIL-F-8785C Category C and II-IX
    Category B, exactly; phase abbreviations map as the specification's 1.5."""
    with open(REF / "b737_conditions_table_vi.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    cats = {r["condition"]: flight_phase_category(
        {"description": r["description"], "flap_deg": float(r["flap_deg"]), "gear": r["gear"]}).category
        for r in rows}
    assert cats == {"I": "C", **{c: "B" for c in ("II", "III", "IV", "V", "VI", "VII", "VIII", "IX")}}
    assert flight_phase_category(description="Approach").category == "C"
    assert flight_phase_category(description="air-to-air combat").category == "A"
    assert flight_phase_category(phase="PA").category == "C"
    assert flight_phase_category(phase="tf").category == "A"
    assert flight_phase_category(phase="CR").category == "B"
    assert flight_phase_category().category == "B"
    with pytest.raises(UsageError, match="abbreviation"):
        flight_phase_category(phase="XX")


def test_bad_arguments():
    """A flight-phase category other than MIL-F-8785C's A, B, C or a class other than III is a UsageError
    naming them."""
    t = analyze_modes(np.array([[-2.0]]), ["p"])
    with pytest.raises(UsageError, match="A, B or C"):
        flying_qualities(t, "D")
    with pytest.raises(UsageError, match="Class III"):
        flying_qualities(t, "B", aircraft_class="IV")
