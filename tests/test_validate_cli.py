"""``jsblin validate`` and ``trim-and-linearize --validate`` on the command line.

Bad flags give one line on stderr, exit 2 and no file (DESIGN.md's CLI contract). The
documents are checked against the library's own validation of the same trim, flown first
in a fresh session as the command flies it (JSBSim runs leave state behind, so the
comparison is of first runs), and against each other.
"""

from __future__ import annotations

import argparse
import csv
import json

import pytest

from jsblin.cli import main


def _run(capfd, argv):
    try:
        status = main(argv)
    except SystemExit as exc:
        status = exc.code
    out, err = capfd.readouterr()
    return status, out, err


@pytest.mark.parametrize("argv, fragment", [
    (["validate", "737"], "no flight condition"),
    (["validate", "737", "--condition", "VI", "--mach", "0.5"], "--condition cannot be combined with --mach"),
    (["validate", "737", "--condition", "VI", "--duration", "1"], "--duration must be more than 2 s"),
    (["validate", "737", "--condition", "VI", "--duration", "nan"], "--duration must be more than 2 s"),
    (["validate", "737", "--condition", "VI", "--bogus"], "unrecognized arguments: --bogus"),
    (["validate", "no-such-plane", "--altitude-ft", "5000", "--mach", "0.3"], "unknown aircraft 'no-such-plane'"),
])
def test_usage_errors_are_one_line_exit_2_and_no_file(capfd, tmp_path, argv, fragment):
    """Each bad invocation exits 2 with one line naming the problem, prints nothing on stdout and
    writes nothing into -o DIR."""
    out_dir = tmp_path / "out"
    status, out, err = _run(capfd, argv + ["-o", str(out_dir)])
    assert status == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("jsblin") and fragment in lines[0], err
    assert out == "" and "Traceback" not in err
    assert not out_dir.exists()


def test_output_that_is_a_file_is_refused(capfd, tmp_path):
    """-o naming an existing file: exit 2, one line, the file untouched."""
    target = tmp_path / "file"
    target.write_text("keep\n", encoding="utf-8")
    status, out, err = _run(capfd, ["validate", "737", "--condition", "VI", "-o", str(target)])
    assert status == 2 and "exists and is not a directory" in err and len(err.strip().splitlines()) == 1
    assert target.read_text(encoding="utf-8") == "keep\n"


@pytest.fixture(scope="module")
def library_validation():
    """validate() on condition VI in a session of its own, at the step validation_session chooses:
    the document the commands must print."""
    from jsblin.cli._common import load_trimmed
    from jsblin.linearize import linearize
    from jsblin.validate import validate, validation_session

    args = argparse.Namespace(aircraft="737", condition="VI", cg=None, altitude_ft=None, mach=None, vc_kts=None,
                              gamma_deg=None, hold="mach", strict=False, root=None, fcs=None)
    session, tp = load_trimmed(args)
    model = linearize(session, tp)
    session, tp, step = validation_session(session, tp, model)
    return validate(session, tp, model, step=step).to_dict()


def _assert_same_document(got: dict, want: dict):
    assert got["verdict"] == want["verdict"]
    assert got["dt_s"] == want["dt_s"] == got["step"]["dt_s"] and got["step"] == want["step"]
    for ga, wa in zip(got["axes"], want["axes"], strict=True):
        assert (ga["axis"], ga["input"], ga["verdict"]) == (wa["axis"], wa["input"], wa["verdict"])
        for gm, wm in zip(ga["mismatch"], wa["mismatch"], strict=True):
            assert gm["state"] == wm["state"]
            if wm["normalized_rms"] is None:
                assert gm["normalized_rms"] is None
            else:
                assert gm["normalized_rms"] == pytest.approx(wm["normalized_rms"], rel=1e-12)


def test_validate_writes_json_csv_and_figure(capfd, tmp_path, library_validation):
    """``jsblin validate 737 --condition VI -o DIR --json``: stdout is the validation document, equal
    (1e-12) to the library's; DIR holds the same validation.json, a CSV whose normalized RMS agree
    with it (6 digits) and a PNG."""
    out_dir = tmp_path / "v"
    status, out, err = _run(capfd, ["validate", "737", "--condition", "VI", "-o", str(out_dir), "--json"])
    assert status == 0, err
    printed = json.loads(out)
    _assert_same_document(printed, library_validation)
    assert json.loads((out_dir / "validation.json").read_text(encoding="utf-8")) == printed
    with open(out_dir / "validation.csv", encoding="utf-8", newline="") as fh:
        rows = list(csv.DictReader(fh))
    by_key = {(a["axis"], m["state"]): m for a in printed["axes"] for m in a["mismatch"]}
    assert len(rows) == len(by_key)
    for r in rows:
        assert float(r["normalized_rms"]) == pytest.approx(by_key[(r["axis"], r["state"])]["normalized_rms"],
                                                           rel=1e-5)
    assert (out_dir / "validation.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in out_dir.iterdir()) == ["validation.csv", "validation.json", "validation.png"]


def test_trim_and_linearize_validate_puts_the_table_in_the_model_json(capfd, tmp_path, library_validation):
    """``trim-and-linearize --validate --json -o DIR``: the document (stdout and linear_model.json)
    carries "validation", equal (1e-12) to the library's validation of the same trim."""
    out_dir = tmp_path / "m"
    status, out, err = _run(capfd, ["trim-and-linearize", "737", "--condition", "VI", "--validate", "--json",
                                    "-o", str(out_dir)])
    assert status == 0, err
    doc = json.loads(out)
    _assert_same_document(doc["validation"], library_validation)
    saved = json.loads((out_dir / "linear_model.json").read_text(encoding="utf-8"))
    assert saved["validation"] == doc["validation"]
