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


#: A x is carried from step to step as A x - step A t (A t is computed anyway) while no point is
#: clipped at zero or pushed out of an overlap (then the step is not the linear one), and computed
#: afresh after this many carried steps, so that round-off cannot accumulate: one application of A
#: per iteration instead of two once the contact set has settled.
EXACT_EVERY = 16

#: A step that clips or pushes at most this many points carries A x with those columns of A
#: added (``apply_columns``) instead of applying A afresh: a column is one pass over n numbers, an
#: application of a spectral operator two FFTs (about 2 n log2 n); measured at 65536 points
#: 0.045 ms a column against 3.5 ms an FFT pair. The spectral solver passes 2 log2 n.
SPARSE_CORRECTION_POINTS = 16


def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """a . b without BLAS: numpy's dot of two vectors goes to a threaded BLAS ddot whose threads
    spin against each other (and the solver's worker processes) on a busy machine; measured on the
    sample granite's 65,536-point sub-problems it took longer than the FFTs. einsum is one loop."""
    return float(np.einsum("i,i->", a, b))


def constrained_cg(apply: Callable[[np.ndarray], np.ndarray], z: np.ndarray, total: float,
                   start: np.ndarray | None = None, tol: float = 1e-10, max_iter: int = 200,
                   gradient_floor: float = 0.0,
                   precondition: Callable[[np.ndarray], np.ndarray] | None = None,
                   exact_every: int = EXACT_EVERY,
                   apply_columns: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
                   sparse_points: int = 0, min_iter: int = 1,
                   memory: dict | None = None) -> tuple[np.ndarray, int, float]:
    """Returns (x, iterations, last relative change sum|x - x_old| / total).

    The gap is A x - z - d >= 0, d the mean of A x - z over the contact. The iteration stops when
    the relative change falls below ``tol``, when the gradient vanishes, or when its rms over the
    contact falls below ``gradient_floor`` with no point left out of contact below the profile.

    ``precondition``: a symmetric positive definite M applied to the gradient (zero outside the
    contact); the search direction is then the contact part of M g with its mean removed, i.e.
    preconditioned CG on the contact set with the load constraint, the rest of the iteration
    (projection, overlap push, restarts) unchanged.

    The contact set S is held as a 0/1 mask multiplied in, not as an index (a gather of every
    vector on S each step cost more than the FFTs of the spectral operator): vectors restricted to
    S are full-length with zeros outside. ``exact_every``: see ``EXACT_EVERY`` (1: A x afresh at
    every step, the plain iteration).

    ``apply_columns(indices, values)``: A d for a d that is zero but at ``indices`` (the sum of
    those columns of A; a circulant's are shifted copies of one kernel). With it A x is carried
    through a step that clips or pushes a few points (at most ``sparse_points``, default
    ``SPARSE_CORRECTION_POINTS``) as A x - step A t + A d, d the clip and push at those points,
    instead of applied afresh. ``min_iter``: the change stops the iteration only from this
    iteration on (a warm start's first steps can be small far from the minimiser).

    ``memory``: a dict carried from one call to the next with the same ``apply``: the first
    direction is made conjugate to the last call's (``_conjugate_to_last``)."""
    n = z.size
    sparse_points = sparse_points or SPARSE_CORRECTION_POINTS
    x = np.full(n, total / n) if start is None else np.maximum(np.array(start, dtype=float), 0.0)
    if not x.sum() > 0.0:
        x[:] = total / n
    x *= total / x.sum()
    t = np.zeros(n)
    x_old = np.empty(n)
    Ax = apply(x)
    carried = 0
    dot_old, conjugate, change, it = 1.0, False, math.inf, 0
    for it in range(1, max_iter + 1):
        g = Ax - z                          # gradient of the energy = gap - d
        S = x > 0.0
        mask = S.astype(float)
        count = float(np.count_nonzero(S))
        g -= _dot(g, mask) / count        # now the gap, up to the contact's mean
        gS = g * mask
        G = _dot(gS, gS)
        if precondition is None:
            direction, dot = gS, G
        else:
            direction = precondition(gS)
            direction -= _dot(direction, mask) / count  # keeps the load: the step sums to 0 over S
            direction *= mask
            dot = _dot(gS, direction)
        if conjugate and dot_old > 0.0:  # a vanished last direction (rounding on a few contact points): restart
            t *= dot / dot_old
            t += direction
            t *= mask
        else:
            t[:] = direction
            if it == 1 and memory is not None and "t" in memory:
                _conjugate_to_last(t, direction, memory, mask, count)
        dot_old = dot
        if G == 0.0 or (gradient_floor > 0.0 and math.sqrt(G / max(1.0, count)) < gradient_floor
                        and not ((~S) & (g < 0.0)).any()):
            change = 0.0
            break
        r = apply(t)
        if memory is not None:
            memory["t"], memory["r"] = t.copy(), r   # r is not changed below
        # t is zero outside S: r[S] @ t[S] with r's contact mean removed
        denominator = _dot(r, t) - _dot(r, mask) / count * float(t.sum())
        if not denominator > 0.0:
            break
        step = _dot(gS, t) / denominator
        np.copyto(x_old, x)
        x -= step * t
        clipped = np.flatnonzero(x < 0.0)
        linear = clipped.size == 0
        if apply_columns is not None and 0 < clipped.size <= sparse_points:
            correction_at, correction = clipped, -x[clipped]   # what the clip adds
        else:
            correction_at = correction = None
        np.maximum(x, 0.0, out=x)
        overlap = (x == 0.0) & (g < 0.0)    # out of contact but below the substrate: push there
        if overlap.any():
            conjugate = linear = False
            pushed = np.flatnonzero(overlap)
            x[pushed] -= step * g[pushed]
            if correction is not None or (apply_columns is not None and clipped.size == 0):
                at = pushed if correction_at is None else np.concatenate([correction_at, pushed])
                if at.size <= sparse_points:
                    # a point clipped and then pushed appears twice: both changes are added
                    correction_at = at
                    correction = np.concatenate([[] if correction is None else correction,
                                                 -step * g[pushed]])
                else:
                    correction_at = correction = None
        else:
            conjugate = True
        scale = total / x.sum()
        x *= scale
        change = float(np.abs(x - x_old).sum() / total)
        if change < tol and it >= min_iter:
            break
        if carried + 1 < exact_every and (linear or correction is not None):
            Ax -= step * r                  # A (x - step t), the sparse clip and push, the rescaling
            if correction is not None:
                Ax += apply_columns(correction_at, correction)
            Ax *= scale
            carried += 1
        else:
            Ax = apply(x)
            carried = 0
    return x, it, change


def _conjugate_to_last(t: np.ndarray, direction: np.ndarray, memory: dict, mask: np.ndarray,
                       count: float) -> None:
    """The first search direction t (the preconditioned gradient ``direction``, in place) of a
    ``constrained_cg`` call made A-conjugate to the last call's direction.

    ``memory`` is carried from one call to the next with the same ``apply`` (the sub-problems of
    an outer iteration that change only ``z``). A call leaves its last search direction t and A t
    there; the next one starts along d - (d . A t)/(t . A t) t, restricted to the contact with the
    load kept, instead of d alone. Any direction is a valid one (the step along it is the exact
    minimiser on that line); this one keeps what the last call had learnt of A (the spectral
    solver: ``spectral.RECYCLE_OUTER_LIMIT``)."""
    t_old, r_old = memory["t"], memory["r"]   # the last call's direction and A t
    curvature = _dot(t_old, r_old)
    if curvature > 0.0:  # A-conjugate to it, then on this contact set with the load kept
        t -= (_dot(direction, r_old) / curvature) * t_old
        t -= _dot(t, mask) / count
        t *= mask
