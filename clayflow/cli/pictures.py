"""``clayflow picture``: platelets (lattice, jitter, Poisson disks), two-platelet scenes and
assemblies, as PNG with an SVG beside it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from clayflow.cli import options
from clayflow.errors import ParameterError

#: arrangements drawn side by side (paper Fig. 1a: the lattice; Fig. 3: jitter)
ARRANGEMENTS = (("regular lattice (Fig. 1a)", "jitter", 0.0), ("jitter 0.4 (Fig. 3)", "jitter", 0.4),
                ("Poisson disks", "poisson-disk", 0.4))


def cmd_platelet(args) -> None:
    from clayflow.geometry import PlateletSpec, build_platelet
    from clayflow.present.pictures import platelet_picture

    panels = {}
    for title, arrangement, jitter in ARRANGEMENTS:
        spec = PlateletSpec(diameter_um=args.diameter, thickness_um=args.thickness,
                            spacing_um=args.spacing, jitter=jitter, arrangement=arrangement,
                            seed=args.seed, **options.rim(args))
        platelet = build_platelet(spec)
        panels[title] = (platelet.uv, platelet.types, spec.thickness_um)
    _said(platelet_picture(panels, args.out, zoom_um=args.zoom))


def cmd_scene(args) -> None:
    from clayflow.present.pictures import scene_picture

    if args.interaction == "shear":
        protocol = options.shear(args)
        scene, title = protocol.scene(), f"shear at {protocol.direction_deg:g} deg, as run (cropped)"
    else:
        from clayflow.protocols.pair.approach import ApproachProtocol

        big, small = options.platelets(args)
        protocol = ApproachProtocol(big=big, small=small, law=options.law(args),
                                    **options.pair_laws(args), interaction=args.interaction,
                                    rotations_deg=(args.rotation_deg,), offsets_um=(args.offset_um,))
        h = protocol.start_separation if args.separation is None else args.separation
        scene = protocol.scene(args.rotation_deg, args.offset_um, h)
        title = (f"{args.interaction}, rotation {args.rotation_deg:g} deg, offset "
                 f"{args.offset_um:g} um, h = {h:.4g} um")
    xyz, types, mol, diameter, _ = scene.arrays()
    _said(scene_picture(xyz, types, mol, float(diameter[0]), args.out, title))


def cmd_assembly(args) -> None:
    from clayflow.analysis.fabric import platelet_normals
    from clayflow.present.pictures import assembly_picture
    from clayflow.scenes.datafile import read_data_state

    folder = Path(args.run_dir)
    data = next((p for p in (folder / "raw" / "final.data", folder / "deck" / "data" / "start.data")
                 if p.is_file()), None)
    if data is None:
        raise ParameterError("run_dir", args.run_dir, "an assembly run folder (raw/final.data or "
                             "deck/data/start.data)")
    state = read_data_state(data)
    _, _, normals = platelet_normals(state["xyz"], state["mol"], np.eye(3), (False,) * 3)
    _said(assembly_picture(state["xyz"], state["mol"], normals, args.out,
                           f"{folder.name}: {data.relative_to(folder)}"))


def _said(paths) -> None:
    print("wrote " + " and ".join(str(p) for p in paths))


def add_commands(sub) -> None:
    """``clayflow picture platelet|scene|assembly``."""
    p = sub.add_parser("picture", help="draw platelets, two-platelet scenes or an assembly "
                                       "(PNG and SVG)")
    psub = p.add_subparsers(dest="picture", required=True)
    q = psub.add_parser("platelet", help="one platelet as a regular lattice, jittered and as "
                                         "Poisson disks, edge spheres red")
    options.add_geometry_args(q)
    q.add_argument("--diameter", type=float, default=0.5,
                   help="maximum (vertex-to-vertex) diameter, um")
    q.add_argument("--seed", type=int, default=1, help="jitter and Poisson-disk seed")
    q.add_argument("--zoom", type=float, default=0.2,
                   help="width of the rim close-up, um (0: none)")
    q.add_argument("--out", default="platelet.png", help="PNG to write (the SVG goes beside it)")
    q.set_defaults(func=cmd_platelet)
    q = psub.add_parser("scene", help="a two-platelet scene in place: face-face, edge-face, "
                                      "edge-edge (approach) or shear")
    options.add_shear_args(q)
    q.add_argument("--interaction", choices=("face-face", "edge-face", "edge-edge", "shear"),
                   default="face-face", help="which scene")
    q.add_argument("--rotation-deg", type=float, default=0.0,
                   help="approach scenes: rotation about the approach axis, deg")
    q.add_argument("--offset-um", type=float, default=0.0,
                   help="approach scenes: lateral offset of the driven platelet, um")
    q.add_argument("--separation", type=float, default=None,
                   help="approach scenes: separation h, um (default: where the approach starts)")
    q.add_argument("--out", default="scene.png", help="PNG to write (the SVG goes beside it)")
    q.set_defaults(func=cmd_scene)
    q = psub.add_parser("assembly", help="an assembly run folder's final (or start) state in 3-D, "
                                         "platelets coloured by orientation")
    q.add_argument("run_dir", help="an assembly run folder")
    q.add_argument("--out", default="assembly.png", help="PNG to write (the SVG goes beside it)")
    q.set_defaults(func=cmd_assembly)
