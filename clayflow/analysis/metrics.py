"""Metrics of approach curves (normal force against separation) and their spread."""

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
    zero-force separation (the barrier); min separation: the smallest h reached.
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
    if outside.any():
        i_rep = int(np.flatnonzero(outside)[np.argmax(f[outside])])
        rep, rep_h = float(f[i_rep]), float(h[i_rep])
    else:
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
