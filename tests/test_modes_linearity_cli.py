"""``jsblin modes MODEL.json --linearity``: the saved model's condition trimmed again and
linearized with the 3-, 5- and 7-point formulas (TM-78710 p. 9).

Independent check: the report's 5-point figures are those of the saved 5-point model
(the trim is deterministic, so re-trimming reproduces the model to rounding: 1e-9
relative), and a mode is flagged exactly when a spread passes the 5 % threshold.
"""

import json

import pytest


def test_linearity_of_a_saved_model(tmp_path, run_cli):
    """`jsblin modes MODEL.json --linearity` re-trims the model's condition: its 5-point damping ratios
    equal the saved model's (rel 1e-9, the trim is deterministic) and every spread over the 5 %
    threshold is flagged (TM-78710 p. 9)."""
    out = tmp_path / "m"
    assert run_cli(["trim-and-linearize", "737", "--condition", "VI", "-o", str(out)])[0] == 0
    saved = json.loads((out / "linear_model.json").read_text())
    status, stdout, _ = run_cli(["modes", str(out / "linear_model.json"), "--linearity", "--json"])
    assert status == 0
    doc = json.loads(stdout)
    rep = doc["linearity"]
    assert rep["points"] == [3, 5, 7]
    by_name = {m["name"]: m for m in saved["modes"]}
    for row in rep["rows"]:
        if row["figure"] == "damping_ratio":
            assert row["values"]["5"] == pytest.approx(by_name[row["mode"]]["damping_ratio"], rel=1e-9)
        if row["spread"] is not None and row["spread"] > rep["threshold"]:
            assert row["mode"] in rep["flagged_modes"]
    flagged_by_spread = {r["mode"] for r in rep["rows"] if r["spread"] is not None and r["spread"] > rep["threshold"]}
    assert flagged_by_spread <= set(rep["flagged_modes"])


def test_linearity_needs_a_model(run_cli):
    """--linearity with a bare matrix exits 2 with exactly one line (DESIGN.md's CLI contract): it has no
    aircraft to linearize again."""
    status, _, stderr = run_cli(["modes", "--matrix", "x.csv", "--linearity"])
    assert status == 2
    err = stderr.strip().splitlines()
    assert len(err) == 1 and "--linearity needs MODEL.json" in err[0]
