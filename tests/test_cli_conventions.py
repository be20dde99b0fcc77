"""The command-line conventions every command keeps (issue 17, "Command-line conventions").

- ``--json`` on every command prints exactly one JSON document on stdout, and nothing else;
  where the command also writes that document with ``-o`` it is the same document.
- stderr carries what is about the run: progress (only on a terminal), warnings and the
  ``wrote ...`` line; a redirected stderr holds no carriage return and no escape.
- ``--quiet`` leaves nothing on stderr but errors.
- ``--version`` names jsblin's and JSBSim's versions; help texts show a literal ``%``.

The commands run as ``python -m jsblin`` subprocesses, stderr redirected to a pipe (not a
terminal), on fast cases: the 737 at condition VI, short flights, 3-point formulas, the
twinjet-fighter data set; one case runs under a pseudo-terminal to see the progress line.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import pty
import re
import select
import subprocess
import sys

import pytest

from jsblin.cli import build_parser
from jsblin.cli._common import progress
from jsblin.cli._progress import Progress


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]  # noqa: SLF001
    assert len(actions) == 1, "jsblin has one level of sub-commands"
    return dict(actions[0].choices)


def _missing(parser: argparse.ArgumentParser, flags=("--json", "--quiet")) -> list[str]:
    have = {s for a in parser._actions for s in a.option_strings}  # noqa: SLF001
    return [f for f in flags if f not in have]


def test_every_subcommand_has_json_and_quiet():
    """Every sub-command of the real parser registers --json and --quiet (so one added after this
    test, such as `report`, is held to the conventions too)."""
    commands = _subcommands(build_parser())
    assert len(commands) >= 10, sorted(commands)
    missing = {name: m for name, p in commands.items() if (m := _missing(p))}
    assert missing == {}


def test_the_walk_above_finds_a_command_without_the_flags():
    """Control for the test above: a sub-command registered without --quiet is reported."""
    parser = argparse.ArgumentParser(prog="x")
    sub = parser.add_subparsers()
    p = sub.add_parser("bare")
    p.add_argument("--json", action="store_true")
    assert _missing(_subcommands(parser)["bare"]) == ["--quiet"]


def test_help_texts_show_a_literal_percent():
    """No help text of any command shows '%%' (argparse expands '%' only in argument help, not in
    descriptions); trim-and-linearize's says '1 %' of the error estimate."""
    commands = _subcommands(build_parser())
    doubled = [name for name, p in commands.items() if "%%" in p.format_help()]
    assert doubled == []
    assert "passes 1 % of their size" in " ".join(commands["trim-and-linearize"].format_help().split())


def test_version_names_jsbsim():
    """`jsblin --version` prints jsblin's version and the installed jsbsim's, exit 0."""
    import jsbsim

    import jsblin

    proc = subprocess.run([sys.executable, "-m", "jsblin", "--version"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"jsblin {jsblin.__version__} (JSBSim {jsbsim.__version__})"
    assert proc.stderr == ""


# -- the progress line ------------------------------------------------------------------


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_draws_one_line_and_erases_it():
    """An enabled Progress rewrites one line ('\\r' ... erase-to-end) and erases it on close; the last
    step is drawn even inside the redraw interval; a disabled one writes nothing."""
    out = _Terminal()
    with Progress("job", enabled=True, stream=out, min_interval_s=3600.0) as bar:
        bar.update(0, 4, "first")
        bar.update(1, 4, "skipped: inside the interval")
        bar.update(4, 4, "last")
    text = out.getvalue()
    assert text.count("\r") == 3  # two draws and the erase
    assert "job [------------------------] 0/4 first" in text and "0/4" in text and "4/4 last" in text
    assert "skipped" not in text
    assert text.endswith("\r\x1b[K")
    off = io.StringIO()
    with Progress("job", enabled=False, stream=off) as bar:
        bar.update(1, 2)
    assert off.getvalue() == ""


@pytest.mark.parametrize("terminal, quiet, force, shown", [
    (True, False, False, True), (False, False, False, False), (True, True, False, False),
    (False, False, True, True), (False, True, True, False)])
def test_progress_is_shown_on_a_terminal_only(monkeypatch, terminal, quiet, force, shown):
    """`_common.progress` draws when stderr is a terminal (or forced, sweep's --progress), never with
    --quiet."""
    monkeypatch.setattr(sys, "stderr", _Terminal() if terminal else io.StringIO())
    bar = progress(argparse.Namespace(quiet=quiet), "x", force=force)
    assert bar.enabled is shown
    bar.update(1, 1)
    bar.close()
    assert ("\r" in sys.stderr.getvalue()) is shown


def test_compare_draws_progress_on_a_terminal(tmp_path):
    """`jsblin compare` with stderr on a pseudo-terminal draws '[k/18] condition ...' lines and erases
    them; stdout (a pipe) holds the table alone."""
    leader, follower = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "jsblin", "compare", "737", "--reference", "boeing",
                             "--points", "3"], stdout=subprocess.PIPE, stderr=follower, env=dict(os.environ))
    os.close(follower)
    err = b""
    while True:
        ready, _, _ = select.select([leader], [], [], 120)
        if not ready:
            proc.kill()
            pytest.fail("compare wrote nothing on the terminal for 120 s")
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # the terminal closed: the command ended
            break
        if not chunk:
            break
        err += chunk
    out, _ = proc.communicate(timeout=120)
    os.close(leader)
    assert proc.returncode == 0, err
    text = err.decode()
    draws = re.findall(r"\rcompare 737 \[[#-]{24}\] (\d+)/18 condition [IVX]+ c\.g\. 0\.[13]0\x1b\[K", text)
    assert draws and draws[0] == "0", text
    assert text.endswith("\r\x1b[K")  # erased at the end
    assert b"\r" not in out and b"condition" in out


