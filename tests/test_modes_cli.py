"""``jsblin modes``: saved models and bare matrices in, Table IV's modes out; one-line errors.

Source of the matrix: TM-78710 Table II (``tcv_b737_approach.json``); expected roots
from Table IV.
"""

from __future__ import annotations

import csv
import io
import json

import pytest


from _data import REFERENCE_DIR

REF = REFERENCE_DIR
TABLE_IV_SP = complex(-0.6145, 1.110)


@pytest.fixture(scope="module")
def tcv():
    return json.loads((REF / "tcv_b737_approach.json").read_text())


def test_model_json_prints_the_table(tmp_path, run_cli, tcv):
    """`jsblin modes` on a linear_model.json of TM-78710 Table II names Table IV's modes in order, takes V
    = 63.11 m/s from x0, and its --json short-period root is Table IV's within 1e-3."""
    doc = {"aircraft": "tcv", "states": ["u", "w", "q", "theta", "v", "p", "r", "phi", "psi"], "A": tcv["A"],
           "x0": [tcv["trim_states"][s] for s in tcv["states"]], "B": tcv["B"]}
    path = tmp_path / "linear_model.json"
    path.write_text(json.dumps(doc))
    status, out, err = run_cli(["modes", str(path)])
    assert status == 0 and err == ""
    lines = out.splitlines()
    assert [ln.split()[0] for ln in lines[1:7]] == ["short_period", "phugoid", "dutch_roll", "roll", "spiral",
                                                    "heading"]
    assert "63.11 m/s (x0)" in out
    status, out, _ = run_cli(["modes", str(path), "--json"])
    rec = json.loads(out)
    sp = rec["modes"][0]
    assert sp["name"] == "short_period"
    assert complex(*sp["eigenvalues"][0]) == pytest.approx(TABLE_IV_SP, abs=1e-3)
    assert rec["trim_speed_source"] == "x0"


def test_bare_matrix_json_and_csv(tmp_path, run_cli, tcv):
    """--matrix JSON and CSV files of TM-78710 Table II give the same roots within 1e-12 and Table IV's
    roll time constant 0.4960 s within 1e-3; the CSV file's speed is estimated from A[w,q]."""
    jpath = tmp_path / "a.json"
    jpath.write_text(json.dumps({"A": tcv["A"], "states": tcv["states"], "trim_speed_m_s": 63.09}))
    cpath = tmp_path / "a.csv"
    cpath.write_text("# Table II\n" + ",".join(tcv["states"]) + "\n"
                     + "\n".join(",".join(repr(float(x)) for x in row) for row in tcv["A"]) + "\n")
    outputs = []
    for path in (jpath, cpath):
        status, out, err = run_cli(["modes", "--matrix", str(path), "--csv"])
        assert status == 0, err
        rows = list(csv.DictReader(io.StringIO(out)))
        assert [r["name"] for r in rows] == ["short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading"]
        outputs.append(rows)
    # the CSV file has no speed: it is estimated from A[w,q], which changes no root or figure
    for a, b in zip(*outputs):
        assert float(a["eigenvalue_1_re"]) == pytest.approx(float(b["eigenvalue_1_re"]), abs=1e-12)
    roll = outputs[0][3]
    assert float(roll["time_constant_s"]) == pytest.approx(0.4960, abs=1e-3)  # Table IV
    status, out, _ = run_cli(["modes", "--matrix", str(cpath)])
    assert "estimated from A[w,q]" in out


@pytest.mark.parametrize("content, needle", [
    ({"A": [[1.0, 2.0]], "states": ["p", "r"]}, "A must be 2x2"),
    ({"A": [[-1.0, 0.0], [0.0, -2.0]], "states": ["p", "flap"]}, "state 'flap'"),
    ({"states": ["p"]}, "needs 'A'"),
    ({"A": [[-1.0]], "states": "p"}, "'states' must be a list"),
])
def test_bad_matrix_files_are_one_line_usage_errors(tmp_path, run_cli, content, needle):
    """Non-square A, unknown state names and missing keys exit 2 with exactly one stderr line holding the
    given words (DESIGN.md's CLI contract)."""
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(content))
    status, out, err = run_cli(["modes", "--matrix", str(path)])
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err


def test_usage_errors(tmp_path, run_cli):
    """Neither or both inputs, a missing file, broken JSON, CSV text cells and a negative speed exit 2 with
    exactly one stderr line holding the given words (DESIGN.md's CLI contract)."""
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    csvbad = tmp_path / "bad.csv"
    csvbad.write_text("p,r\n-1,x\n0,-2\n")
    cases = [
        (("modes",), "exactly one"),
        (("modes", str(broken), "--matrix", str(broken)), "exactly one"),
        (("modes", "--matrix", str(tmp_path / "missing.json")), "no such file"),
        (("modes", str(broken)), "not valid JSON"),
        (("modes", "--matrix", str(csvbad)), "expected a number"),
        (("modes", "--matrix", str(csvbad), "--trim-speed-m-s", "-3"), "positive"),
    ]
    for argv, needle in cases:
        status, out, err = run_cli(argv)
        assert status == 2 and out == "", argv
        assert len(err.strip().splitlines()) == 1 and needle in err, (argv, err)
