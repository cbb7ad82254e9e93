"""``clayflow assembly``: build many-platelet assemblies and run protocols on them.

    clayflow assembly build --platelets 200 --box z-walls --aspect 1,1,2 --name bed
    clayflow assembly run settle --from runs/bed --name bed-settled
    clayflow assembly run compress-1d --from runs/bed-settled --stop-stress 30 --np 2

Every command writes a run folder (statepoint, status, deck, raw, curves, fabric, summary,
figures, report); ``--deck-only`` writes the standalone deck without running it. Rerunning
the same command resumes an unfinished run from its newest checkpoint. Defaults are the
dataclasses' own (:mod:`clayflow.protocols.assembly_base` and the protocol modules).
"""

from __future__ import annotations

from pathlib import Path

from . import cli as base
from .errors import ParameterError

#: command-line protocol name -> (module, class)
PROTOCOLS = {
    "settle": ("assembly_settle", "SettleProtocol"),
    "compress-iso": ("assembly_compress", "IsotropicCompression"),
    "compress-1d": ("assembly_compress", "OedometricCompression"),
    "shear": ("assembly_shear", "SampleShear"),
    "nve": ("assembly_nve", "FreeDynamics"),
}


def _protocol_class(name: str):
    import importlib

    module, cls = PROTOCOLS[name]
    return getattr(importlib.import_module(f"clayflow.protocols.{module}"), cls)


def add_assembly_commands(sub) -> None:
    """The ``assembly`` command and its subcommands ``build``, ``run <protocol>``."""
    p = sub.add_parser("assembly", help="many-platelet assemblies on fix rigid/small: build one, "
                                        "run settle, compression, shear on it")
    asub = p.add_subparsers(dest="assembly_command", required=True)
    q = asub.add_parser("build", help="build an assembly: a data file and a standalone deck, "
                                      "checked by LAMMPS (run 0)")
    _add_build_args(q)
    _add_common_args(q, default_name="assembly")
    q.set_defaults(func=cmd_assembly_build)
    q = asub.add_parser("run", help="run a protocol on an assembly run folder")
    psub = q.add_subparsers(dest="assembly_protocol", required=True)
    for name in PROTOCOLS:
        r = psub.add_parser(name, help=_protocol_class(name).__doc__.splitlines()[0])
        r.add_argument("--from", dest="source", required=True,
                       help="the run folder to start from (a build or an earlier protocol), "
                            "a path or a run name in --runs-dir")
        _add_run_args(r, _protocol_class(name))
        _PROTOCOL_ARGS[name](r, _protocol_class(name))
        _add_common_args(r, default_name=name)
        r.set_defaults(func=cmd_assembly_run)


def _add_build_args(p) -> None:
    from .scenes.assembly import BOUNDARIES, DISTRIBUTIONS, FABRICS, AssemblySpec, default_platelet
    from .geometry.platelet import ARRANGEMENTS

    spec, platelet = AssemblySpec, default_platelet()
    p.add_argument("--platelets", type=int, default=base._default(spec, "n_platelets"),
                   help="number of platelets")
    p.add_argument("--distribution", choices=list(DISTRIBUTIONS),
                   default=base._default(spec, "distribution"), help="platelet diameters")
    p.add_argument("--diameter", type=base._floats, default=base._default(spec, "diameter"),
                   help="um: D (fixed), LO,HI (uniform) or MEDIAN,SIGMA,LO,HI (lognormal)")
    p.add_argument("--fabric", choices=FABRICS, default=base._default(spec, "fabric"),
                   help="random normals, or aligned: Fisher about z with --kappa")
    p.add_argument("--kappa", type=float, default=base._default(spec, "kappa"),
                   help="Fisher concentration of the aligned fabric (0 random, 20 bedded)")
    p.add_argument("--box", choices=list(BOUNDARIES), default=base._default(spec, "boundary"),
                   help="periodic; z-walls (floor and lid, periodic sides); walls (all six faces)")
    p.add_argument("--solids-fraction", type=float, default=base._default(spec, "solids_fraction"),
                   help="initial solids fraction (random sequential addition reaches a few %%)")
    p.add_argument("--aspect", type=base._floats, default=base._default(spec, "box_aspect"),
                   metavar="AX,AY,AZ", help="box edge ratios at that solids fraction")
    p.add_argument("--box-size", type=base._floats, default=None, metavar="LX,LY,LZ",
                   help="box edges, um (instead of --solids-fraction and --aspect)")
    p.add_argument("--min-distance", type=float, default=None,
                   help="closest sphere centres of two platelets, um (default: the laws' cutoff)")
    p.add_argument("--thickness", type=float, default=platelet.thickness_um,
                   help="platelet thickness = sphere diameter, um")
    p.add_argument("--spacing", type=float, default=platelet.spacing_um, help="sphere spacing l, um")
    p.add_argument("--arrangement", choices=ARRANGEMENTS, default=platelet.arrangement)
    p.add_argument("--jitter", type=float, default=platelet.jitter,
                   help="jitter as a fraction of the spacing (assembly default 0.8: no residual "
                        "lattice order)")
    p.add_argument("--seed", type=int, default=base._default(spec, "seed"))
    base._add_law_args(p)
    base._add_tangential_args(p)