# -- --json, stderr, --quiet on every command -------------------------------------------

_VI = ["--condition", "VI"]


def _run(argv, cwd):
    proc = subprocess.run([sys.executable, "-m", "jsblin", *map(str, argv)], capture_output=True, text=True,
                          timeout=300, cwd=cwd, env=dict(os.environ))
    return proc.returncode, proc.stdout, proc.stderr


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    """A linear_model.json of the 737 at condition VI (3-point), for `jsblin modes`."""
    out = tmp_path_factory.mktemp("model")
    status, _, err = _run(["trim-and-linearize", "737", *_VI, "--points", "3", "-o", out, "--quiet"], out)
    assert status == 0, err
    return out / "linear_model.json"


# command: (argv after the command, file -o writes holding the same document or None,
#           a key of the document and its value)
_CASES = {
    "conditions": (["737"], None, ("name", "737")),
    "trim": (["737", *_VI], None, ("aircraft", "737")),
    "trim-and-linearize": (["737", *_VI, "--points", "3", "-o", "{out}"], "linear_model.json", ("aircraft", "737")),
    "modes": (["{model}"], None, ("trim_speed_source", "x0")),
    "compare": (["737", "--reference", "boeing", "--points", "3"], None, ("reference", "boeing")),
    "response": (["737", *_VI, "--input", "elevator:doublet:0.5deg:2s", "--duration", "3", "--states", "q,theta",
                  "-o", "{out}"], None, ("states", ["q", "theta"])),
    "validate": (["737", *_VI, "--duration", "3", "-o", "{out}"], "validation.json", ("aircraft", "737")),
    "sweep": (["737", "--conditions", "VI,VII", "--points", "3", "--workers", "0", "--no-figure", "-o", "{out}"], None,
              ("total", 2)),
    "root-locus": (["twinjet-fighter", "--param", "Clb", "-o", "{out}"], "root_locus.json",
                   ("aircraft", "twinjet-fighter")),
    "stability-map": (["twinjet-fighter", "--params", "Cnb,Clb", "-o", "{out}"], "stability_map.json",
                      ("aircraft", "twinjet-fighter")),
    "stability-map 737": (["737", *_VI, "--params", "Cnb,Clb", "--verify", "0", "--lines", "damping", "-o",
                           "{out}"], "stability_map.json", ("fcs", "off")),
    "report": (["737", *_VI, "--points", "3", "--no-validate", "-o", "{out}"], None, ("validation", None)),
}


def _argv(case, tmp_path, model_file):
    args, _, _ = _CASES[case]
    out = tmp_path / "out"
    return [case.split()[0], *(str(a).format(out=out, model=model_file) for a in args)], out


def test_every_command_is_covered_below():
    """The cases below run every sub-command of the parser: a command added later needs a fast case
    in _CASES, so its --json is held to the same checks."""
    covered, commands = {c.split()[0] for c in _CASES}, set(_subcommands(build_parser()))
    assert commands - covered == set(), f"add a fast case to _CASES for {sorted(commands - covered)}"
    assert covered - commands == set()


