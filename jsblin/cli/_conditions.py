"""``jsblin conditions AIRCRAFT``: the aircraft's named flight conditions as a table."""

from __future__ import annotations

import argparse

from jsblin.cli._common import add_output_flags, format_table, print_json


def add_parser(sub) -> None:
    p = sub.add_parser("conditions", help="list an aircraft's named flight conditions",
                       description="List the named flight conditions of an aircraft with a jsblin folder "
                                   "(for the 737: TM-78710 Table VI), with its mass properties and controls.")
    p.add_argument("aircraft", metavar="AIRCRAFT")
    add_output_flags(p, "print the aircraft's description (conditions, mass properties, controls) as JSON")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from jsblin.aircraft import load_config
    from jsblin.conditions import mach_to_vc_kt

    config = load_config(args.aircraft)
    if args.json:
        print_json(config.to_dict())
        return 0
    rows = []
    for c in config.conditions:
        rows.append([c["id"], c["description"], f"{c['weight_kg']:.1f}", f"{c['cg_forward_mac']:.2f}",
                     f"{c['cg_aft_mac']:.2f}", f"{c.get('flap_deg', 0):g}", c.get("gear", "up"),
                     f"{c['altitude_m']:g}", f"{c['mach']:.3f}", f"{c['vc_kt']:g}",
                     f"{mach_to_vc_kt(c['mach'], c['altitude_m']):.0f}"])
    print(f"{config.name}: {config.description}")
    print(format_table(["id", "description", "weight_kg", "cg_fwd_mac", "cg_aft_mac", "flap_deg", "gear",
                        "altitude_m", "mach", "vc_kt", "vc_of_mach_kt"], rows, "llrrrrlrrrr"))
    notes = [f"  {c['id']}: {c['note']}" for c in config.conditions if c.get("note")]
    if notes:
        print("notes:")
        print("\n".join(notes))
    mp = config.mass_properties
    if mp:
        print(f"inertias ({mp.get('source', '')}, for {mp['for_weight_kg']:g} kg): Ixx {mp['ixx_kg_m2']:.0f}, "
              f"Iyy {mp['iyy_kg_m2']:.0f}, Izz {mp['izz_kg_m2']:.0f}, Ixz {mp['ixz_kg_m2']:.0f} kg m^2")
    if config.mass_properties_ix:
        print(f"condition IX inertias: {config.mass_properties_ix.get('source', '')}")
    if config.mac_leading_edge_x_in is not None:
        print(f"c.g. fractions from the MAC leading edge at x = {config.mac_leading_edge_x_in:g} in "
              f"(chord {config.mac_chord_ft:g} ft)")
    print("controls (bare airframe):")
    print(format_table(["name", "table_iii", "unit", "min", "max", "jsbsim_property"],
                       [[c.name, c.table_iii, c.unit, f"{c.min:.2f}", f"{c.max:.2f}", ", ".join(c.properties)]
                        for c in config.controls("off")], "lllrrl"))
    for sym, why in config.lacks.items():
        print(f"lacks {sym}: {why}")
    return 0
