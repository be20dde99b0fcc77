"""``jsblin trim AIRCRAFT CONDITION-FLAGS [--json]``."""

from __future__ import annotations

import argparse

from jsblin.cli._common import add_condition_flags, add_output_flags, add_verbose_flag, print_json


def add_parser(sub) -> None:
    p = sub.add_parser("trim", help="trim steady flight at a condition (wings-level, or a glide, turn, pull-up, ...)",
                       description="Trim steady flight (residuals <= 1e-6 m/s^2 and 1e-7 rad/s^2): wings-level "
                                   "straight flight, or the kind the flags of steady flight ask (--glide, "
                                   "--bank-deg, --turn-rate-deg-s, --load-factor, --sideslip-deg, --engine-out). "
                                   "If level flight needs more than full throttle, the steady descent at the "
                                   "thrust limit is trimmed instead (unless --strict).")
    add_condition_flags(p)
    add_verbose_flag(p)
    add_output_flags(p, "print the result document (condition and trim) as JSON")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from jsblin.cli._common import load_trimmed

    from jsblin.trim import format_trim

    _, tp = load_trimmed(args)
    if args.json:
        print_json(tp.to_dict())
    else:
        print(format_trim(tp))
    return 0
