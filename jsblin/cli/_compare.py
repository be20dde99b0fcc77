"""``jsblin compare 737 --reference boeing|langley``: jsblin's modes beside TM-78710's tables."""

from __future__ import annotations

import argparse
import os

from jsblin.cli._common import (add_linearize_flags, add_output_dir, add_output_flags, note, print_json, progress,
                                report_written)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "compare", help="modes at Table VI's conditions beside TM-78710 Table VII or VIII",
        description="Trim and linearize every named condition at c.g. 0.10 and 0.30 MAC and set the mode "
                    "figures beside the reference: boeing (TM-78710 Table VII, Boeing data) or langley "
                    "(Table VIII, Langley's linear models). The differences measure the JSBSim model against "
                    "the airplane, not jsblin.")
    p.add_argument("aircraft", metavar="AIRCRAFT")
    p.add_argument("--reference", required=True, metavar="NAME", help="boeing (Table VII) or langley (Table VIII)")
    p.add_argument("--points", type=int, choices=(3, 5, 7), default=5, help="Lagrange formula (default 5)")
    add_linearize_flags(p, extra_states=False)
    p.add_argument("--fcs", choices=("on", "off"), default=None,
                   help="default: the aircraft's own (off for the 737: the tables are bare-airframe data)")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--csv", action="store_true", help="print the comparison as CSV")
    add_output_flags(p, "print the comparison (rows, summaries by figure and by mode, comments, the points that "
                        "failed) as JSON", json_group=fmt)
    add_output_dir(p)
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from jsblin.reference import compare_modes, comparison_csv, format_comparison, load_reference, reference_mode_tables

    reference = load_reference(args.reference)
    if args.output is not None:  # before the 18 points
        from jsblin._io import check_output_dir

        check_output_dir(args.output, [f"compare_{reference.name}.{ext}" for ext in ("csv", "png", "svg")])
    with progress(args, f"compare {args.aircraft}") as bar:
        def step(done: int, total: int, cid: str, cg: float) -> None:
            bar.update(done, total, f"condition {cid} c.g. {cg:.2f}")

        tables, failures = reference_mode_tables(args.aircraft, points=args.points, fcs=args.fcs, progress=step,
                                                 steps=args.steps)
    comparison = compare_modes(tables, reference)
    if args.json:
        print_json({**comparison.to_dict(), "failures": [str(f) for f in failures]})
    else:
        print(comparison_csv(comparison) if args.csv else format_comparison(comparison), end="")
    for f in failures:
        note(args, f"failed: {f}")
    if args.output is not None:
        from jsblin._io import all_or_nothing, make_output_dir, write_atomic, write_text_atomic
        from jsblin.plots import plot_mode_comparison

        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        make_output_dir(args.output)
        artists = plot_mode_comparison(comparison)
        fig = artists["figure"][0] if isinstance(artists, dict) and "figure" in artists else plt.gcf()
        with all_or_nothing():
            write_text_atomic(os.path.join(args.output, f"compare_{reference.name}.csv"), comparison_csv(comparison))
            for ext in ("png", "svg"):
                write_atomic(os.path.join(args.output, f"compare_{reference.name}.{ext}"),
                             lambda p, ext=ext: fig.savefig(p, format=ext, dpi=120, bbox_inches="tight"))
        plt.close(fig)
        report_written(args, [os.path.join(args.output, f"compare_{reference.name}.{ext}")
                              for ext in ("csv", "png", "svg")])
    return 1 if failures and len(failures) == len(tables) else 0
