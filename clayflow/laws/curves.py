"""Metrics of platelet force curves (normal force against separation h), their spread, and
the points a scan places along them (numpy only)."""

from __future__ import annotations

import math

import numpy as np

#: separations below -this count as interpenetration (dump positions are float32 in MDAnalysis)
INTERPENETRATION_TOLERANCE_UM = 1e-6
METRICS = ["zero_force_separation_um", "peak_attraction_nN", "peak_attraction_separation_um",
           "peak_repulsion_nN", "peak_repulsion_separation_um", "min_separation_um"]


def curve_metrics(separation_um, force_nN) -> dict:
    """Metrics of one approach curve, samples in approach order (h decreasing).

    zero-force separation: the innermost h where the force turns from attractive (< 0) to
    repulsive (>= 0) as h falls, linearly interpolated (NaN if the curve never attracts);
    peak attraction: the most negative force; peak repulsion: the largest force outside the
    zero-force separation (the barrier; NaN where nothing repels there); min separation: the
    smallest h reached.
    """
    h = np.asarray(separation_um, float)
    f = np.asarray(force_nN, float)
    zero = math.nan
    for i in range(len(f) - 1, 0, -1):
        if f[i - 1] < 0.0 <= f[i]:
            zero = float(h[i - 1] + (h[i] - h[i - 1]) * (0.0 - f[i - 1]) / (f[i] - f[i - 1]))
            break
    i_att = int(np.argmin(f))
    outside = h > (zero if math.isfinite(zero) else h[i_att])
    i_rep = int(np.flatnonzero(outside)[np.argmax(f[outside])]) if outside.any() else None
    if i_rep is not None and f[i_rep] > 0.0:
        rep, rep_h = float(f[i_rep]), float(h[i_rep])
    else:  # nothing repels out there: no barrier (not the rounding noise of a zero tail)
        rep, rep_h = math.nan, math.nan
    return {"zero_force_separation_um": zero,
            "peak_attraction_nN": float(f[i_att]) if f[i_att] < 0 else math.nan,
            "peak_attraction_separation_um": float(h[i_att]) if f[i_att] < 0 else math.nan,
            "peak_repulsion_nN": rep, "peak_repulsion_separation_um": rep_h,
            "min_separation_um": float(h.min()),
            "interpenetration": bool(h.min() < -INTERPENETRATION_TOLERANCE_UM)}


def spread_metrics(per_case: list[dict]) -> dict:
    """Across cases (rotations, offsets): mean, std, spread (max - min) and CV = std/|mean| of each metric."""
    out = {}
    for name in METRICS:
        values = np.array([m[name] for m in per_case], float)
        finite = values[np.isfinite(values)]
        if finite.size == 0:
            out[name] = {"mean": None, "std": None, "spread": None, "cv": None, "n": 0}
            continue
        mean, std = float(finite.mean()), float(finite.std(ddof=1)) if finite.size > 1 else 0.0
        out[name] = {"mean": mean, "std": std, "spread": float(finite.max() - finite.min()),
                     "cv": std / abs(mean) if mean != 0 else None, "n": int(finite.size)}
    out["interpenetrating_cases"] = int(sum(m["interpenetration"] for m in per_case))
    return out


def outliers(per_case: dict, metric: str = "zero_force_separation_um",
             relative: float = 0.05) -> list[str]:
    """Cases whose metric differs from the median over cases by more than ``relative``."""
    values = {tag: m[metric] for tag, m in per_case.items() if math.isfinite(m[metric])}
    if not values:
        return []
    median = float(np.median(list(values.values())))
    return [tag for tag, v in values.items() if abs(v - median) > relative * abs(median)]


