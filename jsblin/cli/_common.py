"""What every sub-command shares: the parser class, condition flags, error handling."""

from __future__ import annotations

import argparse
import re
import sys
from typing import Callable

from jsblin._text import format_table
from jsblin.errors import JsblinError, UsageError

__all__ = ["FLAGS", "ArgumentParser", "run_command", "flag_message", "add_condition_flags", "add_linearize_flags",
           "add_output_dir", "parse_float_list", "session_from_args", "steady_from_args", "load_trimmed",
           "format_table", "VersionAction", "add_output_flags", "print_json", "note", "report_written", "progress",
           "add_verbose_flag", "add_steady_flags"]


class ArgumentParser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> None:  # noqa: D102 - argparse's contract
        self.exit(2, f"jsblin {self.prog.split(' ', 1)[-1]}: error: {message}\n"
                  if self.prog != "jsblin" else f"jsblin: error: {message}\n")

    def parse_known_args(self, args=None, namespace=None):  # noqa: D102 - argparse's contract
        # An empty value ('' or blanks) is refused, never read as "not given": `--amplitudes ''`
        # silently ran without the amplitudes asked for.
        namespace, extras = super().parse_known_args(args, namespace)
        for action in self._actions:
            if action.dest in (argparse.SUPPRESS, "help") or isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
                continue
            value = getattr(namespace, action.dest, None)
            items = value if isinstance(value, (list, tuple)) else [value]
            if any(isinstance(v, str) and not v.strip() for v in items) and value != action.default:
                name = "/".join(action.option_strings) or action.metavar or action.dest
                self.error(f"{name}: empty value; give one (see --help)")
        return namespace, extras


class VersionAction(argparse.Action):
    """``--version``: jsblin's version and the JSBSim it drives, then exit 0.

    JSBSim's version is looked up only when asked (it imports jsbsim, through
    :func:`jsblin.session.jsbsim_version`), so parsing any other command stays light.
    """

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help="print jsblin's and JSBSim's versions and exit"):  # noqa: A002 - argparse's contract
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):  # noqa: D102 - argparse's contract
        from jsblin import __version__
        from jsblin.session import jsbsim_version

        sys.stdout.write(f"jsblin {__version__} (JSBSim {jsbsim_version()})\n")  # on stdout, as argparse's own
        parser.exit(0)


# -- output conventions (issue 17): every command has --json and --quiet ------------------
#
# stdout carries the result: the command's table, or with --json exactly one JSON document
# and nothing else. stderr carries everything about the run -- progress (on a terminal
# only), warnings, "wrote ..." lines -- and --quiet silences all of it but the errors,
# which run_command prints whatever the flags.


def add_output_flags(parser: argparse.ArgumentParser, json_help: str, *, json_group=None,
                     quiet_help: str = "") -> None:
    """Register ``--json`` and ``-q/--quiet``, the output flags every command has.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    json_help : str
        Which document ``--json`` prints on stdout (e.g. ``"print linear_model.json on stdout"``).
    json_group : argparse group, optional
        Where to register ``--json`` instead (a mutually exclusive group with ``--csv``).
    quiet_help : str
        What ``--quiet`` also leaves out on stdout for this command, appended to its help.
    """
    (json_group or parser).add_argument("--json", action="store_true", help=json_help)
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="nothing on stderr but errors: no progress, warnings or 'wrote' lines"
                             + (f"; {quiet_help}" if quiet_help else ""))


def print_json(document) -> None:
    """Print ``document`` on stdout as the command's one JSON document (strict JSON: no NaN)."""
    import json

    from jsblin._json import jsonable

    sys.stdout.write(json.dumps(jsonable(document), indent=2, allow_nan=False) + "\n")
    sys.stdout.flush()


def note(args: argparse.Namespace, text: str) -> None:
    """One line about the run on stderr (a warning, a part that failed), unless ``--quiet``."""
    if not getattr(args, "quiet", False):
        print(text, file=sys.stderr, flush=True)


def report_written(args: argparse.Namespace, paths) -> None:
    """The ``wrote PATH, PATH, ...`` line of a command that wrote files, on stderr, unless ``--quiet``."""
    paths = [str(p) for p in paths]
    if paths:
        note(args, "wrote " + ", ".join(paths))


