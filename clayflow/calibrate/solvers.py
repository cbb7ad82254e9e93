"""Root finders for calibrations: each trial is a LAMMPS run, so they must need few of them."""

from __future__ import annotations

from typing import Callable

from ..errors import CalibrationError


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
