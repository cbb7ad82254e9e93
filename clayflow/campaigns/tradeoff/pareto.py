"""The Pareto front of (cost, error) points and the cheapest point that meets an accuracy."""

from __future__ import annotations

import math


def pareto_front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point beats in both cost and error (lower is better),
    in order of increasing cost. Points with a NaN are never on the front.

    >>> pareto_front([(1, 5), (2, 3), (3, 4), (4, 1)])
    [0, 1, 3]
    """
    finite = [i for i, (c, e) in enumerate(points) if math.isfinite(c) and math.isfinite(e)]
    front, best = [], math.inf
    for i in sorted(finite, key=lambda i: (points[i][0], points[i][1])):
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def cheapest_within(points: list[tuple[float, float]], tolerance: float) -> int | None:
    """Index of the cheapest point whose error is at most ``tolerance`` (None if none is).

    >>> cheapest_within([(1, 0.05), (2, 0.008), (3, 0.001)], 0.01)
    1
    """
    ok = [i for i, (c, e) in enumerate(points) if math.isfinite(e) and e <= tolerance]
    return min(ok, key=lambda i: points[i][0]) if ok else None