@pytest.mark.parametrize("case", list(_CASES))
def test_json_is_one_document_and_stderr_has_no_carriage_return(case, tmp_path, model_file):
    """`--json` prints exactly one JSON document on stdout (strict JSON: no NaN), the same one that
    -o writes where it writes one; stderr, redirected, holds no '\\r' and no escape, and the 'wrote'
    line naming files that exist."""
    argv, out = _argv(case, tmp_path, model_file)
    status, stdout, stderr = _run([*argv, "--json"], tmp_path)
    assert status == 0, stderr
    doc = json.loads(stdout, parse_constant=lambda c: pytest.fail(f"{c} in the JSON document"))
    assert isinstance(doc, dict)
    key, value = _CASES[case][2]
    assert key in doc and (value is None or doc[key] == value), (key, doc.get(key))
    if case == "trim":
        assert doc["condition"]["id"] == "VI" and doc["trim"]["converged"] is True
    assert "\r" not in stderr and "\x1b" not in stderr
    assert "wrote" not in stdout
    wrote = [ln for ln in stderr.splitlines() if ln.startswith("wrote ")]
    if "-o" in argv:
        assert len(wrote) == 1, stderr
        paths = wrote[0][len("wrote "):].split(", ")
        assert paths and all(os.path.isfile(p) and p.startswith(str(out)) for p in paths), paths
    else:
        assert wrote == []
    same = _CASES[case][1]
    if same is not None:
        assert json.loads((out / same).read_text(encoding="utf-8")) == doc


@pytest.mark.parametrize("case", ["trim-and-linearize V", "sweep"])
def test_quiet_leaves_stderr_empty(case, tmp_path, model_file):
    """With --quiet a command that otherwise writes warnings and a 'wrote' line on stderr (checked
    first, so the test cannot pass on a silent command) writes nothing there; stdout keeps the result.
    trim-and-linearize at condition V warns of the 737's kinks at beta = 0 (README)."""
    if case == "trim-and-linearize V":
        argv, out = ["trim-and-linearize", "737", "--condition", "V", "--points", "3", "-o", tmp_path / "o"], None
    else:
        argv, _ = _argv(case, tmp_path, model_file)
    status, stdout, stderr = _run(argv, tmp_path)
    assert status == 0, stderr
    assert "wrote " in stderr
    if case == "trim-and-linearize V":
        assert "warning: A[u_dot, v]: kink at the trim" in stderr
    status, quiet_out, quiet_err = _run([*argv, "--quiet"], tmp_path)
    assert status == 0
    assert quiet_err == ""
    assert quiet_out.strip() and "wrote" not in quiet_out


def test_quiet_keeps_errors(tmp_path):
    """--quiet does not silence an error: one line on stderr, exit 2."""
    status, stdout, stderr = _run(["trim", "737", "--condition", "X", "--quiet"], tmp_path)
    assert status == 2 and stdout == ""
    assert stderr.count("\n") == 1 and "'X'" in stderr and stderr.startswith("jsblin trim: error:")


@pytest.mark.parametrize("argv, files", [
    (["trim-and-linearize", "737", *_VI, "--points", "3"], ["linear_model.json", "s_plane.png"]),
    (["sweep", "737", "--conditions", "VI", "--points", "3", "--workers", "0", "--no-figure"],
     ["summary.csv", "summary.txt", "models.npz", "models.mat"]),  # the stacked models (jsblin.schedule)
])
def test_wrote_goes_to_stderr_in_text_mode(argv, files, tmp_path):
    """Without --json too, the 'wrote' line is on stderr and stdout holds the table alone."""
    out = tmp_path / "o"
    status, stdout, stderr = _run([*argv, "-o", out], tmp_path)
    assert status == 0, stderr
    assert "wrote" not in stdout and stdout.strip()
    assert stderr.splitlines()[-1] == "wrote " + ", ".join(str(out / f) for f in files)


def test_progress_write_prints_above_the_line():
    """Progress.write prints a log line whether or not the progress line is drawn: plainly when it
    is not (a redirected stderr: no carriage return), above the redrawn line when it is."""
    plain = io.StringIO()
    with Progress("s", enabled=False, stream=plain) as bar:
        bar.update(0, 2)
        bar.write("[1/2] a: pass")
    assert plain.getvalue() == "[1/2] a: pass\n"
    term = _Terminal()
    with Progress("s", enabled=True, stream=term) as bar:
        bar.update(0, 2)
        bar.write("[1/2] a: pass")
    lines = term.getvalue().split("\n")
    assert lines[0].endswith("[1/2] a: pass") and lines[1] == "\rs [------------------------] 0/2\x1b[K\r\x1b[K"
