"""The frictionless unilateral contact problem shared by both hysteresis solvers.

Polonsky & Keer's constrained conjugate gradient (Wear 231 (1999) 206), load-controlled:
minimise 1/2 x.A x - x.z over x >= 0 with sum x = total, for a symmetric positive definite
compliance operator A. The spectral solver applies A by FFT (pressures on a periodic grid), the
FE solver as a dense matrix (nodal forces); the iteration is the same.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np


def constrained_cg(apply: Callable[[np.ndarray], np.ndarray], z: np.ndarray, total: float,
                   start: np.ndarray | None = None, tol: float = 1e-10, max_iter: int = 200,
                   gradient_floor: float = 0.0,
                   precondition: Callable[[np.ndarray], np.ndarray] | None = None) -> tuple[np.ndarray, int, float]:
    """Returns (x, iterations, last relative change sum|x - x_old| / total).

    The gap is A x - z - d >= 0, d the mean of A x - z over the contact. The iteration stops when
    the relative change falls below ``tol``, when the gradient vanishes, or when its rms over the
    contact falls below ``gradient_floor`` with no point left out of contact below the profile.

    ``precondition``: a symmetric positive definite M applied to the gradient (zero outside the
    contact); the search direction is then the contact part of M g with its mean removed, i.e.
    preconditioned CG on the contact set with the load constraint, the rest of the iteration
    (projection, overlap push, restarts) unchanged."""
    n = z.size
    x = np.full(n, total / n) if start is None else np.maximum(np.array(start, dtype=float), 0.0)
    if not x.sum() > 0.0:
        x[:] = total / n
    x *= total / x.sum()
    t = np.zeros(n)
    dot_old, conjugate, change, it = 1.0, False, math.inf, 0
    for it in range(1, max_iter + 1):
        g = apply(x) - z                    # gradient of the energy = gap - d
        S = x > 0.0
        g -= g[S].mean()                    # now the gap, up to the contact's mean
        gS = g[S]
        G = float(gS @ gS)
        if precondition is None:
            direction, dot = gS, G
        else:
            masked = np.zeros(n)
            masked[S] = gS
            direction = precondition(masked)[S]
            direction -= direction.mean()       # keeps the load: sum of the step over the contact = 0
            dot = float(gS @ direction)
        t[S] = direction + (dot / dot_old) * t[S] if conjugate else direction
        t[~S] = 0.0
        dot_old = dot
        if G == 0.0 or (gradient_floor > 0.0 and math.sqrt(G / max(1, S.sum())) < gradient_floor
                        and not ((~S) & (g < 0.0)).any()):
            change = 0.0
            break
        r = apply(t)
        r -= r[S].mean()
        denominator = float(r[S] @ t[S])
        if not denominator > 0.0:
            break
        step = float(gS @ t[S]) / denominator
        x_old = x.copy()
        x[S] -= step * t[S]
        np.maximum(x, 0.0, out=x)
        overlap = (x == 0.0) & (g < 0.0)    # out of contact but below the substrate: push there
        if overlap.any():
            conjugate = False
            x[overlap] -= step * g[overlap]
        else:
            conjugate = True
        x *= total / x.sum()
        change = float(np.abs(x - x_old).sum() / total)
        if change < tol:
            break
    return x, it, change
