"""AEDC-TR-75 Tables 1-3 (Examples I and II) against jsblin's root movement.

Source: ``tests/data/reference/taylor_example1_tables.csv`` (Tables 1-2) and
``taylor_example2_table3.csv`` (Table 3), transcribed from the seed tests/data/seeds/000_61d35095e472d55d.txt.
G = lambda^2 + (x1 - x2) lambda + 0.25 (x1 + x2).

"Printed precision" is one unit in the last printed digit: the tables both round and
truncate (Table 3 prints 1.024 for 1.0247 and 1.09 for 1.0954). Each check is asserted
on every self-consistent row; the rows listed as print errors are asserted to *fail*
the same check, so the lists are measured, not chosen. What each list means is in the
docstring of the test that uses it.
"""

from __future__ import annotations

import csv
import itertools
import re

import numpy as np
import pytest

from jsblin.stability.movement import error_estimates, march, tangent_matrix
from jsblin.stability.polynomial import CharacteristicEquation

from _data import REFERENCE_DIR

REF = REFERENCE_DIR
_NUM = r"[-+]?\d+(?:\.\d*)?"


def _unit(text: str) -> float:
    """One unit in the last printed digit of a number."""
    return 10.0 ** -(len(text.split(".")[1]) if "." in text else 0)


def _complex(text: str) -> tuple[complex, float, float]:
    """'a', 'a+bj' or 'a-bj' -> (value, unit of the real part, unit of the imaginary part)."""
    m = re.fullmatch(rf"({_NUM})(?:([-+])(\d+(?:\.\d*)?)j)?", text)
    assert m, text
    value, im_unit = complex(float(m[1]), 0.0), 0.0
    if m[3] is not None:
        value += complex(0.0, float(m[2] + m[3]))
        im_unit = _unit(m[3])
    return value, _unit(m[1]), im_unit


