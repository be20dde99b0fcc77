"""The shipped Table VII / VIII reference data and the comparison of jsblin's modes with them.

Sources: TM-78710 Tables VII and VIII (the seed text ``tests/data/seeds/001_83605857e201491f.txt``) and
their transcription in ``tests/data/reference``; the package ships a copy of the CSVs.
"""

from __future__ import annotations

import csv
import io
import math
import re

import numpy as np
import pytest

from jsblin.errors import UnknownNameError, UsageError
from jsblin.modes import analyze_modes
from jsblin.reference import (
    REFERENCE_FIGURES,
    check_consistency,
    compare_modes,
    comparison_csv,
    format_comparison,
    load_reference,
)

from _data import REFERENCE_DIR, TM_78710

REF = REFERENCE_DIR
SEED = TM_78710
FILES = {"boeing": "b737_modes_boeing_table_vii.csv", "langley": "b737_modes_langley_table_viii.csv"}
CONDITIONS = ("I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX")


def test_shipped_copies_are_the_transcriptions():
    """The package's copies of TM-78710 Tables VII and VIII are byte for byte the transcriptions in
    tests/data/reference, comments included."""
    from importlib import resources

    for filename in FILES.values():
        shipped = (resources.files("jsblin.aircraft_data") / "737" / "reference" / filename).read_bytes()
        assert shipped == (REF / filename).read_bytes()


@pytest.mark.parametrize("name", ["boeing", "langley"])
def test_eighteen_rows_all_parsed(name):
    """Each reference has TM-78710's conditions I-IX at c.g. 0.1 and 0.3 and every CSV cell parsed exactly
    as the raw CSV reads (empty cells as None)."""
    ref = load_reference(name)
    assert [(r.condition, r.cg_mac) for r in ref.rows] == [(c, g) for c in CONDITIONS for g in (0.1, 0.3)]
    with open(REF / FILES[name], encoding="utf-8") as fh:
        raw = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    for row, cells in zip(ref.rows, raw):
        for column in ref.columns:
            text = cells[column].strip()
            assert row.values[column] == (float(text) if text else None)
    assert set(ref.columns) <= set(REFERENCE_FIGURES)
    assert len(ref.columns) == (12 if name == "boeing" else 16)