def progress(args: argparse.Namespace, label: str, *, force: bool = False):
    """The command's :class:`~jsblin.cli._progress.Progress` line on stderr.

    Drawn only when stderr is a terminal (or ``force``, sweep's ``--progress``) and not
    ``--quiet``: a redirected stderr holds no carriage return.
    """
    from jsblin.cli._progress import Progress, is_terminal

    shown = not getattr(args, "quiet", False) and (force or is_terminal(sys.stderr))
    return Progress(label, enabled=shown)


FLAGS = {
    "altitude_ft": "--altitude-ft",
    "mach": "--mach",
    "vc_kt": "--vc-kts",
    "points": "--points",
    "axes": "--axes",
    "step_scale": "--step-scale",
    "duration_s": "--duration",
    "dt_s": "--dt",
    "states": "--states",
    "scales": "--amplitudes",
    "threshold": "--threshold",
    "trim_speed_m_s": "--trim-speed-m-s",
    "params": "--params",
    "limits": "--limits",
    "lines": "--lines",
    "tolerance": "--tolerance",
    "verify": "--verify",
    "step": "--step",
    "value_range": "--range",
    "steps": "--steps",
    "with_states": "--with",
    "gamma_deg": "--gamma-deg",
    "bank_deg": "--bank-deg",
    "turn_rate_deg_s": "--turn-rate-deg-s",
    "load_factor": "--load-factor",
    "sideslip_deg": "--sideslip-deg",
    "engine_out": "--engine-out",
    "outputs": "--outputs",
    "nz_at_m": "--nz-at",
}
"""The flag of each library parameter that a :class:`UsageError` may name."""


def flag_message(exc: UsageError) -> str:
    """The message of ``exc`` with every parameter it names written as its flag."""
    text = str(exc)
    for name in exc.parameter:
        flag = FLAGS.get(name)
        if flag is not None:
            text = re.sub(rf"(?<![\w-]){re.escape(name)}(?![\w-])", flag, text)
    return text


