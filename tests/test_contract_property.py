"""The CLI contract under mutation (hypothesis): exit 0 with a valid result, or exit 1/2 with one line.

Source: issue 16 item 6 ("a property test that mutates the 737's aircraft file and the
command-line numbers and asserts the contract: exit 0 with a valid result, or exit 1/2
with one line; never a traceback, never a partial file") and README ("Bad input gets one
line on stderr ... and no output file").

Bounded to a few seconds: the aircraft-file mutations run ``jsblin conditions`` (no
JSBSim model is loaded); the command-line numbers run ``trim-and-linearize`` on the 737
at condition VI, few examples, derandomized so a run is reproducible.
"""

from __future__ import annotations

import json
import math
import re

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from jsblin.aircraft import aircraft_file, load_config, named_condition

_SHIPPED = aircraft_file("737").read_text(encoding="utf-8")
_LINES = _SHIPPED.splitlines(keepends=True)
# Every `key = value` line of the file (values of tables and arrays of tables alike).
_ASSIGNMENTS = [i for i, line in enumerate(_LINES) if re.match(r"^[A-Za-z_\"][^=]*=\s*\S", line)]
_LITERALS = ["nan", "inf", "-inf", "-1", "0", "-0.0", "1e300", "-508432.0", '"12.31"', '"x"', '""', "true",
             "[]", '["zero", 1]', "{}", "0.5", "5.0", "-30000", "12"]


def _contract(status, out: str, err: str) -> None:
    assert "Traceback" not in err and "Traceback" not in out, err
    if status == 0:
        return
    assert status in (1, 2), (status, err)
    assert err.count("\n") == 1 and err.startswith("jsblin "), err


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@example(line=_ASSIGNMENTS[0], literal=None)  # the name removed: refused
@given(line=st.sampled_from(_ASSIGNMENTS), literal=st.sampled_from(_LITERALS + [None]))
def test_mutated_aircraft_file_keeps_the_contract(tmp_path_factory, run_cli, monkeypatch, line, literal):
    """One `key = value` line of the 737's aircraft.toml replaced by another literal (or removed):
    `jsblin conditions 737` exits 0 and every named condition is then buildable, or exits 2 with one
    line naming the file."""
    folder = tmp_path_factory.mktemp("mutant") / "737"
    folder.mkdir()
    lines = list(_LINES)
    if literal is None:
        lines[line] = ""
    else:
        key = lines[line].split("=", 1)[0]
        lines[line] = f"{key}= {literal}\n"
    path = folder / "aircraft.toml"
    path.write_text("".join(lines), encoding="utf-8")
    monkeypatch.setenv("JSBLIN_AIRCRAFT_PATH", str(folder.parent))
    status, out, err = run_cli(["conditions", "737"])
    _contract(status, out, err)
    if status == 0:
        config = load_config("737")
        for cid in config.condition_ids():
            for cg in ("fwd", "aft"):
                cond = named_condition(config, cid, cg=cg)
                assert math.isfinite(cond.weight_kg) and cond.weight_kg > 0
                assert 0.0 <= cond.cg_mac <= 1.0 and 0.0 < (cond.mach or cond.table_mach) < 5.0
    else:
        assert status == 2 and str(path) in err, err


_NUMBER_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32).map(repr),
    st.sampled_from(["", " ", "x", "1e999", "-0", "0x10", "1,2"]),
)


@settings(max_examples=12, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@example(flag="--cg", value="0.2")  # both outcomes always run: a whole result ...
@example(flag="--step-scale", value="nan")  # ... and a refusal
@given(flag=st.sampled_from(["--step-scale", "--cg", "--points", "--altitude-ft", "--mach"]),
       value=st.one_of(_NUMBER_TEXT, st.sampled_from(["0.5", "0.2", "3", "7", "20000", "0.6"])))
def test_mutated_command_line_number_keeps_the_contract(tmp_path_factory, run_cli, flag, value):
    """trim-and-linearize with one number replaced: exit 0 with a whole linear_model.json (A n x n and finite),
    or exit 1/2 with one line and no file at all under -o."""
    out_dir = tmp_path_factory.mktemp("run") / "out"
    explicit = flag in ("--altitude-ft", "--mach")
    argv = ["trim-and-linearize", "737"]
    argv += (["--altitude-ft", "20000", "--mach", "0.6"] if explicit else ["--condition", "VI"])
    if explicit:
        argv[argv.index(flag) + 1] = value
    else:
        argv += [flag, value]
    status, out, err = run_cli(argv + ["-o", out_dir])
    _contract(status, out, err)
    if status == 0:
        doc = json.loads((out_dir / "linear_model.json").read_text(encoding="utf-8"))
        n = len(doc["states"])
        assert len(doc["A"]) == n and all(len(r) == n and all(v is not None for v in r) for r in doc["A"])
    else:
        assert not out_dir.exists() or not any(out_dir.iterdir())
