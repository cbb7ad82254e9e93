"""Root finders for calibrations: each trial is a LAMMPS run, so they must need few of them."""

from __future__ import annotations

from typing import Callable

import numpy as np

from clayflow.errors import CalibrationError


def _illinois(residual, a: float, fa: float, b: float, fb: float, tolerance: float,
              max_iterations: int) -> float:
    """Regula falsi (Illinois variant) on the bracket a, b (residuals fa, fb of opposite sign):
    it cannot leave the bracket and converges superlinearly on a nearly linear residual."""
    for _ in range(max_iterations):
        if min(abs(fa), abs(fb)) <= tolerance:
            break
        c = (a * fb - b * fa) / (fb - fa)
        fc = residual(c)
        if fc * fb < 0:
            a, fa = b, fb
        else:
            fa *= 0.5  # Illinois: the end that stays is weighted down
        b, fb = c, fc
    return a if abs(fa) < abs(fb) else b


def anchored_secant(residual: Callable[[float], float], x0: float, f0: float, x1: float,
                    tolerance: float, max_iterations: int, low: float, high: float) -> float:
    """x with |residual(x)| <= tolerance, by secant steps from a point already measured
    (``x0``, residual ``f0``) and a first guess ``x1``, then regula falsi (Illinois) once two
    points bracket the root.

    Where the residual is nearly linear (platelet friction against sphere friction, anchored at
    mu_s = 0) the second step lands within tolerance, so a calibration costs the anchor and two
    runs. Steps must stay in [low, high] and the residual must grow with x between the last
    two points; otherwise :class:`CalibrationError`. Returns the best x tried.

    >>> round(anchored_secant(lambda x: 0.9 * x - 0.25, 0.0, -0.25, 0.2, 1e-9, 5, 0.0, 1.0), 6)
    0.277778
    """
    f1 = residual(x1)
    tried = [(x0, f0), (x1, f1)]
    for _ in range(max_iterations):
        if min(abs(f0), abs(f1)) <= tolerance:
            break
        if f0 * f1 < 0:
            return _illinois(residual, x0, f0, x1, f1, tolerance, max_iterations)
        slope = (f1 - f0) / (x1 - x0)
        if not slope > 0:
            raise CalibrationError(f"the residual does not grow between {x0:.4g} ({f0:.4g}) and "
                                   f"{x1:.4g} ({f1:.4g}): no secant step")
        x2 = x1 - f1 / slope
        if not low <= x2 <= high:
            raise CalibrationError(f"the secant step leads to {x2:.4g}, outside the bracket "
                                   f"[{low:g}, {high:g}]; widen the bracket")
        x0, f0, x1, f1 = x1, f1, x2, residual(x2)
        tried.append((x1, f1))
    return min(tried, key=lambda point: abs(point[1]))[0]


def broyden(residual: Callable[[np.ndarray], np.ndarray], x0, f0, jacobian, max_iterations: int,
            lower=None) -> np.ndarray:
    """x with every |residual(x)_i| <= 1, by Broyden's method from x0 (residual f0 there).

    Scale each residual by its tolerance, so 1 means "within tolerance". ``jacobian`` is a
    first estimate of d residual / dx (e.g. secant slopes from a 1-D search and a physical
    estimate); each step's rank-one ("good" Broyden) update corrects it, so a nearly linear
    problem converges in about one step per unknown. Steps are clipped at ``lower``. Returns
    the best x tried (smallest max |residual|); raises :class:`CalibrationError` when the
    Jacobian is singular or a step stays stuck at the bounds (the target is unreachable
    there). The caller judges convergence from the residuals it recorded.

    >>> f = lambda x: np.array([2 * x[0] + x[1] - 3.0, x[0] - x[1] + 0.5]) / 1e-6
    >>> x = broyden(f, [0.0, 0.0], f([0.0, 0.0]), [[2e6, 1e6], [1e6, -1e6]], 5)
    >>> [round(float(v), 6) for v in x]
    [0.833333, 1.333333]
    """
    x = np.asarray(x0, float)
    f = np.asarray(f0, float)
    jac = np.array(jacobian, float)
    best = (np.abs(f).max(), x)
    for _ in range(max_iterations):
        if np.abs(f).max() <= 1.0:
            break
        try:
            step = -np.linalg.solve(jac, f)
        except np.linalg.LinAlgError:
            raise CalibrationError("the Jacobian estimate is singular: the unknowns do not "
                                   "move the targets independently") from None
        x_new = x + step if lower is None else np.maximum(x + step, lower)
        if np.allclose(x_new, x, rtol=1e-12, atol=0.0):
            raise CalibrationError(f"the step from {np.round(x, 6).tolist()} leaves the bounds "
                                   f"{np.asarray(lower).tolist()}: the target lies beyond them")
        f_new = np.asarray(residual(x_new), float)
        dx, df = x_new - x, f_new - f
        jac += np.outer(df - jac @ dx, dx) / float(dx @ dx)
        x, f = x_new, f_new
        if np.abs(f).max() < best[0]:
            best = (np.abs(f).max(), x)
    return best[1]
