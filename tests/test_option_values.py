"""Empty or out-of-range option values are refused, never ignored; a bad --input file is one line.

Source: issue 16 item 5 (``--amplitudes ''`` and ``stability-map --verify -3`` were silently
ignored; ``--input elevator:csv=FILE`` with a binary file tracebacked) and "What to build"
item 5. Every case: exit status 2, exactly one stderr line naming the option, no stdout.
"""

from __future__ import annotations

import argparse

import pytest

from jsblin.cli._common import run_command

_RESPONSE = ["response", "737", "--condition", "VI", "--input", "elevator:doublet:0.5deg:2s", "--duration", "5"]


@pytest.mark.parametrize("argv, names", [
    (_RESPONSE + ["--amplitudes", ""], "--amplitudes"),
    (_RESPONSE + ["--states", " "], "--states"),
    (["trim", "737", "--condition", ""], "--condition"),
    (["trim", "", "--condition", "V"], "AIRCRAFT"),
    (["trim-and-linearize", "737", "--condition", "V", "-o", ""], "-o"),
    (["sweep", "737", "--conditions", "", "-o", "x"], "--conditions"),
    (["stability-map", "twinjet-fighter", "--params", "Cnb,Clb", "--verify", "-3"], "--verify"),
    (["stability-map", "twinjet-fighter", "--params", "Cnb,Clb", "--verify", "2"], "--verify"),
    (["stability-map", "737", "--condition", "VI", "--params", "Cnb,Clb", "--verify", "-3"], "--verify"),
    (["stability-map", "twinjet-fighter", "--params", "Cnb,Clb", "--limits="], "--limits"),
    # a typo's duration must not ask numpy for 900 GB (it tracebacked with _ArrayMemoryError)
    (_RESPONSE[:-1] + ["1e9"], "--duration"),
    (_RESPONSE + ["--dt", "1e-7"], "--dt"),
    (["validate", "737", "--condition", "VI", "--duration", "1e7"], "--duration"),
    (["trim", "737", "--altitude-ft", "20000", "--mach", "0.6", "--gamma-deg", "nan"], "--gamma-deg"),
])
def test_empty_or_out_of_range_option_is_refused(run_cli, argv, names):
    """Each value is refused with one line naming its option (issue 16 item 5)."""
    status, out, err = run_cli(argv)
    assert status == 2, err
    assert err.count("\n") == 1 and names in err and "Traceback" not in err, err
    assert out == ""


def test_binary_input_csv_is_one_line(run_cli, tmp_path):
    """--input elevator:csv=FILE on a binary file: exit 2, one line naming the file and what is allowed."""
    path = tmp_path / "signal.csv"
    path.write_bytes(bytes(range(256)) * 8)
    status, out, err = run_cli(_RESPONSE[:4] + ["--input", f"elevator:csv={path}", "--duration", "5"])
    assert status == 2 and err.count("\n") == 1 and str(path) in err and "UTF-8" in err, err


def test_any_other_oserror_is_one_line_naming_the_file(capsys):
    """run_command's last net: an OSError no check turned into a jsblin error (here raised by the command
    itself) is one stderr line with its file name and reason, exit status 1, no traceback."""
    def command(_args):
        raise PermissionError(13, "Permission denied", "/some/where/file.json")

    status = run_command(argparse.Namespace(func=command, command="demo"))
    err = capsys.readouterr().err
    assert status == 1
    assert err == "jsblin demo: error: /some/where/file.json: Permission denied\n"