def _add_run_args(p, cls) -> None:
    """Options every assembly protocol has."""
    p.add_argument("--steps", type=int, default=base._default(cls, "n_steps"), help="run length")
    p.add_argument("--timestep", type=float, default=None,
                   help="us (default: 0.4 x the critical step of the stiffest mode)")
    p.add_argument("--damping-time", type=float, default=base._default(cls, "damping_time_us"),
                   help="drag time of fix viscous, us")
    p.add_argument("--checkpoint-every", type=int, default=None,
                   help="steps between checkpoints, even (default: 10 per run of 20000+ steps; 0 none)")
    p.add_argument("--dump-every", type=int, default=None, help="steps between snapshots (0 none)")
    p.add_argument("--record-every", type=int, default=None, help="steps between record rows")
    p.add_argument("--np", dest="nprocs", type=int, default=1,
                   help="MPI ranks: 1 runs in-process, N > 1 runs mpirun -np N lmp -in")
    p.add_argument("--chunk-steps", type=int, default=2000, help="in-process chunk length")
    base._add_law_args(p)
    base._add_tangential_args(p)


def _stage_args(p, cls) -> None:
    p.add_argument("--control", choices=("strain", "stress"), default=base._default(cls, "control"))
    p.add_argument("--strain-rate", type=float, default=base._default(cls, "strain_rate_per_us"),
                   help="1/us, negative compresses")
    p.add_argument("--stress-start", type=float, default=base._default(cls, "stress_start_kPa"),
                   help="stress control: first target, kPa")
    p.add_argument("--stress-ratio", type=float, default=base._default(cls, "stress_ratio"),
                   help="stress control: target ratio between stages")
    p.add_argument("--stress-max", type=float, default=base._default(cls, "stress_max_kPa"),
                   help="stress control: highest target, kPa")
    p.add_argument("--stage-steps", type=int, default=base._default(cls, "stage_steps"))
    p.add_argument("--gain", type=float, default=base._default(cls, "gain_per_kPa_us"),
                   help="servo gain, 1/(kPa us)")
    p.add_argument("--max-rate", type=float, default=base._default(cls, "max_rate_per_us"),
                   help="servo rate cap, 1/us")


def _settle_args(p, cls) -> None:
    p.add_argument("--body-accel", type=float, default=base._default(cls, "body_accel_um_per_us2"),
                   help="accelerated gravity, um/us^2")
    p.add_argument("--wall-stiffness", type=float, default=base._default(cls, "wall_stiffness"),
                   help="harmonic wall stiffness, nN/um")


def _oedo_args(p, cls) -> None:
    _stage_args(p, cls)
    p.add_argument("--stop-stress", type=float, default=None,
                   help="strain control: stop at this lid stress, kPa")
    p.add_argument("--lid-gap", type=float, default=base._default(cls, "lid_gap_um"),
                   help="lid start above the top sphere surface, um")
    p.add_argument("--wall-stiffness", type=float, default=base._default(cls, "wall_stiffness"),
                   help="harmonic wall stiffness, nN/um")


def _shear_args(p, cls) -> None:
    p.add_argument("--control", choices=("volume", "normal-stress"),
                   default=base._default(cls, "control"))
    p.add_argument("--shear-rate", type=float, default=base._default(cls, "shear_rate_per_us"),
                   help="engineering shear rate, 1/us")
    p.add_argument("--normal-stress", type=float, default=base._default(cls, "normal_stress_kPa"),
                   help="normal-stress control: P_zz, kPa")
    p.add_argument("--gain", type=float, default=base._default(cls, "gain_per_kPa_us"))
    p.add_argument("--max-rate", type=float, default=base._default(cls, "max_rate_per_us"))


def _nve_args(p, cls) -> None:
    p.add_argument("--temperature", type=float, default=base._default(cls, "temperature_K"),
                   help="initial sphere velocities, K (rigid/small averages them per body)")


_PROTOCOL_ARGS = {"settle": _settle_args, "compress-iso": _stage_args, "compress-1d": _oedo_args,
                  "shear": _shear_args, "nve": _nve_args}


def _add_common_args(p, default_name: str) -> None:
    p.add_argument("--name", default=default_name, help="run folder name under --runs-dir")
    p.add_argument("--runs-dir", default="runs")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--deck-only", action="store_true",
                   help="write the run folder and its standalone deck, do not run it")


