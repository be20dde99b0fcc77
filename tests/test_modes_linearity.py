"""Linearity report across the 3-, 5- and 7-point models (TM-78710 p. 9).

TM-78710: for condition V "the lateral and the short period modes were approximately
linear, but for the phugoid mode, the damping ratio varied by 36 percent and the
natural frequency by 3 percent". The tables here are built with exactly such spreads,
and the expected spreads are computed by hand from the chosen roots.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsblin.errors import UsageError
from jsblin.linearity import format_linearity, linearity_report
from jsblin.modes import analyze_modes

STATES = ("u", "w", "q", "theta", "v", "p", "r", "phi")


def _pair(zeta, wn):
    return complex(-zeta * wn, wn * math.sqrt(1 - zeta * zeta))


def _block(lams, vectors):
    """Real A with these roots (pairs bring conjugates) and scaled eigenvectors."""
    scale = np.array([100, 100, 1, 1, 100, 1, 1, 1], dtype=float)
    ls, cols = [], []
    for lam, y in zip(lams, vectors):
        x = np.asarray(y, dtype=complex) * scale
        ls.append(lam)
        cols.append(x)
        if np.imag(lam):
            ls.append(np.conj(lam))
            cols.append(np.conj(x))
    Vm = np.array(cols).T
    return (Vm @ np.diag(ls) @ np.linalg.inv(Vm)).real


def _table(ph_zeta, ph_wn, sp_wn=2.5, dr_zeta=0.13, roll=-2.6):
    sp = _pair(0.42, sp_wn)
    ph = _pair(ph_zeta, ph_wn)
    dr = _pair(dr_zeta, 2.9)
    lams = [sp, ph, dr, roll, 0.003]
    vecs = [[0.05j, 1, 0.8 * sp, 0.8, 0, 0, 0, 0], [1, 0.02, 0.9j * ph, 0.9j, 0, 0, 0, 0],
            [0, 0, 0, 0, 1, 0.8j * dr, 0.7 * dr, 0.8j], [0, 0, 0, 0, 0.02, roll, 0.1 * roll, 1.0],
            [0, 0, 0, 0, 0.01, 0.0003, 0.003 * 10, 0.1]]
    return analyze_modes(_block(lams, vecs), STATES, trim_speed_m_s=100.0)


def test_condition_v_like_spread_flags_only_the_phugoid():
    """TM-78710 p. 9's condition V case by hand (phugoid zeta 0.068/0.055/0.050, wn 0.1030/0.1015/0.1000):
    spreads 36 % and 3 % within rel 1e-6, and only the phugoid is flagged at 5 %."""
    tables = {3: _table(0.068, 0.1030, sp_wn=2.51, roll=-2.61), 5: _table(0.055, 0.1015, sp_wn=2.505),
              7: _table(0.050, 0.1000)}
    report = linearity_report(tables)
    assert report.points == (3, 5, 7)
    assert report.flagged_modes == ("phugoid",)
    rows = {(r.mode, r.figure): r for r in report.rows}
    assert rows[("phugoid", "damping_ratio")].spread == pytest.approx(0.36, rel=1e-6)
    assert rows[("phugoid", "natural_frequency_rad_s")].spread == pytest.approx(0.03, rel=1e-6)
    assert not rows[("phugoid", "natural_frequency_rad_s")].flagged  # 3 % is within 5 %
    assert rows[("short_period", "natural_frequency_rad_s")].spread == pytest.approx(0.01 / 2.5, rel=1e-6)
    assert rows[("roll", "root_1_s")].spread == pytest.approx(0.01 / 2.6, rel=1e-6)
    assert rows[("spiral", "root_1_s")].spread == pytest.approx(0.0, abs=1e-9)
    assert rows[("phugoid", "damping_ratio")].values[3] == pytest.approx(0.068)
    text = format_linearity(report)
    assert "NOT LINEAR" in text and "phugoid" in text.splitlines()[-1]


def test_mode_that_changes_character_is_flagged():
    """A phugoid split in the 3-point model and oscillatory in the 5- and 7-point ones is flagged by
    character, without a spread (TM-78710 p. 9: not well represented by a linear model)."""
    oscillatory = _table(0.05, 0.1)
    # rebuild the 3-point model with a split phugoid: roots -0.12 and +0.02
    sp, dr = _pair(0.42, 2.5), _pair(0.13, 2.9)
    lams = [sp, -0.12, 0.02, dr, -2.6, 0.003]
    vecs = [[0.05j, 1, 0.8 * sp, 0.8, 0, 0, 0, 0], [1, 0.05, -0.06, 0.5, 0, 0, 0, 0], [1, -0.02, 0.024, 1.2, 0, 0, 0, 0],
            [0, 0, 0, 0, 1, 0.8j * dr, 0.7 * dr, 0.8j], [0, 0, 0, 0, 0.02, -2.6, -0.26, 1.0],
            [0, 0, 0, 0, 0.01, 0.0003, 0.03, 0.1]]
    tables = {3: analyze_modes(_block(lams, vecs), STATES, trim_speed_m_s=100.0), 5: oscillatory, 7: oscillatory}
    assert tables[3].get("phugoid").split
    report = linearity_report(tables)
    assert "phugoid" in report.flagged_modes
    row = next(r for r in report.rows if r.mode == "phugoid")
    assert row.figure == "character" and row.spread is None
    assert "split in the 3-point model" in row.note and "pair in the 5, 7-point model" in row.note


def test_needs_two_tables():
    """A linearity report of one table is a UsageError saying it needs at least two (TM-78710 p. 9 compares
    formulas)."""
    with pytest.raises(UsageError, match="at least two"):
        linearity_report({5: _table(0.05, 0.1)})
