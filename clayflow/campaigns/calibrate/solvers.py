"""Root finders for calibrations: each trial is a LAMMPS run, so they must need few of them."""

from __future__ import annotations

from typing import Callable

import numpy as np

from clayflow.errors import CalibrationError


def illinois(residual: Callable[[float], float], low: float, high: float, tolerance: float,
             max_iterations: int) -> float:
    """x in [low, high] with |residual(x)| <= tolerance, by regula falsi (Illinois variant).

    It keeps a bracket, so it cannot run away, and converges superlinearly when the residual is
    nearly linear (as platelet friction is in the sphere friction). Returns the best x tried;
    raises :class:`CalibrationError` if the ends do not bracket a root. The caller judges
    convergence from the residuals it recorded.

    >>> round(illinois(lambda x: x * x - 2.0, 0.0, 2.0, 1e-9, 50), 6)
    1.414214
    """
    f_low, f_high = residual(low), residual(high)
    if f_low * f_high > 0:
        raise CalibrationError(f"the target is not bracketed: the residual is {f_low:.4g} at "
                               f"{low:g} and {f_high:.4g} at {high:g} (same sign); widen the bracket")
    a, fa, b, fb = low, f_low, high, f_high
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
