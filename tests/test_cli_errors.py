"""Bad input on the command line: one line on stderr naming what was wrong and what is
allowed, exit 2 (usage) or 1 (the work failed), no traceback, no output file.

Source: issue 2 item 6 and its "Done when" ("Tests cover each bad input above, checking
exit status and message"); DESIGN.md's CLI contract.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

_BAD_TOML = 'name = "bad"\njsbsim_model = "737"\n[[controls]\nname = "elevator"\n'


@pytest.fixture(scope="module")
def roots(tmp_path_factory):
    """JSBSim roots with a broken model file, a non-model XML, and no aircraft/ at all; and
    an aircraft folder (for $JSBLIN_AIRCRAFT_PATH) with a broken aircraft.toml (line 3)."""
    base = tmp_path_factory.mktemp("roots")
    (base / "broken" / "aircraft" / "broken").mkdir(parents=True)
    (base / "broken" / "aircraft" / "broken" / "broken.xml").write_text("<fdm_config name='x'><metrics>\n<oops",
                                                                          encoding="utf-8")
    (base / "notmodel" / "aircraft" / "notmodel").mkdir(parents=True)
    (base / "notmodel" / "aircraft" / "notmodel" / "notmodel.xml").write_text("<foo><bar/></foo>\n",
                                                                              encoding="utf-8")
    (base / "empty").mkdir()
    (base / "folders" / "bad").mkdir(parents=True)
    (base / "folders" / "bad" / "aircraft.toml").write_text(_BAD_TOML, encoding="utf-8")
    return base


def _check_one_line(status, out, err, want_status, *fragments):
    assert status == want_status, (status, err)
    assert "Traceback" not in err and "Traceback" not in out
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("jsblin"), lines[0]
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    assert out == "", out


# (flags after the command, exit status, fragments the one line must contain)
_CASES = {
    "unknown aircraft": (["nosuch", "--altitude-ft", "1000", "--mach", "0.3"], 2,
                         ["'nosuch'", "737", "A320"]),
    "unknown condition": (["737", "--condition", "X"], 2, ["'X'", "I, II, III, IV, V, VI, VII, VIII, IX"]),
    "cg outside range": (["737", "--condition", "V", "--cg", "0.9"], 2, ["0.9", "0.05 to 0.36 MAC"]),
    "cg not a number": (["737", "--condition", "V", "--cg", "abc"], 2, ["'abc'", "fwd, aft or a fraction"]),
    "cg without condition": (["737", "--altitude-ft", "20000", "--mach", "0.5", "--cg", "aft"], 2,
                             ["--cg needs --condition"]),
    "negative altitude": (["737", "--altitude-ft", "-100", "--mach", "0.5"], 2,
                          ["--altitude-ft", "between 0 and 100000 ft", "-100"]),
    "absurd altitude": (["737", "--altitude-ft", "1e7", "--mach", "0.5"], 2, ["--altitude-ft", "1e+07"]),
    "altitude not finite": (["737", "--altitude-ft", "nan", "--mach", "0.5"], 2, ["--altitude-ft", "nan"]),
    "absurd mach": (["737", "--altitude-ft", "10000", "--mach", "50"], 2, ["--mach", "between 0.01 and 5", "50"]),
    "negative mach": (["737", "--altitude-ft", "10000", "--mach", "-0.3"], 2, ["--mach", "-0.3"]),
    "negative speed": (["737", "--altitude-ft", "10000", "--vc-kts", "-10"], 2,
                       ["--vc-kts", "between 5 and 1500 kt", "-10"]),
    "absurd speed": (["737", "--altitude-ft", "10000", "--vc-kts", "5000"], 2, ["--vc-kts", "5000"]),
    "mach not a number": (["737", "--altitude-ft", "10000", "--mach", "fast"], 2, ["--mach", "'fast'"]),
    "condition with altitude": (["737", "--condition", "V", "--altitude-ft", "1000"], 2,
                                ["--condition cannot be combined with --altitude-ft"]),
    "missing speed": (["737", "--altitude-ft", "20000"], 2, ["--mach M or --vc-kts V"]),
    "both speeds": (["737", "--altitude-ft", "20000", "--mach", "0.5", "--vc-kts", "250"], 2, ["not both"]),
    "no condition at all": (["737"], 2, ["--altitude-ft H", "--condition ID (I, II"]),
    "root does not exist": (["737", "--condition", "V", "--root", "{roots}/nowhere"], 2,
                            ["--root", "no such directory"]),
    "root without aircraft": (["737", "--condition", "V", "--root", "{roots}/empty"], 2,
                              ["not a JSBSim root"]),
    "model is broken xml": (["broken", "--altitude-ft", "1000", "--mach", "0.3", "--root", "{roots}/broken"], 1,
                            ["broken.xml", "not valid XML"]),
    "model is not a model": (["notmodel", "--altitude-ft", "1000", "--mach", "0.3", "--root",
                              "{roots}/notmodel"], 1, ["JSBSim could not load 'notmodel'", "No metrics element"]),
    "unreachable condition": (["737", "--altitude-ft", "45000", "--mach", "0.3"], 1,
                              ["no trim", "w_dot residual", "m/s^2", "allowed 1e-06"]),
}


@pytest.mark.parametrize("command", ["trim", "trim-and-linearize"])
@pytest.mark.parametrize("case", list(_CASES))
def test_bad_input_gives_one_line_and_no_output(run_cli, roots, tmp_path, case, command):
    """Each bad input exits 2 (usage) or 1 (model or trim failure) with exactly one stderr line holding the
    given words, nothing on stdout and no -o DIR created (DESIGN.md's CLI contract, issue 2 item 6)."""
    flags, status, fragments = _CASES[case]
    flags = [f.replace("{roots}", str(roots)) for f in flags]
    argv = [command] + flags
    out_dir = tmp_path / "out"
    if command == "trim-and-linearize":
        argv += ["-o", str(out_dir), "--format", "json,npz,mat"]
    _check_one_line(*run_cli(argv), status, *fragments)
    assert not out_dir.exists()


def test_broken_aircraft_toml_names_file_and_line(run_cli, roots, monkeypatch, tmp_path):
    """A broken aircraft.toml on $JSBLIN_AIRCRAFT_PATH makes trim, trim-and-linearize -o DIR and conditions
    exit 2 with one line naming the file and line 3, writing nothing (DESIGN.md's CLI contract)."""
    monkeypatch.setenv("JSBLIN_AIRCRAFT_PATH", str(roots / "folders"))
    toml = str(roots / "folders" / "bad" / "aircraft.toml")
    out_dir = tmp_path / "out"
    for argv in (["trim", "bad", "--condition", "I"],
                 ["trim-and-linearize", "bad", "--condition", "I", "-o", str(out_dir)],
                 ["conditions", "bad"]):
        _check_one_line(*run_cli(argv), 2, toml, "line 3")
    assert not out_dir.exists()


def test_unknown_aircraft_for_conditions_lists_the_known(run_cli):
    """`jsblin conditions nosuch` exits 2 with one line naming 'nosuch' and listing the known folders, 737
    among them (DESIGN.md's CLI contract)."""
    _check_one_line(*run_cli(["conditions", "nosuch"]), 2, "'nosuch'", "737")


def test_library_parameters_are_shown_as_flags():
    """run_command's table (cli._common.FLAGS) rewrites exactly the parameters an error names:
    `dt_s ... duration_s` becomes `--dt ... --duration`; an unlisted word stays (exact strings)."""
    import pickle

    from jsblin.cli._common import flag_message
    from jsblin.errors import UsageError

    exc = UsageError("dt_s must be at most half of duration_s, got 5 s (dt_s_max is not a parameter)",
                     parameter=("dt_s", "duration_s"))
    assert flag_message(exc) == "--dt must be at most half of --duration, got 5 s (dt_s_max is not a parameter)"
    assert flag_message(UsageError("points and step_scale", parameter="step_scale")) == "points and --step-scale"
    assert pickle.loads(pickle.dumps(exc)).parameter == ("dt_s", "duration_s")  # crosses sweep's processes


def test_bad_linearize_options(run_cli, tmp_path):
    """--format outside json,npz,mat, --points 4, --step-scale -1 and -o naming a file each exit 2 with one
    line, the file untouched and no directory made (DESIGN.md's CLI contract)."""
    a_file = tmp_path / "a_file"
    a_file.write_text("keep", encoding="utf-8")
    base = ["trim-and-linearize", "737", "--condition", "V"]
    for extra, fragment in ((["--format", "xls", "-o", str(tmp_path / "o")], "json, npz, mat"),
                            (["--points", "4"], "choose from 3, 5, 7"),
                            (["--step-scale", "-1"], "--step-scale"),
                            (["-o", str(a_file)], "not a directory")):
        _check_one_line(*run_cli(base + extra), 2, fragment)
    assert a_file.read_text(encoding="utf-8") == "keep"
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv, status, fragment", [
    (["trim", "737", "--altitude-ft", "45000", "--mach", "0.3"], 1, "w_dot residual"),
    (["trim", "737", "--condition", "V", "--cg", "0.9"], 2, "0.05 to 0.36 MAC"),
])
def test_real_command_line(argv, status, fragment):
    """Through `python -m jsblin` in a subprocess, JSBSim's own C++ output included: exactly one stderr
    line, the exit status and no traceback (DESIGN.md's CLI contract)."""
    env = dict(os.environ)
    proc = subprocess.run([sys.executable, "-m", "jsblin", *argv], capture_output=True, text=True,
                          timeout=120, env=env)
    _check_one_line(proc.returncode, proc.stdout, proc.stderr, status, fragment)
