"""``jsblin trim AIRCRAFT CONDITION-FLAGS [--json]``."""

from __future__ import annotations

import argparse
import json

from jsblin.cli._common import add_condition_flags, format_table


def add_parser(sub) -> None:
    p = sub.add_parser("trim", help="trim steady wings-level flight at a condition",
                       description="Trim steady wings-level flight (residuals <= 1e-6 m/s^2 and 1e-7 rad/s^2). "
                                   "If level flight needs more than full throttle, the steady descent at the "
                                   "thrust limit is trimmed instead (unless --strict).")
    add_condition_flags(p)
    p.add_argument("--json", action="store_true", help="print the result document (condition and trim) as JSON")
    p.set_defaults(func=_run)


def trim_document(session, tp) -> dict:
    """The ``condition`` and ``trim`` parts of jsblin's result document."""
    return {"aircraft": session.config.name, "fcs": session.fcs, "condition": tp.condition_dict(), "trim": tp.to_dict(),
            "runtime_model": {"root": str(session.runtime.root), "patch": session.runtime.patch}}


def format_trim(session, tp) -> str:
    """The trim summary as aligned text."""
    c = tp.condition
    lines = [f"{session.config.name}  {('condition ' + c.condition_id + ': ') if c.condition_id else ''}"
             f"{c.description}  (c.g. {c.cg_label}, fcs {session.fcs})"]
    if tp.how == "descent_at_thrust_limit":
        lines.append(f"NOT LEVEL: level flight needs more thrust than the engines give (u_dot "
                     f"{tp.level_deficit_m_s2:+.3f} m/s^2 left at full throttle); trimmed the steady descent at "
                     f"full throttle: gamma {tp.gamma_deg:.2f} deg")
    else:
        lines.append(f"trim: {tp.how}, gamma {tp.gamma_deg:.2f} deg, {tp.iterations} Newton iterations "
                     f"(JSBSim's own trim: {tp.jsbsim_trim})")
    rows = [["altitude_m", f"{c.altitude_m:.1f}", f"{tp.altitude_m:.1f}"],
            ["mach", "" if c.table_mach is None and c.mach is None else f"{(c.table_mach or c.mach):.3f}", f"{tp.mach:.4f}"],
            ["vc_kt", "" if c.table_vc_kt is None and c.vc_kt is None else f"{(c.table_vc_kt or c.vc_kt):.1f}", f"{tp.vc_kt:.1f}"],
            ["gamma_deg", f"{c.gamma_deg:.2f}", f"{tp.gamma_deg:.3f}"]]
    if c.weight_kg is not None:
        rows.append(["weight_kg", f"{c.weight_kg:.1f}", f"{tp.mass.weight_kg:.1f}"])
        rows.append(["cg_mac", f"{c.cg_mac:.3f}", f"{tp.mass.cg_mac:.4f}"])
    held = "Mach" if c.hold == "mach" else "calibrated airspeed"
    lines.append(format_table(["", "asked" if c.condition_id is None else "table", f"achieved (held {held})"], rows, "lrr"))
    srows = [[n, f"{v:.6g}", u] for n, v, u in zip(session.states, tp.x,
                                                   ("m/s", "m/s", "rad/s", "rad", "m/s", "rad/s", "rad/s", "rad", "rad"))]
    srows += [["alpha", f"{tp.alpha_deg:.4f}", "deg"], ["beta", f"{tp.beta_deg:.4f}", "deg"],
              ["qbar", f"{tp.qbar_pa:.1f}", "Pa"]]
    lines.append(format_table(["state", "value", "unit"], srows, "lrl"))
    crow = [[n, f"{v:.6g}", u] for n, v, u in zip(tp.control_names, tp.u, tp.control_units)]
    crow += [[f"thrust engine {i}", f"{t:.1f}", "N"] for i, t in enumerate(tp.thrust_n)]
    lines.append(format_table(["control", "value", "unit"], crow, "lrl"))
    rrow = [[n, f"{v:+.2e}", "m/s^2" if n in ("u_dot", "w_dot", "v_dot") else "rad/s^2"] for n, v in tp.residuals.items()]
    lines.append(format_table(["residual", "value", "unit"], rrow, "lrl"))
    lines += [f"note: {n}" for n in tp.notes + c.notes if not n.startswith("table:")]
    return "\n\n".join(lines)


def _run(args: argparse.Namespace) -> int:
    from jsblin.cli._common import load_trimmed

    session, tp = load_trimmed(args)
    if args.json:
        print(json.dumps(trim_document(session, tp), indent=2))
    else:
        print(format_trim(session, tp))
    return 0
