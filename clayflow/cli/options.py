"""Options shared by the commands, and the protocol objects they build (no domain logic:
defaults come from the dataclasses, laws from :func:`clayflow.laws.library.resolve_law`)."""

from __future__ import annotations

import argparse
import dataclasses
import inspect
from pathlib import Path

from clayflow.errors import ParameterError
from clayflow.laws.tangential import PAPER_MU_S


class DefaultsFormatter(argparse.HelpFormatter):
    """Help that shows each option's default where its text does not say it already."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (action.option_strings and action.default not in (None, False, argparse.SUPPRESS)
                and "default" not in text.lower()):
            shown = (",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in action.default)
                     if isinstance(action.default, tuple) else action.default)
            text += f" (default {shown})".replace("%", "%%")
        return text


class Parser(argparse.ArgumentParser):
    """The ``clayflow`` parsers (subcommands inherit the class): defaults in every help."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", DefaultsFormatter)
        super().__init__(*args, **kwargs)


def default(cls, name: str):
    """The default of a dataclass field, so the CLI never repeats (and drifts from) the API's."""
    f = cls.__dataclass_fields__[name]
    return f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default


def argument_default(function, name: str):
    """The default of a function's keyword argument, for the campaigns' entry points (as
    :func:`default` is for dataclass fields)."""
    return inspect.signature(function).parameters[name].default