def _seed_rows(title: str) -> dict[tuple[str, float], list[float]]:
    """Numbers of each condition/c.g. row of a seed table and its 'Concluded' part."""
    text = SEED.read_text(encoding="utf-8")
    out: dict[tuple[str, float], list[float]] = {}
    for part in (title, title.split(".-")[0] + ".- Concluded"):
        start = text.index(part)
        nxt = text.find("TABLE", start + len(part))
        end = nxt if nxt >= 0 else text.index("Figure 1", start)
        condition = None
        for line in text[start:end].splitlines():
            cells = line.split("\t")
            if len(cells) < 3 or cells[1].strip() not in ("0.1", "0.3"):
                continue
            condition = cells[0].strip() or condition
            body = re.sub(r"t_\{1/2\}\s*=|t_2\s*=|\^a|\$|;", " ", "\t".join(cells[2:]))
            out.setdefault((condition, float(cells[1])), []).extend(
                float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", body))
    return out


@pytest.mark.parametrize("name, title", [
    ("boeing", "TABLE VII.- CHARACTERISTIC MODES FROM BOEING DATA"),
    ("langley", "TABLE VIII.- CHARACTERISTIC MODES FROM LINEAR ANALYSIS OUTPUT"),
])
def test_rows_match_the_seed_tables(name, title):
    """Every number of the loaded rows equals the seed paper's table in order, exactly; a number the CSV
    leaves out (Table VIII IX c.g. 0.3's second t_half of 7.9) is named in that row's note."""
    ref = load_reference(name)
    seed = _seed_rows(title)
    assert len(seed) == 18
    for row in ref.rows:
        ours = [v for v in (row.values[c] for c in ref.columns) if v is not None]
        printed = seed[(row.condition, row.cg_mac)]
        if ours == printed:
            continue
        assert row.notes, (row.condition, row.cg_mac, ours, printed)
        extra = list(printed)
        for v in ours:
            extra.remove(v)
        assert all(f"{v:g}" in " ".join(row.notes) for v in extra)


def test_print_errors_are_kept_and_exposed_as_notes():
    """TM-78710's print errors are kept as printed, exactly (Table VII II c.g. 0.3 short-period t_half
    0.13), with notes, and the split phugoids are those of Tables VII and VIII's note a."""
    boeing = load_reference("boeing")
    row = boeing.row("II", 0.3)
    assert row.values["sp_t_half_s"] == 0.13
    assert any("0.83 likely" in n for n in row.notes)
    assert all(not r.notes for r in boeing.rows if (r.condition, r.cg_mac) != ("II", 0.3))
    langley = load_reference("langley")
    assert any("-0.024" in n for n in langley.row("V", 0.3).notes)
    assert any("7.9" in n for n in langley.row("IX", 0.3).notes)
    assert langley.row("V", 0.3).values["ph_zeta"] == -0.024
    split = {(r.condition, r.cg_mac) for r in boeing.rows if r.phugoid_split}
    assert split == {("V", 0.1), ("V", 0.3), ("VI", 0.3), ("IX", 0.1)}  # Table VII note a
    split = {(r.condition, r.cg_mac) for r in langley.rows if r.phugoid_split}
    assert split == {("V", 0.1), ("IX", 0.1), ("IX", 0.3)}  # Table VIII note a


def test_consistency_check_finds_the_noted_print_error():
    """t_half = ln2 / (zeta wn) with wn = 2 pi / (P sqrt(1 - zeta^2)): Table VII II c.g. 0.3
    implies 0.83 s for the printed 0.13 s -- exactly the transcription's note."""
    issues = check_consistency(load_reference("boeing"))
    hit = [i for i in issues if (i.condition, i.cg_mac, i.mode) == ("II", 0.3, "short_period")]
    assert len(hit) == 1 and hit[0].noted
    zeta, period = 0.490, 4.22
    implied = math.log(2) / (zeta * 2 * math.pi / (period * math.sqrt(1 - zeta ** 2)))
    assert hit[0].implied_t_half_s == pytest.approx(implied) == pytest.approx(0.83, abs=0.005)
    assert all(abs(i.relative_difference) > 0.10 for i in issues)


def test_unknown_reference_is_a_usage_error():
    """An unknown reference name is an UnknownNameError listing TM-78710's two tables, boeing and langley."""
    with pytest.raises(UnknownNameError, match="boeing, langley"):
        load_reference("airbus")


# --------------------------------------------------------------------------- comparison

V = 200.0
SCALE = np.array([V, V, 1, 1, V, 1, 1, 1, 1], dtype=float)
STATES = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")


def _pair(zeta, period):
    wn = 2 * math.pi / (period * math.sqrt(1 - zeta * zeta))
    return complex(-zeta * wn, wn * math.sqrt(1 - zeta * zeta))


def _table_for(row):
    """A 9-state model whose modes have the row's zeta and period (pairs), its split
    phugoid's t_half/t_double, its roll time constant and its spiral time (as t_half)."""
    v = row.values
    spec = []

    def lon(lam, u_v, alpha, theta):
        return [u_v, alpha, lam * theta, theta, 0, 0, 0, 0, 0]

    def lat(lam, beta, phi, psi, r=None):
        return [0, 0, 0, 0, beta, lam * phi, lam * psi if r is None else r, phi, psi]

    sp = _pair(v["sp_zeta"], v["sp_period_s"])
    spec.append((sp, lon(sp, 0.05j, 1.0, 0.8)))
    if row.phugoid_split:
        a = -math.log(2) / v["ph_t_half_s"]
        b = math.log(2) / v["ph_t_double_s"] if v["ph_t_double_s"] else -math.log(2) / 7.9
        spec += [(a, lon(a, 1.0, 0.05, 0.5)), (b, lon(b, 1.0, -0.02, 1.2))]
    else:
        ph = _pair(v["ph_zeta"], v["ph_period_s"])
        spec.append((ph, lon(ph, 1.0, 0.02, 0.9j)))
    dr = _pair(v["dr_zeta"], v["dr_period_s"])
    spec.append((dr, lat(dr, 1.0, 0.8j, 0.7)))
    roll = -1.0 / v["roll_tau_s"]
    spec.append((roll, lat(roll, 0.02, 1.0, 0.01, r=0.1 * roll)))
    spiral = -math.log(2) / v["spiral_t_s"]
    spec.append((spiral, lat(spiral, 0.01, 0.1, 1.0)))
    spec.append((0.0, lat(0.0, 0, 0, 1.0, r=0)))
    lams, cols = [], []
    for lam, y in spec:
        x = np.asarray(y, dtype=complex) * SCALE
        lams.append(lam)
        cols.append(x)
        if np.imag(lam):
            lams.append(np.conj(lam))
            cols.append(np.conj(x))
    Vm = np.array(cols).T
    A = (Vm @ np.diag(lams) @ np.linalg.inv(Vm)).real
    return analyze_modes(A, STATES, trim_speed_m_s=V)


@pytest.fixture(scope="module")
def boeing_comparison():
    ref = load_reference("boeing")
    tables = {(r.condition, r.cg_mac): _table_for(r) for r in ref.rows}
    tables[("III", 0.3)] = None  # a condition that did not trim
    return ref, compare_modes(tables, ref)


def test_comparison_of_synthetic_tables(boeing_comparison):
    """Tables built to TM-78710 Table VII's zeta, period, roll tau and spiral time differ from it by at
    most 1e-9 on those, and the noted print error (0.13 printed, 0.83 implied) is the worst short-period
    t_half within 1 %."""
    # jsblin's t_half follows from zeta and period; a condition without a table keeps its reference rows
    # with a note.
    ref, cmp = boeing_comparison
    exact = {"sp_zeta", "sp_period_s", "ph_zeta", "ph_period_s", "dr_zeta", "dr_period_s", "roll_tau_s",
             "spiral_t_s"}
    for r in cmp.rows:
        if (r.condition, r.cg_mac) == ("III", 0.3):
            assert r.jsblin is None and r.note == "no jsblin model for this condition"
            continue
        assert r.jsblin is not None, r
        if r.column in exact or (r.column in ("ph_t_half_s", "ph_t_double_s") and ref.row(r.condition, r.cg_mac).phugoid_split):
            assert r.difference == pytest.approx(0.0, abs=1e-9 * max(1.0, abs(r.reference))), r
        assert r.difference == pytest.approx(r.jsblin - r.reference)
        if r.reference:
            assert r.relative_difference == pytest.approx(r.difference / abs(r.reference))
    sp_t_half = next(s for s in cmp.by_figure if s.figure == "t_half_s" and s.mode == "short_period")
    assert sp_t_half.worst_condition == "II cg 0.3"
    assert sp_t_half.worst_abs_relative_difference == pytest.approx((0.828 - 0.13) / 0.13, rel=0.01)
    row = next(r for r in cmp.rows if (r.condition, r.cg_mac, r.column) == ("II", 0.3, "sp_t_half_s"))
    assert "0.83 likely" in row.note
    # 17 conditions with tables: every reference value compared once
    n_ref_values = sum(v is not None for r in ref.rows if (r.condition, r.cg_mac) != ("III", 0.3)
                       for v in r.values.values())
    sp = next(s for s in cmp.by_mode if s.mode == "short_period")
    assert sp.count == 3 * 17
    assert sum(s.count for s in cmp.by_figure) == n_ref_values


def test_split_mismatch_is_noted():
    """TM-78710 Table VII's split phugoid at V c.g. 0.1 against an oscillatory one: every phugoid row's
    note says split; a key that is not (condition, cg) is a UsageError."""
    ref = load_reference("boeing")
    normal = _table_for(ref.row("I", 0.1))
    cmp = compare_modes({("V", 0.1): normal}, ref)
    rows = [r for r in cmp.rows if (r.condition, r.cg_mac) == ("V", 0.1) and r.mode == "phugoid"]
    assert rows and all("split" in r.note for r in rows)
    with pytest.raises(UsageError):
        compare_modes({"V": normal}, ref)


def test_text_and_csv_formats(boeing_comparison):
    """The aligned text against TM-78710 Table VII lists every row and both summaries, and the CSV parses
    back to the rows with the reference values exactly."""
    _, cmp = boeing_comparison
    text = format_comparison(cmp)
    assert text.startswith("jsblin against TM-78710 Table VII")
    assert "agreement per figure" in text and "agreement per mode" in text
    assert len(text.splitlines()) > len(cmp.rows)
    rows = list(csv.DictReader(io.StringIO(comparison_csv(cmp))))
    assert len(rows) == len(cmp.rows)
    for parsed, r in zip(rows, cmp.rows):
        assert parsed["mode"] == r.mode and parsed["reference_column"] == r.column
        assert (parsed["jsblin"] == "") == (r.jsblin is None)
        if r.reference is not None:
            assert float(parsed["reference"]) == r.reference