def _roots(text: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """'a+-bj' (a pair) or 'r1;r2' (two reals) -> values and units per root."""
    if ";" in text:
        parts = [_complex(v) for v in text.split(";")]
    else:
        m = re.fullmatch(rf"({_NUM})\+-(\d+(?:\.\d*)?)j", text)
        assert m, text
        a, b = float(m[1]), float(m[2])
        parts = [(complex(a, b), _unit(m[1]), _unit(m[2])), (complex(a, -b), _unit(m[1]), _unit(m[2]))]
    return tuple(np.array([p[i] for p in parts]) for i in range(3))  # type: ignore[return-value]


def _excess(printed: np.ndarray, re_unit: np.ndarray, im_unit: np.ndarray, computed: np.ndarray) -> float:
    """How far (beyond the printed precision) the best pairing of printed and computed is."""
    best = np.inf
    for perm in itertools.permutations(range(len(computed))):
        c = computed[list(perm)]
        ex = np.maximum(np.abs(printed.real - c.real) - re_unit, np.abs(printed.imag - c.imag) - im_unit)
        best = min(best, float(ex.max()))
    return best


def _rows(name: str) -> list[dict]:
    with open(REF / name, encoding="utf-8") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def _equation() -> CharacteristicEquation:
    return CharacteristicEquation.from_coefficients(
        lambda x: (0.25 * (x[0] + x[1]), x[0] - x[1], np.ones_like(x[0])), ("x1", "x2"), (3.0, 2.0),
        gradient=lambda x: np.array([[0.25, 0.25], [1.0, -1.0], [0.0, 0.0]]))


EQ = _equation()
T12 = _rows("taylor_example1_tables.csv")
T3 = _rows("taylor_example2_table3.csv")


def _table(n: str) -> list[dict]:
    return [r for r in T12 if r["table"] == n]


def _continued_from(row: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The roots a row's tangent vectors and next step start from: the approximate roots,
    or the actual ones at the base point and where the table marks a re-start."""
    if not row["approx_roots"] or row["restart"] == "yes":
        return _roots(row["actual_roots"])
    return _roots(row["approx_roots"])


def _x(row: dict) -> np.ndarray:
    return np.array([float(row["x1"]), float(row["x2"])])


# --- the base point, exactly -----------------------------------------------------------

def test_tangent_vectors_at_the_base_point_exactly():
    """Eq. 45-47: at (3, 2), d lambda_1/dx1 = -0.5 - 0.125j and d lambda_2/dx1 = -0.5 +
    0.125j (Table 1, first row); d lambda/dx2 = 0.5 +- 0.375j (Eq. 87-88 print these
    without the minus sign of Eq. 20 that Eq. 45 carries). Exact to 1e-14."""
    lam = EQ.roots(EQ.base_values)
    lam = lam[np.argsort(-lam.imag)]  # lambda_1 = -0.5 + j first
    a = tangent_matrix(EQ, EQ.base_values, lam)
    assert np.allclose(a, [[-0.5 - 0.125j, 0.5 + 0.375j], [-0.5 + 0.125j, 0.5 - 0.375j]], atol=1e-14)
    printed = [complex(T12[0]["tangent_l1"]), complex(T12[0]["tangent_l2"])]
    assert np.allclose(a[:, 0], printed, atol=1e-14)


# --- Tables 1 and 2 ------------------------------------------------------------------------

ACTUAL_PRINT_ERRORS = {("1", 3.1), ("1", 3.2), ("1", 3.7), ("1", 4.1), ("1", 4.7), ("1", 4.9)}


@pytest.mark.parametrize("row", T12, ids=lambda r: f"T{r['table']}-x1={r['x1']}")
def test_actual_roots_are_the_solved_roots(row):
    """'Actual roots' against G solved at the row's (x1, x2), one unit of the last digit.

    Print errors (asserted to miss by more): Table 1 at x1 = 3.1 and 3.2 (Im printed
    0.95, exact 0.986 and 0.970), 3.7 (0.85 for 0.838), 4.1 (0.63 for 0.650), 4.7
    (-0.95, -1.75 for -0.966, -1.734; the tangents 0.87, -1.87 of that row were computed
    from these rounded roots) and 4.9 (-0.85, -2.05 for -0.836, -2.064). The first rows of
    both tables print -0.5 +- 0j; the CSV holds the +-1j of Eq. 35-36 (Table 2's
    correction is not noted in the CSV).
    """
    x = _x(row)
    value, ru, iu = _roots(row["actual_roots"])
    excess = _excess(value, ru, iu, EQ.roots(x))
    if (row["table"], float(row["x1"])) in ACTUAL_PRINT_ERRORS:
        assert excess > 0.0
    else:
        assert excess <= 1e-9


TANGENT_PRINT_ERRORS = {("2", 3.0), ("2", 2.8), ("2", 1.5), ("2", 0.2)}


@pytest.mark.parametrize("row", [r for r in T12 if r["tangent_l1"]], ids=lambda r: f"T{r['table']}-x1={r['x1']}")
def test_tangent_vectors_at_the_tables_roots(row):
    """Tangent vectors d lambda/dx1 (Eq. 20) at the row's x and the roots the table
    continues from (approximate, or actual at a re-start), one unit of the last digit.

    Not self-consistent (asserted to miss): Table 2 at x1 = 3.0 (lambda_1 printed -0.5 +
    0.125j; the sign of the imaginary part is wrong, see the base-point test), 2.8 (0.075
    for 0.0735), 1.5 (0.253 for 0.266) and 0.2 (0.63, -1.63 for 0.585, -1.585).
    """
    lam, _, _ = _continued_from(row)
    computed = tangent_matrix(EQ, _x(row), lam)[:, 0]
    parts = [_complex(row["tangent_l1"]), _complex(row["tangent_l2"])]
    printed = np.array([p[0] for p in parts])
    excess = _excess(printed, np.array([p[1] for p in parts]), np.array([p[2] for p in parts]), computed)
    if (row["table"], float(row["x1"])) in TANGENT_PRINT_ERRORS:
        assert excess > 0.0
    else:
        assert excess <= 1e-9


STEP_PRINT_ERRORS = {("1", 4.1), ("1", 4.5), ("2", 0.5), ("2", 0.3)}


def _steps():
    for n in ("1", "2"):
        rows = _table(n)
        for prev, row in zip(rows, rows[1:]):
            if row["approx_roots"]:
                yield prev, row


@pytest.mark.parametrize("pair", list(_steps()), ids=lambda p: f"T{p[1]['table']}-x1={p[1]['x1']}")
def test_one_step_of_eq_21_gives_the_approximate_roots(pair):
    """lambda^(k+1) = lambda^k + A Delta X (Eq. 21, 27-28) from the previous row's printed
    roots gives the row's printed approximate roots, within one unit of the last digit of
    both rows (the previous roots are rounded too).

    Not self-consistent (asserted to miss): Table 1 at x1 = 4.1 (Im 0.66; 0.70 follows
    from the 3.7 row) and 4.5 (0.36; 0.42 follows from the 4.1 row), and Table 2, their
    mirror images, at x1 = 0.5 (0.36 for 0.40) and 0.3 (+-0.8j printed for +-0.08j).
    """
    prev, row = pair
    lam, ru0, iu0 = _continued_from(prev)
    x0, x1 = _x(prev), _x(row)
    moved = lam + tangent_matrix(EQ, x0, lam) @ (x1 - x0)
    value, ru, iu = _roots(row["approx_roots"])
    excess = _excess(value, ru + ru0.max(), iu + iu0.max(), moved)
    if (row["table"], float(row["x1"])) in STEP_PRINT_ERRORS:
        assert excess > 0.0
    else:
        assert excess <= 1e-9


def test_table_one_schedule_restarts_at_the_multiple_root():
    """Table 1's own schedule of x1 values with its tolerance of 0.1 (Eq. 49): the first
    point with real roots is x1 = 4.7 and it is a re-start (the table's footnote a); the
    multiple root crossed on the way is located at x1 = (5 + sqrt 17)/2 = 4.5616,
    lambda = -(x1 - 2)/2 = -1.2808 (the report's "multiple root at lambda = -1.28"),
    to 1e-3. After 4.7 the moved roots agree with the table's approximate roots within
    one unit of the printed digit plus the table's re-start rounding (0.02)."""
    rows = _table("1")
    xs = np.array([float(r["x1"]) for r in rows])
    mv = march(EQ, EQ.base_values, np.array([1.0, 0.0]), s_values=xs - xs[0], tolerance=0.1)
    real = np.all(np.abs(mv.roots.imag) < 1e-12, axis=1)
    first_real = int(np.argmax(real))
    assert xs[first_real] == pytest.approx(4.7)
    assert mv.resolved[first_real] and rows[first_real]["restart"] == "yes"
    assert len(mv.multiple_roots) == 1
    mr = mv.multiple_roots[0]
    x_star = (5 + np.sqrt(17)) / 2
    assert mr.point[0] == pytest.approx(x_star, abs=1e-3)
    assert mr.root.real == pytest.approx(-(x_star - 2) / 2, abs=1e-3)
    for k in range(first_real + 1, len(rows)):
        value, ru, iu = _roots(rows[k]["approx_roots"])
        assert _excess(value, ru + 0.02, iu + 0.02, mv.roots[k]) <= 1e-9, rows[k]["x1"]


def test_error_estimates_of_the_worked_examples():
    """Eq. 49 and Eq. 84. Eq. 84 (Example II, P2 = (2.1, 2.1), roots +-1.025j):
    |(1.025)(1.025) - 1.05| = 0.000625, which the report rounds to 0. Eq. 49 (Example I,
    P1 = (3.1, 2), roots -0.55 +- 0.99j) prints the target as 5.25/4, but F_0(3.1, 2) =
    5.1/4 = 1.275; with 1.275 the error is |1.2826 - 1.275| = 0.0076, the printed
    "0.01"; with 5.25/4 it would be 0.030."""
    e84 = error_estimates(EQ.coefficients(np.array([2.1, 2.1])), np.array([1.025j, -1.025j]))
    assert e84.product_error == pytest.approx(0.000625, abs=1e-12)
    e49 = error_estimates(EQ.coefficients(np.array([3.1, 2.0])), np.array([-0.55 + 0.99j, -0.55 - 0.99j]))
    assert e49.product_error == pytest.approx(0.0076, abs=1e-4)
    assert round(e49.product_error, 2) == 0.01
    assert abs(abs((-0.55 + 0.99j) * (-0.55 - 0.99j)) - 5.25 / 4) == pytest.approx(0.0299, abs=1e-4)
    # the sum relation (Eq. 30) is exact for the moved roots: F_1 is affine in X
    assert e49.sum_error == pytest.approx(0.0, abs=1e-12)


# --- Table 3 ---------------------------------------------------------------------------

def _re_tangent(text: str) -> tuple[np.ndarray, np.ndarray]:
    a, b = text.split(";")
    return np.array([float(a), float(b)]), np.array([_unit(a.lstrip("-")), _unit(b.lstrip("-"))])


T3_ACTUAL_PRINT_ERRORS = {(4.2, 4.2), (2.6, -2.6), (0.2, -0.2), (0.05, 0.05), (0.15, 0.15), (0.25, 0.25)}


@pytest.mark.parametrize("row", T3, ids=lambda r: f"({r['x1']},{r['x2']})")
def test_table_three_actual_roots(row):
    """Table 3's actual roots against G solved at the row's point, one unit of the last digit.

    Print errors (asserted to miss): (4.2, 4.2) prints 1.48j for 1.449j; (2.6, -2.6)
    prints -5.6, the root at (2.8, -2.8) (its tangent -0.96, 1.04 is that point's too);
    (0.2, -0.2) prints -0.2 for -0.4 (its approximate root is -0.4); and the three rows
    after the multiple-root point, (0.05, 0.05), (0.15, 0.15), (0.25, 0.25), print 0.316j,
    0.34j, 0.41j for 0.158j, 0.274j, 0.354j (0.316j is the root at (0.2, 0.2)).
    """
    x = _x(row)
    value, ru, iu = _roots(row["actual_roots"])
    excess = _excess(value, ru, iu, EQ.roots(x))
    if (float(row["x1"]), float(row["x2"])) in T3_ACTUAL_PRINT_ERRORS:
        assert excess > 0.0
    else:
        assert excess <= 1e-9


T3_TANGENT_PRINT_ERRORS = {(4.8, -4.8), (0.1, -0.1)}


@pytest.mark.parametrize("row", [r for r in T3 if r["tangent_l1"]], ids=lambda r: f"({r['x1']},{r['x2']})")
def test_table_three_tangent_vectors(row):
    """Re(Delta lambda) = a1 Delta x1 + a2 Delta x2 (Eq. 56, 74) at the row's point and
    actual roots, one unit of the last digit. On the upper boundary both roots give
    (-0.5, 0.5) (the printed 0.51 and 0.501 of two rows are within a unit). On the lower
    boundary the zero root's vector is printed as a direction, (-1, -1), and compared
    after dividing by |a1|; the other root's as computed. Rows whose actual roots are
    print errors are skipped. Not self-consistent (asserted to miss): (4.8, -4.8) prints
    a2 = 1.01 for 1.026, and (0.1, -0.1) prints a1 = -0.25 for +0.25."""
    key = (float(row["x1"]), float(row["x2"]))
    if key in T3_ACTUAL_PRINT_ERRORS:
        pytest.skip("the row's actual roots are a print error (see test_table_three_actual_roots)")
    x = _x(row)
    lam = EQ.roots(x)
    a = tangent_matrix(EQ, x, lam).real
    printed = [_re_tangent(row["tangent_l1"]), _re_tangent(row["tangent_l2"])]
    if np.all(np.abs(lam.imag) < 1e-12):  # lower boundary: the zero root, then the other
        zero = int(np.argmin(np.abs(lam)))
        computed = [a[zero] / abs(a[zero, 0]), a[1 - zero]]
    else:
        assert np.allclose(a, [[-0.5, 0.5], [-0.5, 0.5]], atol=1e-12)
        computed = [a[0], a[1]]
    excess = max(float(np.max(np.abs(c - p[0]) - p[1])) for c, p in zip(computed, printed))
    if key in T3_TANGENT_PRINT_ERRORS:
        assert excess > 0.0
    else:
        assert excess <= 1e-9