def floats(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def param(text: str) -> tuple[str, float]:
    name, _, value = text.partition("=")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NAME=NUMBER, got {text!r}") from None


def add_platelet_args(p, prefix, diameter, seed):
    dest = prefix.replace("-", "_")
    p.add_argument(f"--{prefix}diameter", dest=f"{dest}diameter", type=float, default=diameter,
                   help=f"maximum (vertex-to-vertex) diameter, um (default {diameter})")
    p.add_argument(f"--{prefix}seed", dest=f"{dest}seed", type=int, default=seed,
                   help=f"jitter seed (default {seed})")


def add_geometry_args(p):
    from clayflow.geometry import PlateletSpec

    p.add_argument("--thickness", type=float, default=default(PlateletSpec, "thickness_um"),
                   help="thickness = sphere diameter, um")
    p.add_argument("--spacing", type=float, default=default(PlateletSpec, "spacing_um"),
                   help="lattice spacing l, um")
    p.add_argument("--jitter", type=float, default=default(PlateletSpec, "jitter"),
                   help="jitter as a fraction of the spacing, in [0, 1] (paper 0.4)")
    p.add_argument("--lattice", action="store_true", help="regular lattice (same as --jitter 0)")
    from clayflow.geometry.platelet import ARRANGEMENTS

    p.add_argument("--arrangement", choices=ARRANGEMENTS,
                   default=default(PlateletSpec, "arrangement"),
                   help="jitter: the lattice with uniform jitter (paper); the others keep the rim "
                        "row (jittered along the rim only) and the lattice's face count: "
                        "poisson-disk (random, >= 0.6 l apart), blue-noise (uniform density, "
                        ">= 0.8 l apart), lloyd (uniform density, Lloyd-relaxed), spiral "
                        "(golden-angle spiral); docs/geometry.md")
    p.add_argument("--rim-spheres-per-spacing", type=int,
                   default=default(PlateletSpec, "rim_spheres_per_spacing"), metavar="K",
                   help="rim spheres per lattice spacing along the rim, 1 to 8 (K > 1: a denser "
                        "rim; edge laws scale as 1/K edge-face, 1/K^2 edge-edge)")
    p.add_argument("--fixed-rim-corners", action="store_true",
                   help="keep the rim's corner spheres on their sites (not jittered): corners "
                        "jittered along their other side leave the facing row (docs/geometry.md)")


def add_law_args(p, pairs: bool = True):
    p.add_argument("--law", default="barrier-well",
                   help="face-face law (and every pair without its own): a family "
                        "(barrier-well, linear-spring), a library law (clayflow law --list) or "
                        "a CSV file with columns r_um, force_nN")
    p.add_argument("--param", type=param, action="append", default=[], metavar="NAME=VALUE",
                   help="law parameter, e.g. --param well_depth_nN=0.012 (repeatable)")
    if pairs:
        p.add_argument("--edge-face-law", default=None,
                       help="law between edge and face spheres (family, library law or CSV)")
        p.add_argument("--edge-edge-law", default=None,
                       help="law between edge spheres (family, library law or CSV)")
        for pair in ("edge-face", "edge-edge"):
            p.add_argument(f"--{pair}-param", type=param, action="append", default=[],
                           metavar="NAME=VALUE",
                           help=f"parameter of the {pair} law (a family; repeatable), e.g. "
                                f"--{pair}-param contact_stiffness_nN_per_um=94: without "
                                f"--{pair}-law, the --law family with --param and these")


def law(args):
    from clayflow.laws.library import resolve_law

    return resolve_law(args.law, dict(args.param))


def pair_laws(args) -> dict:
    """edge_face_law / edge_edge_law keyword arguments from the command line."""
    from clayflow.laws.library import resolve_law

    laws = {}
    for key in ("edge_face_law", "edge_edge_law"):
        params = dict(getattr(args, key.replace("_law", "_param"), None) or [])
        name = getattr(args, key, None)
        if name is None and params:  # the face-face law with these parameters changed
            name, params = args.law, {**dict(args.param), **params}
        if name is not None:
            laws[key] = resolve_law(name, params, option="--" + key.replace("_", "-"))
    return laws


def add_scene_args(p, protocol_cls):
    """Two platelets (shared geometry, own diameters and seeds) and the normal law."""
    add_geometry_args(p)
    for name in ("big", "small"):
        spec = default(protocol_cls, name)
        add_platelet_args(p, f"{name}-", spec.diameter_um, spec.seed)
    add_law_args(p)


def rim(args) -> dict:
    """The rim design's PlateletSpec keywords from :func:`add_geometry_args`'s options."""
    return {"rim_spheres_per_spacing": args.rim_spheres_per_spacing,
            "fixed_rim_corners": args.fixed_rim_corners}


def platelets(args):
    from clayflow.geometry import PlateletSpec

    common = dict(thickness_um=args.thickness, spacing_um=args.spacing,
                  jitter=0.0 if args.lattice else args.jitter, arrangement=args.arrangement,
                  **rim(args))
    return (PlateletSpec(diameter_um=args.big_diameter, seed=args.big_seed, **common),
            PlateletSpec(diameter_um=args.small_diameter, seed=args.small_seed, **common))


def add_approach_args(p):
    from clayflow.protocols.pair.approach import CONTROLS, METHODS, ApproachProtocol as A
    from clayflow.scenes import INTERACTIONS

    add_scene_args(p, A)
    p.add_argument("--interaction", choices=INTERACTIONS, default=default(A, "interaction"),
                   help="which parts approach: faces (the paper's), an edge onto a face, two edges")
    p.add_argument("--rotations", type=floats, default=None,
                   help="rotations about the approach axis, deg, comma-separated (default "
                        "0,15,...,165; edge-edge: the cross angle, 0 coplanar, 90 crossed)")
    p.add_argument("--offsets", type=floats, default=default(A, "offsets_um"),
                   help="lateral offsets of the driven platelet, um, comma-separated")
    p.add_argument("--control", choices=CONTROLS, default=default(A, "control"),
                   help="strain: the driven platelet at a set separation or velocity; load: "
                        "driven by an applied normal force ramp")
    p.add_argument("--method", choices=METHODS, default=default(A, "method"),
                   help="auto: static scan where registry cannot matter, dynamic elsewhere "
                        "(recorded with the reason); dynamic: quasi-static drive; static: forces "
                        "at set separations")
    p.add_argument("--no-crop", dest="crop", action="store_false",
                   help="keep the whole fixed platelet (default: only what the driven one reaches)")
    p.add_argument("--crop-margin", type=float, default=default(A, "crop_margin_um"),
                   help="dynamic: in-plane drift allowed before the run stops, um")
    p.add_argument("--steps", type=int, default=None,
                   help="dynamic: steps per case (default: from the quasi-static drive velocity)")
    p.add_argument("--drive-velocity", type=float, default=None,
                   help="strain control: drive velocity, um/us (default: quasi-static rule)")
    p.add_argument("--timestep", type=float, default=None,
                   help="timestep, us (default: a safe fraction of the critical one)")
    p.add_argument("--scan-points", type=int, default=default(A, "scan_points"),
                   help="static: number of set separations")
    p.add_argument("--relax-steps", type=int, default=default(A, "relax_steps"),
                   help="static: damped in-plane relaxation steps at each separation")
    p.add_argument("--end-separation", type=float, default=default(A, "end_separation_um"),
                   help="strain control: separation h where the drive stops, um")
    p.add_argument("--load", type=floats, default=(default(A, "load_start_nN"),
                                                    default(A, "load_end_nN")),
                   metavar="START,END",
                   help="load control: load ramp, nN, positive pushes the platelets together")


def approach(args):
    from clayflow.protocols.pair.approach import PAPER_ROTATIONS_DEG, ApproachProtocol

    if len(args.load) != 2:
        raise ParameterError("--load", args.load, "two numbers START,END in nN")
    big, small = platelets(args)
    return ApproachProtocol(
        big=big, small=small, law=law(args), **pair_laws(args), interaction=args.interaction,
        rotations_deg=args.rotations or PAPER_ROTATIONS_DEG, offsets_um=args.offsets,
        control=args.control, method=args.method, crop=args.crop,
        crop_margin_um=args.crop_margin, n_steps=args.steps,
        drive_velocity_um_per_us=args.drive_velocity, timestep_us=args.timestep,
        scan_points=args.scan_points, relax_steps=args.relax_steps,
        end_separation_um=args.end_separation, load_start_nN=args.load[0],
        load_end_nN=args.load[1])


def add_tangential_args(p):
    from clayflow.laws import DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM, TANGENTIAL_KINDS
    from clayflow.laws.tangential import TENSION_CONVENTIONS
    from clayflow.protocols.backend import BACKENDS

    p.add_argument("--tangential", choices=TANGENTIAL_KINDS, default="none",
                   help="sphere tangential law: none, spring (no limit) or coulomb (mu_s limit)")
    p.add_argument("--kt", type=float, default=DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM,
                   help="tangential stiffness, nN/um")
    p.add_argument("--mu-s", type=float, default=PAPER_MU_S,
                   help=f"sphere friction coefficient (coulomb; default {PAPER_MU_S}, the paper's)")
    p.add_argument("--fs0", type=float, default=0.0,
                   help="offset F_s0 of the Coulomb limit F_s0 + mu_s F_N, nN (coulomb; needs the "
                        "plugin backend)")
    p.add_argument("--tension", choices=TENSION_CONVENTIONS, default="offset",
                   help="Coulomb limit of a tensile contact with an offset: offset keeps "
                        "F_s0 + mu_s max(F_N, 0); lowers takes max(F_s0 + mu_s F_N, 0), the "
                        "paper's formula read literally (the same without --fs0)")
    p.add_argument("--tangential-backend", choices=BACKENDS, default="auto",
                   help="auto: the clayflow/table plugin wherever granular is not the paper's law "
                        "exactly (recorded with the reason); granular: table + pair granular; "
                        "plugin: the paper's law over the whole range")


def tangential(args):
    from clayflow.laws import TangentialLaw

    if args.tangential == "none":  # an offset or a tension convention is refused there
        return TangentialLaw(offset_nN=args.fs0, tension=args.tension)
    coulomb = args.tangential == "coulomb"
    return TangentialLaw(args.tangential, args.kt, args.mu_s if coulomb else 0.0,
                         offset_nN=args.fs0, tension=args.tension)


def add_shear_args(p):
    from clayflow.protocols.pair.shear import ShearProtocol as S

    add_scene_args(p, S)
    add_tangential_args(p)
    p.add_argument("--loads", type=floats, default=default(S, "loads_nN"),
                   help="normal loads, nN, comma-separated (positive pushes the platelets together)")
    p.add_argument("--direction", type=float, default=default(S, "direction_deg"),
                   help="shear direction to the platelets' lattice axes, deg")
    p.add_argument("--rotation", type=float, default=0.0,
                   help="rotation of the small platelet about the normal, deg")
    p.add_argument("--travel", type=float, default=default(S, "shear_travel_um"),
                   help="shear travel, um")
    p.add_argument("--steps", type=int, default=None,
                   help="shear steps per load (default: travel / (shear velocity x timestep))")
    p.add_argument("--timestep", type=float, default=None,
                   help="timestep, us (default: a safe fraction of the critical one)")


def shear(args):
    from clayflow.protocols.pair.shear import ShearProtocol

    big, small = platelets(args)
    return ShearProtocol(
        big=big, small=dataclasses.replace(small, rotation_deg=args.rotation), law=law(args),
        **pair_laws(args),
        tangential=tangential(args), tangential_backend=args.tangential_backend,
        loads_nN=args.loads, direction_deg=args.direction,
        shear_travel_um=args.travel, shear_steps=args.steps, timestep_us=args.timestep)


def run_dir(args) -> Path:
    """The run folder ``--runs-dir/--name`` (the name checked)."""
    from clayflow.store import check_run_name

    return Path(args.runs_dir) / check_run_name(args.name)


def add_run_folder_args(p, default_name: str) -> None:
    """--name, --runs-dir and --overwrite of a command that writes a run folder."""
    p.add_argument("--name", default=default_name,
                   help=f"run folder name under --runs-dir (default {default_name})")
    p.add_argument("--runs-dir", default="runs",
                   help="folder holding the run folders (default runs)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace a run folder holding other inputs (default: refuse; the same "
                        "inputs resume)")
