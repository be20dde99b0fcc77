"""One call from Python (issue 15 item 3): the README's example runs as written, jsblin.trim takes
an aircraft name or a session, bad keywords are one-line errors, and results print as the CLI's
tables and render as HTML."""

import re
from pathlib import Path

import numpy as np
import pytest

import jsblin
from jsblin.errors import UsageError

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs(jsblin_cache):
    """The first code block of the README's "From Python" section, executed as written; its model
    equals the library pipeline's (same trim, A bit for bit)."""
    text = README.read_text(encoding="utf-8")
    code = re.search(r"## From Python\n\n```python\n(.*?)```", text, re.S).group(1)
    scope: dict = {}
    exec(compile(code, str(README), "exec"), scope)
    model = scope["model"]
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("737")
    session = Session(config, root, named_condition(config, "VI"), "off")
    ref = linearize(session, trim(session))
    assert np.array_equal(model.A, ref.A) and np.array_equal(model.C, ref.C)
    assert scope["sys"].output_units["nz"] == "g"


def test_trim_takes_a_name_or_a_session(trimmed):
    """jsblin.trim("737", condition="VI", fcs="off") and jsblin.trim(session) give the same trim
    state (bit for bit: same evaluations from a fresh session); submodule imports do not shadow it."""
    import importlib

    importlib.import_module("jsblin.trim")  # the submodule import that used to replace the function

    tp = jsblin.trim("737", condition="VI", fcs="off")
    session, ref = trimmed("737", condition="VI", fcs="off")
    assert callable(jsblin.trim) and np.array_equal(tp.x, ref.x)


def test_bad_keywords_are_one_line_errors():
    """A named condition with explicit values, and an unknown steady-flight keyword."""
    with pytest.raises(UsageError, match="condition cannot be combined with mach"):
        jsblin.trim_and_linearize("737", condition="VI", mach=0.7)
    with pytest.raises(UsageError, match="unknown steady-flight parameter 'climb_rate_m_s'"):
        jsblin.trim("737", condition="VI", climb_rate_m_s=3.0)


def test_steady_flight_keywords_are_the_clis(run_cli):
    """jsblin.trim(..., bank_deg=30) is `jsblin trim ... --bank-deg 30`: the same trim state (exact)."""
    import json

    tp = jsblin.trim("737", condition="VI", fcs="off", bank_deg=30.0)
    status, out, err = run_cli(["trim", "737", "--condition", "VI", "--fcs", "off", "--bank-deg", "30", "--json"])
    assert status == 0, err
    states = json.loads(out)["trim"]["states"]
    assert [states[n] for n in tp.state_names] == tp.x.tolist()
    assert tp.x[tp.state_names.index("phi")] == pytest.approx(np.radians(30.0), abs=1e-9)


def test_results_print_as_tables_and_render_html(trimmed):
    """str() is the CLI's text (format_trim, format_mode_table); _repr_html_ holds the same
    numbers in <table> elements."""
    from jsblin.linearize import linearize
    from jsblin.modes import format_mode_table
    from jsblin.trim import format_trim

    session, tp = trimmed("737", condition="VI", fcs="off")
    model = linearize(session, tp)
    table = jsblin.modes(model)
    assert str(tp) == format_trim(tp) and str(table) == format_mode_table(table)
    for obj, number in ((tp, f"{tp.x[0]:.6g}"), (table, "2.425"), (model, f"{model.A[0, 0]:.6g}")):
        html = obj._repr_html_()
        assert html.count("<table>") >= 1 and number in html
    assert "A:" in str(model) and "C:" in str(model) and "nz [g]" in str(model)


def test_validate_is_the_pipeline(jsblin_cache):
    """jsblin.validate("737", condition="VI", fcs="off", duration_s=4) gives the mismatch table of
    the library pipeline (open_session, trim, linearize, validation_session, validate) run alike:
    the same normalized RMS per axis and state (exact: fresh sessions, same evaluations)."""
    from jsblin.api import open_session
    from jsblin.linearize import linearize
    from jsblin.trim import trim
    from jsblin.validate import validate, validation_session

    got = jsblin.validate("737", condition="VI", fcs="off", duration_s=4.0)
    session = open_session("737", condition="VI", fcs="off")
    tp = trim(session)
    model = linearize(session, tp)
    flight, flight_tp, step = validation_session(session, tp, model, duration_s=4.0)
    ref = validate(flight, flight_tp, model, duration_s=4.0, step=step)
    table = lambda v: [(a.plan.axis, [m.normalized_rms for m in a.mismatch]) for a in v.axes]  # noqa: E731
    assert table(got) == table(ref) and got.verdict == ref.verdict
    assert "<table>" in got._repr_html_() and str(got).endswith(f"verdict: {got.verdict}")
