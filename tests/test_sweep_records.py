"""Sweeps record a failed point and go on; resume accepts only whole, finite results.

Source: issue 16 item 5 (a NaN weight tracebacked with "Out of range float values are
not JSON compliant" and the summary said "interrupted"; resume counted a result with
``A = [[1.0]]`` or an all-NaN A as done) and item 4 of "What to build".
"""

from __future__ import annotations

import dataclasses
import json
import math
import re

import pytest

from jsblin.sweep import FAILURE_FILE, MODEL_FILE, build_points, run_sweep


def _strict(text: str):
    def refuse(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def test_nan_weight_point_is_recorded_failed_and_the_sweep_goes_on(tmp_path, jsblin_cache):
    """A point whose weight is NaN (built past build_points' check) fails alone: its failure.json is strict
    JSON with the weight null, the other point is computed, the summary is not "interrupted", and no
    runtime copy holds a NaN (issue 16 items 4-5)."""
    good, other = build_points("737", conditions="VI", weights_kg=[40816.3, 40000.0])
    bad = dataclasses.replace(good, weight_kg=math.nan)
    summary = run_sweep([bad, other], tmp_path / "out", workers=0)
    assert (summary.ok, summary.failed, summary.missing, summary.interrupted) == (1, 1, 0, False)
    doc = _strict((tmp_path / "out" / bad.name / FAILURE_FILE).read_text())
    assert doc["sweep"]["point"]["weight_kg"] is None
    assert doc["failure"]["kind"] == "UsageError" and "weight_kg" in doc["failure"]["message"]
    assert "interrupted" not in (tmp_path / "out" / "summary.txt").read_text()
    for xml in (jsblin_cache / "runtime").glob("*/aircraft/*/*.xml"):
        assert not re.search(r">\s*-?(nan|inf)\s*<", xml.read_text(), re.IGNORECASE), xml


@pytest.mark.parametrize("damage", ["A 1x1", "A all NaN", "B wrong shape", "A entry a string"])
def test_resume_recomputes_a_result_that_is_not_whole(tmp_path, damage):
    """A stored linear_model.json whose A or B has the wrong shape or a non-finite entry (null in JSON)
    is not done: the rerun computes it again (computed 1, skipped 0) and the rewritten file is whole
    (issue 16 item 5)."""
    (point,) = build_points("737", conditions="VI")
    out = tmp_path / "out"
    run_sweep([point], out, workers=0)
    path = out / point.name / MODEL_FILE
    doc = json.loads(path.read_text())
    n, m = len(doc["states"]), len(doc["inputs"])
    if damage == "A 1x1":
        doc["A"] = [[1.0]]
    elif damage == "A all NaN":
        doc["A"] = [[None] * n for _ in range(n)]
    elif damage == "B wrong shape":
        doc["B"] = [row[:-1] for row in doc["B"]]
    else:
        doc["A"][0][0] = "1.0"
    path.write_text(json.dumps(doc))
    again = run_sweep([point], out, workers=0)
    assert (again.computed, again.skipped, again.ok) == (1, 0, 1)
    fixed = json.loads(path.read_text())
    assert len(fixed["A"]) == n and all(len(r) == n and all(math.isfinite(v) for v in r) for r in fixed["A"])
    assert len(fixed["B"]) == n and all(len(r) == m for r in fixed["B"])
    # and an untouched whole result is still taken as done
    third = run_sweep([point], out, workers=0)
    assert (third.computed, third.skipped) == (0, 1)
