"""The two-platelet protocols (``clayflow approach``, ``shear``, ``deck``), the two-sphere check
and ``clayflow analyze`` of any run folder."""

from __future__ import annotations

from pathlib import Path

from clayflow.cli import options
from clayflow.present.report import headline_lines
from clayflow.protocols.runner import run as run_protocol

#: the options and the protocol object of each two-platelet kind (registry group "pair")
OPTIONS = {"approach": options.add_approach_args, "shear": options.add_shear_args}
BUILDERS = {"approach": options.approach, "shear": options.shear}
#: what each kind's run command says it does
RUN_HELP = {"approach": "run the approach protocol at several rotations",
            "shear": "run the shear protocol at several normal loads"}

def cmd_run(args):
    """Run a two-platelet protocol into its run folder; print its headline."""
    protocol = BUILDERS[args.protocol](args)
    run_dir = options.run_dir(args)
    result = run_protocol(protocol, run_dir, overwrite=args.overwrite)
    choice = protocol.resolved().get("backend")
    if choice:
        print(f"tangential backend: {choice['backend']} ({choice['reason']})")
    print("\n".join(headline_lines(result.analysis, run_dir)))


def cmd_deck(args):
    from clayflow.protocols.runner import write_deck_only

    protocol = BUILDERS[args.protocol](args)
    out = Path(args.out)
    folder = write_deck_only(protocol, out, args.overwrite)
    print(f"deck written to {folder.deck}: run it there with  lmp -in in.{protocol.kind}.lmp  "
          f"(outputs go to {folder.raw}); then  clayflow analyze {out}")
    choice = protocol.resolved().get("backend")
    if choice and choice["backend"] == "plugin":
        print(f"tangential backend: the clayflow/table plugin, built for this LAMMPS, in "
              f"{folder.deck / 'plugin'} (another LAMMPS: rebuild it with plugin/build.sh, then "
              "add  -var plugin plugin/clayflow_table.so)")


def cmd_tangential_check(args):
    from clayflow.protocols.pair.two_spheres import TwoSphereCheck

    check = TwoSphereCheck(law=options.law(args), tangential=options.tangential(args),
                           tangential_backend=args.tangential_backend,
                           distances_um=args.distances or TwoSphereCheck().distances_um)
    run = run_protocol(check, Path(args.out), overwrite=args.overwrite)
    print(f"backend: {check.backend.backend} ({check.backend.reason})")
    print("r (um)   F_N paper (nN)  F_s paper  F_s LAMMPS  (at the end of the slide)  max dev (nN)")
    for r in check.compare_all(run.analysis).values():
        print(f"{r['distance_um']:.4f}  {r['paper_normal_force_nN']:+.4e}  "
              f"{r['paper_final_tangential_nN']:+.4e}  {r['measured_final_tangential_nN']:+.4e}"
              f"  {r['max_deviation_nN']:.2e}")


def cmd_analyze(args):
    from clayflow.present.report import headline_lines
    from clayflow.protocols.runner import analyse

    analysis = analyse(args.run_dir)
    print("\n".join(headline_lines(analysis, args.run_dir)))


def add_commands(sub) -> None:
    """Add this group's subcommands to the ``clayflow`` parser."""
    from clayflow.protocols.pair.two_spheres import TwoSphereCheck
    from clayflow.protocols.registry import group

    for name in group("pair"):
        p = sub.add_parser(name, help=RUN_HELP[name])
        OPTIONS[name](p)
        options.add_run_folder_args(p, name)
        p.set_defaults(func=cmd_run, protocol=name)

    p = sub.add_parser("deck", help="write a standalone deck without running it")
    deck_sub = p.add_subparsers(dest="protocol", required=True)
    for name in group("pair"):
        q = deck_sub.add_parser(name, help=f"the {name} protocol deck")
        OPTIONS[name](q)
        q.add_argument("--out", default=f"runs/{name}-deck",
                       help=f"run folder to write (default runs/{name}-deck)")
        q.add_argument("--overwrite", action="store_true",
                       help="replace a run folder holding other inputs")
        q.set_defaults(func=cmd_deck)

    p = sub.add_parser("tangential-check", help="two-sphere test of the tangential law on LAMMPS")
    options.add_law_args(p, pairs=False)
    options.add_tangential_args(p)
    p.add_argument("--distances", type=options.floats, default=None,
                   help="centre distances, um, comma-separated (default "
                        + ",".join(f"{d:g}" for d in TwoSphereCheck().distances_um) + ")")
    p.add_argument("--out", default="runs/tangential-check",
                   help="run folder to write (default runs/tangential-check)")
    p.add_argument("--overwrite", action="store_true", help="replace a run folder holding other inputs")
    p.set_defaults(func=cmd_tangential_check)

    p = sub.add_parser("analyze", aliases=["analyse"],
                       help="recompute curves, metrics, figures from a run's raw outputs")
    p.add_argument("run_dir", help="a run folder (any protocol)")
    p.set_defaults(func=cmd_analyze)
