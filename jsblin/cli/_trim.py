"""``jsblin trim AIRCRAFT CONDITION-FLAGS [--json]``."""

from __future__ import annotations

import argparse
import json

from jsblin.cli._common import add_condition_flags


def add_parser(sub) -> None:
    p = sub.add_parser("trim", help="trim steady wings-level flight at a condition",
                       description="Trim steady wings-level flight (residuals <= 1e-6 m/s^2 and 1e-7 rad/s^2). "
                                   "If level flight needs more than full throttle, the steady descent at the "
                                   "thrust limit is trimmed instead (unless --strict).")
    add_condition_flags(p)
    p.add_argument("--json", action="store_true", help="print the result document (condition and trim) as JSON")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from jsblin.cli._common import load_trimmed

    from jsblin.trim import format_trim

    _, tp = load_trimmed(args)
    print(json.dumps(tp.to_dict(), indent=2) if args.json else format_trim(tp))
    return 0
