"""The run index as a table: per kind, the inputs that tell runs apart and the headline
results (from each folder's summary), for ``clayflow runs``."""

from __future__ import annotations

import math

from clayflow.store.index import RunEntry, flatten

#: kind -> (column, dotted key in the inputs)
KEY_INPUTS = {
    "approach": [("interaction", "interaction"), ("control", "control"),
                 ("rotations", "rotations_deg"), ("arrangement", "big.arrangement"),
                 ("jitter", "big.jitter"), ("law", "laws.face-face.name")],
    "shear": [("loads nN", "loads_nN"), ("tangential", "tangential.face-face.kind"),
              ("mu_s", "tangential.face-face.mu_s"), ("direction deg", "direction_deg")],
    "two-spheres": [("tangential", "tangential.face-face.kind"),
                    ("backend", "tangential_backend")],
    "calibrate-normal": [("interaction", "base.interaction"), ("target", "target.source")],
    "calibrate-friction": [("target mu_p", "target_mu_p"),
                           ("target strength nN", "target_strength_nN")],
    "reproduce": [("paper settings", "paper")],
}
ASSEMBLY_INPUTS = [("steps", "n_steps"), ("source", "source.kind"),
                   ("platelets", "source.assembly.n_platelets")]
#: kind -> (column, dotted key in the summary, format)
HEADLINES = {
    "approach": [("h0 um", "across_cases.zero_force_separation_um.mean", ".5f"),
                 ("attraction nN", "across_cases.peak_attraction_nN.mean", ".4g"),
                 ("CV", "across_cases.peak_attraction_nN.cv", ".3f")],
    "shear": [("mu_p", "envelope.mu_p", ".4f"), ("strength nN", "envelope.intercept_nN", ".4g")],
    "calibrate-friction": [("mu_s", "mu_s", ".4f"), ("mu_p", "mu_p", ".4f"),
                           ("converged", "converged", "")],
    "calibrate-normal": [("error", "best.error_max", ".3g"), ("converged", "converged", "")],
}
ASSEMBLY_HEADLINES = [("solids fraction", "final_record.solids_fraction", ".4f"),
                      ("p kPa", "final_record.pressure_kPa", ".4g"),
                      ("coordination", "final_contacts.coordination", ".3f")]


def _value(data: dict, key: str, fmt: str = "") -> str:
    value = flatten(data).get(key)
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, list):
        return f"{len(value)} ({', '.join(f'{v:g}' for v in value[:3])}{', ...' if len(value) > 3 else ''})"
    return format(value, fmt) if fmt and isinstance(value, (int, float)) and not isinstance(value, bool) else str(value)


def key_inputs(entry: RunEntry) -> str:
    """The inputs that tell runs of this kind apart, as ``name=value`` pairs."""
    columns = ASSEMBLY_INPUTS if entry.kind.startswith("assembly") else KEY_INPUTS.get(entry.kind, [])
    return ", ".join(f"{name}={_value(entry.inputs, key)}" for name, key in columns
                     if _value(entry.inputs, key) != "-")


def headline(entry: RunEntry) -> str:
    """The run's headline results, from its summary."""
    columns = (ASSEMBLY_HEADLINES if entry.kind.startswith("assembly")
               else HEADLINES.get(entry.kind, []))
    return ", ".join(f"{name} {_value(entry.summary, key, fmt)}" for name, key, fmt in columns
                     if _value(entry.summary, key, fmt) != "-")


def index_lines(entries: list[RunEntry]) -> list[str]:
    """One line per run: name, kind, state (with the pid holding it), LAMMPS time of its own
    cases (s), date, key inputs, headline."""
    if not entries:
        return ["no run folders"]
    width = max(len(e.name) for e in entries)
    kinds = max(len(e.kind) for e in entries)
    lines = []
    for e in entries:
        state = e.state + (f" (pid {e.pid})" if e.pid else "")
        cost = "      -  " if e.lammps_s is None else f"{e.lammps_s:7.1f} s"
        lines.append(f"{e.name:<{width}}  {e.kind:<{kinds}}  {state:<18} {cost}  "
                     f"{e.made}  {key_inputs(e)}" + (f"  | {headline(e)}" if headline(e) else ""))
    return lines


def diff_lines(a: RunEntry, b: RunEntry, differences) -> list[str]:
    """What differs between two runs' inputs, one key a line; the resolved plan (derived from
    the inputs) is counted, not listed; long values are cut."""
    given = [d for d in differences if not d[0].startswith("plan.")]
    derived = len(differences) - len(given)
    if not differences:
        return [f"{a.name} and {b.name} have the same inputs"]
    width = max((len(key) for key, _, _ in given), default=5)
    lines = [f"{'input':<{width}}  {a.name}  |  {b.name}"]
    lines += [f"{key:<{width}}  {_short(va)}  |  {_short(vb)}" for key, va, vb in given]
    if derived:
        lines.append(f"(and {derived} entries of the plan derived from them)")
    return lines


def _short(value, width: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= width else text[:width - 3] + "..."