def run_command(args: argparse.Namespace) -> int:
    """Call ``args.func(args)`` and turn jsblin's errors into one line and an exit status.

    A :class:`UsageError` naming library parameters is shown with their flags (:data:`FLAGS`).
    """
    func: Callable[[argparse.Namespace], int | None] = args.func
    try:
        status = func(args)
    except UsageError as exc:
        print(f"jsblin {args.command}: error: {flag_message(exc)}", file=sys.stderr)
        return 2
    except JsblinError as exc:
        print(f"jsblin {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"jsblin {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except OSError as exc:  # a file operation nothing named on the way: still one line, naming the path
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"jsblin {args.command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 1
    return 0 if status is None else int(status)


def add_condition_flags(parser: argparse.ArgumentParser, *, fcs_default: str | None = None,
                        positional: bool = True) -> None:
    """Register the CONDITION-FLAGS of the CLI contract and the aircraft options.

    ``--condition ID [--cg fwd|aft|FRACTION]`` for an aircraft with a folder, or
    ``--altitude-ft H (--mach M | --vc-kts V) [--gamma-deg G]`` for any JSBSim aircraft.
    ``positional=False`` leaves out AIRCRAFT, for a command that registers its own.
    """
    if not positional:
        return _add_flags(parser, fcs_default)
    parser.add_argument("aircraft", metavar="AIRCRAFT",
                        help="aircraft name: one with a jsblin folder (see `jsblin conditions`; "
                             "$JSBLIN_AIRCRAFT_PATH adds folders) or any JSBSim model in the wheel or under --root")
    _add_flags(parser, fcs_default)


def _add_flags(parser: argparse.ArgumentParser, fcs_default: str | None) -> None:
    g = parser.add_argument_group("flight condition")
    g.add_argument("--condition", metavar="ID", help="a named flight condition of the aircraft (e.g. V)")
    g.add_argument("--cg", metavar="fwd|aft|FRACTION",
                   help="c.g. position for --condition: fwd, aft, or a fraction of the MAC (default fwd)")
    g.add_argument("--altitude-ft", type=float, metavar="H",
                   help="altitude above sea level, ft (JSBSim's geometric ic/h-sl-ft in its standard atmosphere)")
    g.add_argument("--mach", type=float, metavar="M", help="Mach number")
    g.add_argument("--vc-kts", type=float, metavar="V", help="calibrated airspeed, kt")
    g.add_argument("--gamma-deg", type=float, metavar="G", help="flight-path angle, deg (default 0)")
    g.add_argument("--hold", choices=("mach", "vc"), default="mach",
                   help="for --condition: which of the table's Mach and airspeed to hold (default mach)")
    g.add_argument("--strict", action="store_true",
                   help="fail instead of trimming the steady descent at the thrust limit")
    add_steady_flags(parser)
    a = parser.add_argument_group("aircraft")
    a.add_argument("--root", metavar="DIR", help="a JSBSim root directory holding aircraft/AIRCRAFT/")
    a.add_argument("--fcs", choices=("on", "off"), default=fcs_default,
                   help="off: bare airframe (a jsblin folder's [fcs_off], else the surface deflections the "
                        "aerodynamics reads, in deg, as the inputs); "
                        "on: as JSBSim flies it (default: the aircraft's own, on for unknown aircraft)")


def add_steady_flags(parser: argparse.ArgumentParser) -> None:
    """Register the kind of steady flight (``--glide``, ``--bank-deg``, ``--turn-rate-deg-s``,
    ``--load-factor``, ``--sideslip-deg``, ``--engine-out``; :func:`steady_from_args` reads them):
    part of CONDITION-FLAGS, and of sweep's points."""
    k = parser.add_argument_group("kind of steady flight (default: wings-level straight flight)")
    k.add_argument("--glide", action="store_true",
                   help="unpowered: throttle at idle (or no engine), the flight-path angle solved")
    k.add_argument("--bank-deg", type=float, metavar="B",
                   help="steady coordinated level turn at bank B, deg (turn rate g tan(B) / V)")
    k.add_argument("--turn-rate-deg-s", type=float, metavar="R",
                   help="steady coordinated level turn at R deg/s (the bank follows)")
    k.add_argument("--load-factor", type=float, metavar="N",
                   help="symmetric pull-up at N g, wings level (q = g (N - 1) / V at the instant)")
    k.add_argument("--sideslip-deg", type=float, metavar="B",
                   help="steady straight sideslip at B deg, held with aileron and rudder (bank solved)")
    k.add_argument("--engine-out", type=int, metavar="I",
                   help="engine I (JSBSim's index, from 0) at idle; the others and the controls trim")


def add_linearize_flags(parser: argparse.ArgumentParser, *, extra_states: bool = True) -> None:
    """Register the flags of every command that linearizes (trim-and-linearize, response, sweep,
    stability-map, validate, compare), the one helper of the issue-12 contract:

    - ``--steps adaptive|appendix-b`` (``args.steps``), passed on as ``linearize(...,
      steps=args.steps)``;
    - ``--with KIND[,KIND...]`` (``args.with_states``, a tuple of kinds in state order, ``()``
      by default), the extra states, passed on as ``Session(..., with_states=...)``
      (:func:`session_from_args` does it); ``extra_states=False`` leaves it out, for a command
      whose sessions are its own (compare).
    """
    from jsblin.linearize import STEP_MODES

    parser.add_argument("--steps", choices=STEP_MODES, default=STEP_MODES[0],
                        help="perturbation steps of the linearization: adaptive (default: Appendix B's sizes, "
                             "smaller or one-sided in a column where the model has a kink inside the stencil, "
                             "a table breakpoint, an abs(), an asymmetric travel, a clip) or appendix-b "
                             "(TM-78710 Appendix B's steps exactly)")
    if not extra_states:
        return
    from jsblin.extra_states import EXTRA_STATES

    # argparse %-expands argument help: a unit such as N2 [%] is written '%%' there.
    kinds = "; ".join(f"{k}: {e.description}" for k, e in EXTRA_STATES.items()).replace("%", "%%")
    parser.add_argument("--with", dest="with_states", type=_with_states, default=(), metavar="KIND[,KIND...]",
                        help=f"extra states after the nine body-axis ones, a comma list ({kinds})")


def _with_states(text: str) -> tuple[str, ...]:
    from jsblin.extra_states import parse_with

    try:
        return parse_with(text)
    except UsageError as exc:  # UnknownNameError included: argparse prints it as one line, exit 2
        raise argparse.ArgumentTypeError(flag_message(exc)) from None


def add_output_dir(parser: argparse.ArgumentParser) -> None:
    """Register ``-o DIR``."""
    parser.add_argument("-o", "--output", metavar="DIR", help="directory to write results into (created)")


def parse_float_list(text: str, what: str, count: int | None = None) -> list[float]:
    """Parse ``"a,b,c"`` into floats, with a one-line error naming ``what``."""
    parts = [p.strip() for p in text.split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f"{what} must be comma-separated numbers, got {text!r}") from None
    if count is not None and len(values) != count:
        raise UsageError(f"{what} takes {count} comma-separated numbers, got {len(values)} in {text!r}")
    return values




def session_from_args(args: argparse.Namespace, extra_functions: tuple = (), dt_s: float | None = None):
    """Resolve AIRCRAFT and CONDITION-FLAGS into a loaded :class:`~jsblin.session.Session`.

    ``dt_s`` is the step of its nonlinear flights (default JSBSim's 1/120 s): it is fixed
    at loading, because JSBSim's FCS components keep the step they were loaded with.

    Raises UsageError for contradicting or missing flags (``--condition`` with
    ``--altitude-ft``, no speed, ``--cg`` without ``--condition``...).
    """
    from jsblin.aircraft import resolve_config
    from jsblin.api import open_session

    # The flags' own wording first (jsblin.api.open_session checks the same in parameter names).
    explicit = [f for f, v in (("--altitude-ft", args.altitude_ft), ("--mach", args.mach),
                               ("--vc-kts", args.vc_kts), ("--gamma-deg", args.gamma_deg)) if v is not None]
    if args.condition is not None and explicit:
        raise UsageError(f"--condition cannot be combined with {', '.join(explicit)}: "
                         "give a named condition or explicit flags, not both")
    if args.condition is None and args.cg is not None:
        raise UsageError("--cg needs --condition (explicit flags fly the stock mass properties)")
    if args.condition is None and getattr(args, "hold", "mach") != "mach":
        raise UsageError("--hold needs --condition (with explicit flags, give --mach or --vc-kts)")
    if args.condition is None and args.altitude_ft is None and args.mach is None and args.vc_kts is None:
        known = resolve_config(args.aircraft, args.root)[0].condition_ids()
        hint = f" or --condition ID ({', '.join(known)})" if known else ""
        raise UsageError(f"no flight condition: give --altitude-ft H (--mach M | --vc-kts V){hint}")
    session = open_session(args.aircraft, condition=args.condition, cg=args.cg, hold=getattr(args, "hold", "mach"),
                           altitude_ft=args.altitude_ft, mach=args.mach, vc_kts=args.vc_kts,
                           gamma_deg=args.gamma_deg, fcs=args.fcs, with_states=getattr(args, "with_states", ()),
                           root=args.root, extra_functions=extra_functions, dt_s=dt_s, steady=steady_from_args(args))
    if session.flightgear_properties:
        from jsblin.flightgear import describe_provided

        note(args, describe_provided(session.flightgear_properties))
    return session


def steady_from_args(args: argparse.Namespace):
    """The :class:`~jsblin.steady.SteadyFlight` of ``--glide``, ``--bank-deg``, ``--turn-rate-deg-s``,
    ``--load-factor``, ``--sideslip-deg`` and ``--engine-out`` (UsageError for a bad combination)."""
    from jsblin.steady import steady_flight

    return steady_flight(glide=getattr(args, "glide", False), bank_deg=getattr(args, "bank_deg", None),
                         turn_rate_deg_s=getattr(args, "turn_rate_deg_s", None),
                         load_factor=getattr(args, "load_factor", None),
                         sideslip_deg=getattr(args, "sideslip_deg", None),
                         engine_out=getattr(args, "engine_out", None))


def load_trimmed(args: argparse.Namespace, extra_functions: tuple = (), dt_s: float | None = None):
    """``(session, trim_point)`` for AIRCRAFT and CONDITION-FLAGS (see :func:`session_from_args`)."""
    from jsblin.trim import trim

    if getattr(args, "verbose", False) and getattr(args, "quiet", False):
        raise UsageError("--verbose cannot be combined with --quiet: one prints the solver on stderr, the other "
                         "leaves stderr to errors")
    session = session_from_args(args, extra_functions, dt_s)
    log = _stderr_line if getattr(args, "verbose", False) else None
    return session, trim(session, strict=args.strict, log=log)


def add_verbose_flag(parser: argparse.ArgumentParser) -> None:
    """Register ``--verbose``: the trim's solver iterations on stderr (see :func:`load_trimmed`)."""
    parser.add_argument("--verbose", action="store_true",
                        help="print the trim solver's iterations (unknowns, residuals, step) on stderr")


def _stderr_line(text: str) -> None:
    print(text, file=sys.stderr, flush=True)