def curve_difference(separation_um, force_nN, ref_separation_um, ref_force_nN,
                     beyond_um: float | None = None, scale_nN: float | None = None) -> float:
    """max |F - F_ref(h)| / scale over the samples with h >= ``beyond_um`` (default: the
    reference's zero-force separation, i.e. outside the steep contact branch, where a tiny
    shift in h changes F by orders of magnitude more than the features a user compares);
    the scale defaults to the reference's largest |F| there.

    The reference is interpolated linearly at the curve's separations; samples outside its
    range are ignored.
    """
    h, f = np.asarray(separation_um, float), np.asarray(force_nN, float)
    hr, fr = np.asarray(ref_separation_um, float), np.asarray(ref_force_nN, float)
    order = np.argsort(hr)
    hr, fr = hr[order], fr[order]
    if beyond_um is None:
        beyond_um = _outside_contact(hr, fr)
    keep = (h >= beyond_um) & (h >= hr.min()) & (h <= hr.max())
    ref_keep = hr >= beyond_um
    if not keep.any() or not ref_keep.any():
        return math.nan
    scale = scale_nN or max(float(np.abs(fr[ref_keep]).max()), 1e-300)
    return float(np.abs(f[keep] - np.interp(h[keep], hr, fr)).max() / scale)


def curve_distance(separation_um, force_nN, ref_separation_um, ref_force_nN) -> float:
    """Symmetric :func:`curve_difference`: the larger of curve-vs-reference and
    reference-vs-curve outside the reference's contact branch, relative to the reference's
    largest force there, so a coarsely sampled curve that misses a feature counts as far."""
    hr, fr = np.asarray(ref_separation_um, float), np.asarray(ref_force_nN, float)
    beyond = _outside_contact(hr, fr)
    scale = max(float(np.abs(fr[hr >= beyond]).max(initial=0.0)), 1e-300)
    both = [curve_difference(separation_um, force_nN, hr, fr, beyond, scale),
            curve_difference(hr, fr, separation_um, force_nN, beyond, scale)]
    finite = [v for v in both if math.isfinite(v)]
    return max(finite) if finite else math.nan


def _outside_contact(h: np.ndarray, f: np.ndarray) -> float:
    """Where the contact branch ends: the zero-force separation, or the smallest h."""
    zero = curve_metrics(h, f)["zero_force_separation_um"] if h.size > 1 else math.nan
    return zero if math.isfinite(zero) else float(np.min(h))

def narrowest_feature(h: np.ndarray, f: np.ndarray, significant: float = 0.01) -> float:
    """Smallest distance (um) between successive landmarks of a curve: its extrema and zero
    crossings where the force exceeds ``significant`` of the feature scale (the largest force
    outside the contact branch), so numerical noise in the tails never counts. A quarter of
    the range if there are fewer than two landmarks."""
    outside = f[h >= h[np.argmin(f)]] if (f < 0).any() else f
    scale = max(float(np.abs(outside).max()), 1e-300)
    big = np.abs(f) > significant * scale
    turns = np.flatnonzero((np.diff(np.sign(np.diff(f))) != 0) & big[1:-1]) + 1
    crossings = np.flatnonzero((np.sign(f[:-1]) * np.sign(f[1:]) < 0) & big[:-1] & big[1:])
    marks = np.unique(np.concatenate([h[turns], h[crossings]]))
    gaps = np.diff(marks)
    gaps = gaps[gaps > 1e-9]
    return float(gaps.min()) if gaps.size else float(np.ptp(h) / 4.0)


def scan_separations(h: np.ndarray, f: np.ndarray, start: float, end: float, n: int) -> np.ndarray:
    """n separations from start down to end, spaced evenly along the arc length of the
    continuum curve (h / range, F / feature scale) so that peaks and the zero crossing get
    points; the steep contact branch is clipped at twice the feature scale."""
    outside = f[h >= h[np.argmin(f)]] if (f < 0).any() else f
    scale = max(float(np.abs(outside).max()), 1e-300)
    y = np.clip(f / scale, -2.0, 2.0)
    x = (h - h.min()) / max(np.ptp(h), 1e-300)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    arc += np.linspace(0.0, 0.25 * arc[-1], arc.size)  # a floor of evenly spread points
    targets = np.linspace(arc[0], arc[-1], n)
    points = np.interp(targets, arc, h)
    points[0], points[-1] = end, start
    return np.sort(points)[::-1]
