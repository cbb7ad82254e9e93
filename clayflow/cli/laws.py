"""``clayflow platelet`` and ``clayflow law``: one platelet's data file, a sphere law's table and its checks."""

from __future__ import annotations

from pathlib import Path

from clayflow.cli import options

#: table points of ``clayflow law``
LAW_TABLE_POINTS = 4000

def cmd_platelet(args):
    from clayflow.geometry import PlateletSpec, build_platelet
    from clayflow.scenes import write_single_platelet

    spec = PlateletSpec(diameter_um=args.diameter, thickness_um=args.thickness,
                        spacing_um=args.spacing, jitter=0.0 if args.lattice else args.jitter,
                        arrangement=args.arrangement, seed=args.seed, rotation_deg=args.rotation,
                        **options.rim(args))
    platelet = build_platelet(spec)
    path = write_single_platelet(platelet, args.out)
    print(f"{path}: {platelet.n_spheres} spheres ({platelet.n_edge} edge, type 2), "
          f"mass {spec.mass_pg:.6g} pg ({platelet.sphere_mass_pg:.4g} pg each), "
          f"area {spec.area_um2:.6g} um^2")


def cmd_law(args):
    from clayflow.laws import check_table, tabulate, write_table
    from clayflow.present.figures import law_figure
    from clayflow.protocols.pair.table_check import lammps_table_forces

    if args.list:
        from clayflow.laws.library import entries

        for name, entry in entries().items():
            print(f"{name:28s} {entry['interaction']:10s} {entry['description']}")
        return
    law = options.law(args)
    r_min = args.r_min if args.r_min is not None else 0.5 * args.thickness
    table = tabulate(law, r_min, args.points)
    check = check_table(law, table)
    out = Path(args.out)
    write_table(table, out, header=f"law: {law.to_dict() if law.name != 'tabulated' else law.source}")
    print(f"{out}: {law.name}, r {table.r_min_um:g}..{table.cutoff_um:g} um, {table.n_points} points")
    print(f"  energy/force consistency {check.consistency_error:.2e}, "
          f"interpolation error (numpy, bin midpoints) {check.interpolation_error:.2e} of max |F| "
          f"= {check.max_force_nN:.4g} nN")
    if not args.no_lammps:
        import numpy as np

        r = np.linspace(table.r_min_um, table.cutoff_um, 4 * table.n_points + 1)[1:-1]
        f_lammps = lammps_table_forces(table, out, r)
        err = float(np.abs(f_lammps - law.force(r)).max() / check.max_force_nN)
        print(f"  LAMMPS pair_write vs analytic law: max error {err:.2e} of max |F|")
        if args.figure:
            law_figure(law, r_min, args.figure, pair_write=(r[::8], f_lammps[::8]))
            print(f"  figure: {args.figure}")


def add_commands(sub) -> None:
    """Add this group's subcommands to the ``clayflow`` parser."""
    from clayflow.geometry import PlateletSpec
    from clayflow.protocols.pair.approach import ApproachProtocol

    p = sub.add_parser("platelet", help="write one platelet as a LAMMPS data file")
    options.add_geometry_args(p)
    big = options.default(ApproachProtocol, "big")  # the paper's large platelet
    options.add_platelet_args(p, "", big.diameter_um, big.seed)
    p.add_argument("--rotation", type=float, default=0.0, help="rotation about the normal, deg")
    p.add_argument("--out", default="platelet.data", help="data file to write (default platelet.data)")
    p.set_defaults(func=cmd_platelet)

    p = sub.add_parser("law", aliases=["potential"], help="tabulate and check a sphere law")
    options.add_law_args(p, pairs=False)
    p.add_argument("--list", action="store_true", help="list the library of known-good laws")
    p.add_argument("--thickness", type=float, default=options.default(PlateletSpec, "thickness_um"),
                   help="sphere diameter = platelet thickness, um (the table starts at half of "
                        "it; default the platelet's)")
    p.add_argument("--r-min", type=float, default=None, help="table start, um (default thickness/2)")
    p.add_argument("--points", type=int, default=LAW_TABLE_POINTS,
                   help=f"table points (default {LAW_TABLE_POINTS})")
    p.add_argument("--out", default="law.table", help="table file to write (default law.table)")
    p.add_argument("--figure", default=None, help="also plot the law (PNG path; default none)")
    p.add_argument("--no-lammps", action="store_true",
                   help="skip the check against LAMMPS's own pair_write (default: check)")
    p.set_defaults(func=cmd_law)
