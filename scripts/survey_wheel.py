"""Survey: trim, linearize and validate every airplane of the JSBSim wheel.

For every ``<root>/aircraft/NAME/NAME.xml`` (the wheel's by default) this finds a
condition inside the aircraft's envelope, trims it level, linearizes it (5-point, body
axes) and runs :func:`jsblin.validate.validate` (small doublets on elevator, aileron and
rudder and a throttle step, 15 s each at 120 Hz), then prints one aligned table: the
aircraft, the condition taken, the trim result (or the one-line reason it failed), the
worst judged normalized RMS mismatch and verdict per axis, the overall verdict and the
time. Below the table, the reasons of every axis that did not pass. It is how the next
class of problem shows up.

The condition comes from the model's own weight and wing area: the calibrated airspeed
at which the aircraft flies at a lift coefficient C_L (q = W / (S C_L), with the
sea-level density, since calibrated and equivalent airspeed agree at these speeds). The
ladder tries C_L = 0.5 at 5000 ft (a cruise lift coefficient), then 0.7 and 0.35 there,
0.5 at 10000 ft, 0.7 at 2000 ft, 0.5 at 20000 ft, then 1.0 at 1000 ft (slow flight), and
takes the first that trims level (a rung faster than one that ran out of thrust is skipped); the table says which (``5000 ft 232 kt (CL 0.5)``) and
the kind of steady flight (``level``; ``glide`` for gliders and airplanes whose engines give no
thrust, flown on the same ladder once jsblin has the steady glide: see ``_glide_condition``,
the one hook to connect). A stall
speed is not in a JSBSim file as a number, but the lift coefficients stay below the
C_L,max of any airplane (about 1.2 to 1.6 clean).

Not every model of the wheel is an airplane: airships and balloons (``<buoyant_forces>``),
rotorcraft (a rotor in the propulsion), and objects without a wing (balls, a bomb, a
quadcopter, the blank template) and launch vehicles (no aerodynamic pitching moment) are listed
as not airplanes and not flown; gliders (no engine) go to the glide ladder only.

Each aircraft runs in its own subprocess with a timeout (a JSBSim model can crash or
hang), so one bad model costs only its own row. Progress goes to stderr.

Usage::

    python scripts/survey_wheel.py [--root DIR] [--aircraft A,B,...] [--jobs N]
                                   [--timeout S] [--csv FILE] [--json FILE] [--with KIND[,KIND...]]

``--with engines`` flies every model with the engines' own states (turbine N2, piston
propellers' RPM; :mod:`jsblin.engine_states`); a model that has none of them gets its row
with the reason.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from jsblin.cli._progress import Progress, is_terminal

# (altitude ft, lift coefficient): the ladder of conditions, first that trims level wins
_LADDER = ((5000.0, 0.5), (5000.0, 0.7), (5000.0, 0.35), (10000.0, 0.5), (2000.0, 0.7), (20000.0, 0.5),
           (1000.0, 1.0))
_RHO0_SLUG_FT3 = 0.0023769
_FPS_PER_KT = 1.6878099
_MIN_WING_FT2 = 5.0
_AXES = ("elevator", "aileron", "rudder", "throttle")


# ---------------------------------------------------------------- classification (parent)


def _classify(xml: Path) -> str:
    """Why a model is not an airplane jsblin can trim (empty when it is one)."""
    try:
        top = ET.parse(xml).getroot()
    except ET.ParseError as exc:
        return f"not valid XML ({exc})"
    if top.find("buoyant_forces") is not None:
        return "not an airplane: an airship or balloon (buoyant forces)"
    text = xml.read_text(encoding="utf-8", errors="replace").lower()
    if "<rotor" in text or "rotor" in " ".join(t.get("file", "").lower() for t in top.iter("thruster")):
        return "not an airplane: a rotorcraft"
    area = top.find("metrics/wingarea")
    try:
        area_ft2 = float(area.text) * (10.7639 if (area.get("unit") or "FT2").upper() == "M2" else 1.0)
    except (AttributeError, TypeError, ValueError):
        area_ft2 = 0.0
    if area_ft2 < _MIN_WING_FT2:
        return f"not an airplane: no wing (wing area {area_ft2:g} ft^2)"
    aero = top.find("aerodynamics")  # (a model may keep its aerodynamics in another file: not read)
    if aero is not None and aero.get("file") is None and aero.findall("axis") \
            and aero.find("axis[@name='PITCH']") is None:
        return "not an airplane: no aerodynamic pitching moment (no PITCH axis: a launch vehicle steered by its engines)"
    return ""


def _is_glider(xml: Path) -> bool:
    """No engine: flown on the glide ladder only."""
    prop = ET.parse(xml).getroot().find("propulsion")
    return prop is None or not prop.findall("engine")


# ---------------------------------------------------------------- the glide hook


def _glide_condition(config, alt_ft: float, vc_kt: float):
    """The condition of a steady unpowered glide at ``alt_ft`` and ``vc_kt`` (issue 13 item 2's
    ``--glide``: throttle at idle or engines off, flight-path angle solved), or None where jsblin
    has no glide (``jsblin.steady`` absent)."""
    try:
        from jsblin.steady import steady_flight
    except ImportError:
        return None
    from jsblin.conditions import explicit_condition

    return explicit_condition(config.name, altitude_ft=alt_ft, vc_kt=round(vc_kt), mach=None,
                              gamma_deg=None).with_steady(steady_flight(glide=True))


def _models(root: Path) -> list[str]:
    return sorted(p.parent.name for p in (root / "aircraft").glob("*/*.xml") if p.stem == p.parent.name)


# ---------------------------------------------------------------- one aircraft (child)


def _one(name: str, root: str | None, with_states: tuple[str, ...] = (), fcs: str | None = None,
         check: bool = True) -> dict:
    """Find a condition, trim, linearize and validate ``name``: the survey row as a dict."""
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.validate import validate, validation_session

    t0 = time.perf_counter()
    row: dict = {"aircraft": name, "condition": "", "trim": "", "verdict": "", "axes": {}, "reasons": []}
    config, jroot = resolve_config(name, root)
    first = explicit_condition(config.name, altitude_ft=_LADDER[0][0], vc_kt=100.0, mach=None, gamma_deg=None)
    session = Session(config, jroot, first, fcs or config.default_fcs, with_states=with_states)
    weight_lb = session.get_property("inertia/weight-lbs")
    wing_ft2 = session.get_property("metrics/Sw-sqft")
    tried: list[str] = []
    glider = _is_glider(Path(jroot) / "aircraft" / config.jsbsim_model / f"{config.jsbsim_model}.xml")
    tp, label, kind = (None, "", "") if glider else _ladder(session, config, weight_lb, wing_ft2, "level", tried)
    unpowered = glider or any("the same thrust" in t for t in tried)
    if tp is None and unpowered:
        tp, label, kind = _ladder(session, config, weight_lb, wing_ft2, "glide", tried)
    row["tried"] = tried
    if tp is None:
        if unpowered and _glide_condition(config, 5000.0, 100.0) is None:
            why = ("a glider (no engine)" if glider else "its engines give no thrust") + \
                  ": needs the steady glide (--glide), which this jsblin has not"
            row["trim"] = why + ("" if glider else "; level: " + tried[-1])
        else:
            row["trim"] = "no trim on the ladder; " + (tried[-1] if tried else "no condition tried")
        row["verdict"] = "not trimmed"
        row["time_s"] = time.perf_counter() - t0
        return row
    row["condition"], row["kind"] = label, kind
    row["trim"] = f"{kind}, alpha {tp.alpha_deg:.2f} deg" + (f", gamma {tp.gamma_deg:.2f} deg" if kind != "level" else "")
    model = linearize(session, tp)
    row["inputs"] = [f"{n} [{u}]" for n, u in zip(model.inputs, model.input_units)]
    if not check:
        row["verdict"] = "linearized"
        row["time_s"] = time.perf_counter() - t0
        return row
    session, tp, step = validation_session(session, tp, model, strict=True)
    result = validate(session, tp, model, step=step)
    row["verdict"] = result.verdict
    row["step"] = {"dt_s": step.dt_s, "n_steps": step.n_steps, "capped": step.capped, "message": step.message}
    for a in result.axes:
        row["axes"][a.plan.axis] = {"verdict": a.verdict, "worst_state": a.worst_state,
                                    "worst_normalized_rms": (a.worst_normalized_rms
                                                             if math.isfinite(a.worst_normalized_rms) else None),
                                    "input": a.plan.spec,
                                    "normalized_rms": {s: (a.normalized_rms(s) if math.isfinite(a.normalized_rms(s))
                                                           else None) for s in a.plan.states}}
        row["reasons"] += [f"{a.plan.axis}: {r}" for r in a.reasons]
    row["fastest_mode_per_s"] = result.fastest_mode_per_s
    row["time_s"] = time.perf_counter() - t0
    return row


def _ladder(session, config, weight_lb: float, wing_ft2: float, kind: str, tried: list[str]):
    """The first condition of the ladder that trims as ``kind`` (``"level"`` or ``"glide"``):
    ``(trim point, label, kind)``, or ``(None, "", "")``; every rung tried is appended to ``tried``."""
    from jsblin.conditions import explicit_condition, vc_kt_to_mach
    from jsblin.errors import JsblinError
    from jsblin.trim import trim

    too_fast_kt = math.inf  # a trim short of thrust at this CAS rules out faster ones
    for alt_ft, cl in _LADDER:
        q_psf = weight_lb / (wing_ft2 * cl)
        vc_kt = math.sqrt(2.0 * q_psf / _RHO0_SLUG_FT3) / _FPS_PER_KT
        label = f"{alt_ft:g} ft {vc_kt:.0f} kt (CL {cl:g})"
        if vc_kt_to_mach(vc_kt, alt_ft * 0.3048) > 0.9:
            tried.append(f"{label}: above Mach 0.9")
            continue
        if vc_kt >= too_fast_kt:
            tried.append(f"{label}: not tried (short of thrust at {too_fast_kt:.0f} kt)")
            continue
        if kind == "glide":
            cond = _glide_condition(config, alt_ft, vc_kt)
            if cond is None:
                return None, "", ""
        else:
            cond = explicit_condition(config.name, altitude_ft=alt_ft, vc_kt=round(vc_kt), mach=None, gamma_deg=None)
        try:
            session.retarget(cond)
            point = trim(session, strict=True)
        except JsblinError as exc:
            message = str(exc).splitlines()[0]
            tried.append(f"{label} ({kind}): {message}")
            if "more thrust than the engines give" in message or "at its limit: throttle" in message:
                too_fast_kt = min(too_fast_kt, vc_kt)
            continue
        if point.converged and (point.how == "level" if kind == "level" else point.how != "level"):
            return point, label, kind
        tried.append(f"{label} ({kind}): {point.how}")
    return None, "", ""


def _child(name: str, root: str | None, out: str, with_states: tuple[str, ...] = (), fcs: str | None = None,
           check: bool = True) -> int:
    try:
        row = _one(name, root, with_states, fcs, check)
    except Exception as exc:  # the row says what broke; the survey goes on
        first = (str(exc).splitlines() or [""])[0]
        row = {"aircraft": name, "condition": "", "trim": f"error: {type(exc).__name__}: {first}"[:200],
               "verdict": "error", "axes": {}, "reasons": []}
    with open(out, "w", encoding="utf-8") as fh:
        json.dump(row, fh)
    return 0


# ---------------------------------------------------------------- the survey (parent)


def _run_one(name: str, root: str | None, timeout_s: float, with_text: str = "",
             extra: tuple[str, ...] = ()) -> dict:
    fd, out = tempfile.mkstemp(prefix=f"survey-{name}-", suffix=".json")
    os.close(fd)
    t0 = time.perf_counter()
    cmd = [sys.executable, os.path.abspath(__file__), "--one", name, "--result", out]
    if root:
        cmd += ["--root", root]
    if with_text:
        cmd += ["--with", with_text]
    cmd += list(extra)
    try:
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout_s)
        try:
            with open(out, encoding="utf-8") as fh:
                row = json.load(fh)
        except (OSError, ValueError):
            tail = [ln for ln in proc.stderr.decode("utf-8", "replace").splitlines() if ln.strip()]
            row = {"aircraft": name, "condition": "", "verdict": "error", "axes": {}, "reasons": [],
                   "trim": f"crashed (exit {proc.returncode}): {tail[-1][:160] if tail else 'no message'}"}
    except subprocess.TimeoutExpired:
        row = {"aircraft": name, "condition": "", "verdict": "error", "axes": {}, "reasons": [],
               "trim": f"timed out after {timeout_s:g} s"}
    finally:
        try:
            os.unlink(out)
        except FileNotFoundError:
            pass
    row["time_s"] = time.perf_counter() - t0
    return row


def _cell(axis: dict | None) -> str:
    if not axis:
        return "-"
    v = axis.get("worst_normalized_rms")
    short = {"pass": "pass", "fail": "FAIL", "not linearizable": "not lin.", "not flown": "not flown"}
    if v is None:
        return short.get(axis["verdict"], axis["verdict"])
    figure = f"{100 * v:.2f} %" if v < 10.0 else "> 1000 %"
    return f"{axis['worst_state']} {figure} {short.get(axis['verdict'], axis['verdict'])}"


def _short(text: str, width: int = 64) -> str:
    return text if len(text) <= width else text[:width - 3].rstrip() + "..."


def _table(rows: list[dict]) -> str:
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from jsblin._text import format_table

    head = ["aircraft", "condition", "kind", "trim"] + list(_AXES) + ["verdict", "step", "time"]
    body = [[r["aircraft"], r.get("condition") or "-", r.get("kind") or "-", _short(r.get("trim") or "-")]
            + [_cell(r.get("axes", {}).get(a)) for a in _AXES]
            + [r.get("verdict", ""), _step_cell(r.get("step")), f"{r.get('time_s', float('nan')):.1f} s"]
            for r in rows]
    return format_table(head, body, "llll" + "l" * len(_AXES) + "llr")


def _step_cell(step: dict | None) -> str:
    """The step the validation flew, ``1/1920 s``, marked ``(cap)`` where the step cap binds."""
    if not step:
        return "-"
    return f"1/{1.0 / step['dt_s']:.0f} s" + (" (cap)" if step.get("capped") else "")


def _csv(rows: list[dict]) -> str:
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf)
    head = ["aircraft", "condition", "kind", "trim", "verdict", "time_s", "dt_s", "step_capped"]
    for a in _AXES:
        head += [f"{a}_verdict", f"{a}_worst_state", f"{a}_normalized_rms"]
    head += ["reasons"]
    w.writerow(head)
    for r in rows:
        step = r.get("step") or {}
        cells = [r["aircraft"], r.get("condition", ""), r.get("kind", ""), r.get("trim", ""), r.get("verdict", ""),
                 f"{r.get('time_s', float('nan')):.3f}", f"{step['dt_s']:.6g}" if step else "",
                 str(step.get("capped", "")).lower()]
        for a in _AXES:
            ax = r.get("axes", {}).get(a) or {}
            v = ax.get("worst_normalized_rms")
            cells += [ax.get("verdict", ""), ax.get("worst_state", ""), "" if v is None else f"{v:.6g}"]
        cells.append(" | ".join(r.get("reasons", [])))
        w.writerow(cells)
    return buf.getvalue()


def _write(path: str, text: str) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from jsblin._io import write_text_atomic

    write_text_atomic(path, text)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", help="JSBSim root (default: the jsbsim wheel's)")
    ap.add_argument("--aircraft", help="comma-separated subset of the models")
    ap.add_argument("--jobs", type=int, default=1, help="aircraft run at once (default 1)")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per aircraft (default 300)")
    ap.add_argument("--csv", metavar="FILE", help="write the table as CSV")
    ap.add_argument("--json", metavar="FILE", help="write every row (with the reasons and conditions tried) as JSON")
    ap.add_argument("--with", dest="with_states", default="", metavar="KIND[,KIND...]",
                    help="extra states of every model, as the commands' --with (altitude, engines); a model "
                         "without such a state is reported with the reason")
    ap.add_argument("--fcs", choices=("on", "off"), help="--fcs for every aircraft (default: each one's default)")
    ap.add_argument("--no-validate", action="store_true", help="trim and linearize only")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--result", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    from jsblin.errors import JsblinError
    from jsblin.extra_states import parse_with

    try:
        with_states = parse_with(args.with_states)
    except JsblinError as exc:
        ap.error(f"--with: {exc}")
    if args.one:
        return _child(args.one, args.root, args.result, with_states, args.fcs, not args.no_validate)
    if args.jobs < 1 or not args.timeout > 0:
        ap.error("--jobs must be >= 1 and --timeout > 0")
    if args.root:
        root = Path(args.root)
    else:
        import jsbsim

        root = Path(jsbsim.get_default_root_dir())
    names = _models(root)
    if args.aircraft:
        asked = [a.strip() for a in args.aircraft.split(",") if a.strip()]
        unknown = [a for a in asked if a not in names]
        if unknown:
            ap.error(f"no such model under {root / 'aircraft'}: {', '.join(unknown)}")
        names = asked
    todo, rows = [], {}
    for name in names:
        why = _classify(root / "aircraft" / name / f"{name}.xml")
        if why:
            rows[name] = {"aircraft": name, "condition": "-", "trim": why,
                          "verdict": "not an airplane" if why.startswith("not an airplane") else "not trimmed",
                          "axes": {}, "reasons": [], "time_s": 0.0}
        else:
            todo.append(name)
    print(f"survey: {len(todo)} airplanes to fly of {len(names)} models under {root / 'aircraft'}", file=sys.stderr)
    t0 = time.perf_counter()
    done = 0

    def work(name: str) -> dict:
        return _run_one(name, args.root, args.timeout, ",".join(with_states),
                        (("--fcs", args.fcs) if args.fcs else ()) + (("--no-validate",) if args.no_validate else ()))

    # jsblin's one progress line: drawn on a terminal only, so a redirected log holds the result
    # lines alone, without carriage returns
    bar = Progress("survey", enabled=is_terminal(sys.stderr))
    with ThreadPoolExecutor(max_workers=args.jobs) as pool, bar:
        bar.update(0, len(todo))
        for row in pool.map(work, todo):
            done += 1
            rows[row["aircraft"]] = row
            bar.write(f"[{done}/{len(todo)}] {row['aircraft']}: {row.get('verdict')} ({row.get('time_s', 0):.1f} s, "
                      f"{time.perf_counter() - t0:.0f} s total)")
            bar.update(done, len(todo), f"{time.perf_counter() - t0:.0f} s")
    ordered = [rows[n] for n in names]
    print(_table(ordered))
    print()
    for r in ordered:
        if len(r.get("trim") or "") > 64:
            print(f"{r['aircraft']}: trim: {r['trim']}")
        for reason in r.get("reasons", []):
            print(f"{r['aircraft']}: {reason}")
    flown = [r for r in ordered if r.get("axes")]
    counts = {}
    for r in ordered:
        counts[r.get("verdict", "")] = counts.get(r.get("verdict", ""), 0) + 1
    print()
    print(f"{len(ordered)} models, {len(flown)} trimmed and validated; verdicts: "
          + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    if args.csv:
        _write(args.csv, _csv(ordered))
    if args.json:
        _write(args.json, json.dumps(ordered, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