def _laws(args) -> dict:
    return {"law": base._law(args), **base._pair_laws(args), "tangential": base._tangential(args),
            "tangential_backend": args.tangential_backend}


def _spec(args):
    from dataclasses import replace

    from .scenes.assembly import AssemblySpec, default_platelet

    platelet = replace(default_platelet(), thickness_um=args.thickness, spacing_um=args.spacing,
                       arrangement=args.arrangement, jitter=args.jitter)
    return AssemblySpec(n_platelets=args.platelets, platelet=platelet,
                        distribution=args.distribution, diameter=args.diameter,
                        fabric=args.fabric, kappa=args.kappa, boundary=args.box,
                        solids_fraction=args.solids_fraction, box_aspect=args.aspect,
                        box_um=args.box_size, min_centre_distance_um=args.min_distance,
                        seed=args.seed)


def _source(args) -> str:
    path = Path(args.source)
    if not path.exists() and (Path(args.runs_dir) / args.source).exists():
        path = Path(args.runs_dir) / args.source
    if not path.is_dir():
        raise ParameterError("--from", args.source, "an existing assembly run folder")
    return str(path)


def _run_options(args, cls) -> dict:
    names = {"steps": "n_steps", "timestep": "timestep_us", "damping_time": "damping_time_us",
             "checkpoint_every": "checkpoint_every", "dump_every": "dump_every",
             "record_every": "record_every", "control": "control",
             "strain_rate": "strain_rate_per_us", "stress_start": "stress_start_kPa",
             "stress_ratio": "stress_ratio", "stress_max": "stress_max_kPa",
             "stage_steps": "stage_steps", "gain": "gain_per_kPa_us", "max_rate": "max_rate_per_us",
             "stop_stress": "stop_stress_kPa", "lid_gap": "lid_gap_um",
             "wall_stiffness": "wall_stiffness", "body_accel": "body_accel_um_per_us2",
             "shear_rate": "shear_rate_per_us", "normal_stress": "normal_stress_kPa",
             "temperature": "temperature_K"}
    fields = cls.__dataclass_fields__
    return {field: getattr(args, option) for option, field in names.items()
            if hasattr(args, option) and field in fields}


def cmd_assembly_build(args) -> None:
    from .protocols.assembly_build import BuildAssembly

    _run(args, BuildAssembly(source=_spec(args), **_laws(args)))


def cmd_assembly_run(args) -> None:
    cls = _protocol_class(args.assembly_protocol)
    _run(args, cls(source=_source(args), **_laws(args), **_run_options(args, cls)))


def _run(args, protocol) -> None:
    from .protocols.runner import open_run_folder

    run_dir = base._run_dir(args)
    if args.deck_only:
        protocol.check()
        with open_run_folder(protocol, run_dir, args.overwrite) as folder:
            protocol.write_deck(folder.deck)
        print(f"deck written to {folder.deck}: run it there with  lmp -in in.{protocol.kind}.lmp  "
              f"(or mpirun -np N lmp -in ...; outputs go to {folder.raw}); then  "
              f"clayflow analyze {run_dir}")
        return
    result = protocol.run(run_dir, overwrite=args.overwrite,
                          nprocs=getattr(args, "nprocs", 1),
                          chunk_steps=getattr(args, "chunk_steps", 2000))
    print_assembly_summary(run_dir, result.analysis)


def print_assembly_summary(run_dir, analysis) -> None:
    """The end state of an assembly run in a few lines."""
    s = analysis.summary()
    last, c, q = s["final_record"], s["final_contacts"], s["final_orientation"]
    print(f"{s['kind']}: {s['start']['n_platelets']} platelets, {s['start']['n_spheres']} spheres; "
          f"solids fraction {last['solids_fraction']:.4f}, void ratio {last['void_ratio']:.4f}, "
          f"mean stress {last['pressure_kPa']:.4g} kPa"
          + (f", lid stress {last['lid_stress_kPa']:.4g} kPa" if "lid_stress_kPa" in last else ""))
    f = c["fractions"]
    print(f"contacts {c['n_contacts']} (FF {f['FF']:.3f}, EF {f['EF']:.3f}, EE {f['EE']:.3f}), "
          f"coordination {c['coordination']:.3f}; orientation S_z {q['S_z']:.3f}, eigenvalues "
          + ", ".join(f"{v:.3f}" for v in q["eigenvalues"]))
    costs = s.get("costs") or {}
    if costs:
        print(f"cost {costs['ms_per_step']:.3g} ms/step on {costs['procs']} rank(s): "
              f"{costs['us_per_platelet_step']:.3g} us per platelet-step, "
              f"{costs['ns_per_sphere_step']:.3g} ns per sphere-step")
    print(f"run folder: {run_dir} (curves.csv, fabric.csv, summary.json, figures/, report.md)")
