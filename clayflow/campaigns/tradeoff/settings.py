"""Method knobs: named changes to a base protocol, so a sweep is a list of plain dicts.

A :class:`Setting` maps knob names to values; :func:`apply_setting` turns a base protocol
into the protocol of that setting. Knobs that change the platelets' sphere density
(``spacing_um``) scale the law by (l / l_base)^4, which keeps the continuum platelet curve
2 pi n^2 D E(D) unchanged (n ~ 1/l^2): the platelets then model the same platelet law, and
what changes is only how well the spheres resolve it.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

from clayflow.errors import ParameterError
from clayflow.laws.scaled import ScaledLaw, widened

Setting = dict


def _both(protocol, **spec_changes):
    return replace(protocol, big=replace(protocol.big, **spec_changes),
                   small=replace(protocol.small, **spec_changes))


def _spacing(protocol, spacing_um: float):
    factor = (spacing_um / protocol.big.spacing_um) ** 4
    laws = {name: (ScaledLaw(law, factor) if law is not None else None)
            for name, law in (("law", protocol.law), ("edge_face_law", protocol.edge_face_law),
                              ("edge_edge_law", protocol.edge_edge_law))}
    return replace(_both(protocol, spacing_um=float(spacing_um)), **laws)


def _timestep_fraction(protocol, fraction: float):
    critical = protocol.plan.timestep["critical_timestep_us"]
    return replace(protocol, timestep_us=float(fraction) * critical)


def _velocity_factor(protocol, factor: float):
    return replace(protocol, drive_velocity_um_per_us=float(factor) * protocol.plan.drive_velocity_um_per_us,
                   n_steps=None)


#: knob name -> (protocol, value) -> protocol
KNOBS: dict[str, Callable] = {
    "method": lambda p, v: replace(p, method=str(v)),
    "crop": lambda p, v: replace(p, crop=bool(v)),
    "timestep_fraction": _timestep_fraction,
    "velocity_factor": _velocity_factor,
    "table_points": lambda p, v: replace(p, table_points=int(v)),
    "scan_points": lambda p, v: replace(p, scan_points=int(v)),
    "relax_steps": lambda p, v: replace(p, relax_steps=int(v)),
    "jitter": lambda p, v: _both(p, jitter=float(v)),
    "arrangement": lambda p, v: _both(p, arrangement=str(v)),
    "spacing_um": _spacing,
    "law_width": lambda p, v: replace(p, law=widened(p.law, float(v))),
}


def apply_setting(base, setting: Setting):
    """The protocol of one setting: the knobs applied in a fixed order (geometry and law
    first, then method, then the knobs that read the resolved plan)."""
    order = ["spacing_um", "arrangement", "jitter", "law_width", "table_points", "method",
             "crop", "scan_points", "relax_steps", "timestep_fraction", "velocity_factor"]
    unknown = set(setting) - set(order)
    if unknown:
        raise ParameterError("setting", sorted(unknown)[0], "one of " + ", ".join(order))
    protocol = base
    for name in order:
        if name in setting:
            protocol = KNOBS[name](protocol, setting[name])
    return protocol


def setting_label(setting: Setting) -> str:
    """A short, file-name-safe label, e.g. 'method=static,crop=1'."""
    def fmt(v):
        return f"{v:g}" if isinstance(v, float) else str(int(v) if isinstance(v, bool) else v)
    return ",".join(f"{k}={fmt(v)}" for k, v in setting.items()) or "base"
