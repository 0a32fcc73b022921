"""Signal processing of instrument channels that a reader and an analysis both use: the
smoothed derivative of a sampled signal (Savitzky-Golay, numpy alone) and the sliding speed
from a position channel of uneven sampling.
"""

from __future__ import annotations

import numpy as np

__all__ = ["savgol_derivative", "velocity_from_position"]


def savgol_derivative(y: np.ndarray, window: int) -> np.ndarray:
    """First derivative against the sample index by a quadratic Savitzky-Golay filter, as
    ``scipy.signal.savgol_filter(y, window, 2, deriv=1, mode="interp")`` computes it (a test
    checks that), in numpy alone: importing scipy.signal costs over a second at start-up.
    Inside, the quadratic least-squares slope over the window is sum(k y[i+k]) / sum(k^2);
    the first and last half windows take the derivative of the quadratic fitted to the first
    and last ``window`` samples."""
    y = np.asarray(y, dtype=float)
    n, w = y.size, int(window)
    m = w // 2
    k = np.arange(-m, m + 1, dtype=float)
    out = np.correlate(y, k / np.dot(k, k), mode="same")
    if n >= w and m > 0:
        s = np.arange(w, dtype=float)
        for seg, where in ((slice(0, w), s[:m]), (slice(n - w, n), s[w - m:])):
            c2, c1, _ = np.polyfit(s, y[seg], 2)
            vals = 2.0 * c2 * where + c1
            if seg.start == 0:
                out[:m] = vals
            else:
                out[n - m:] = vals
    return out


def velocity_from_position(time_s, position_m, window: int = 11) -> np.ndarray:
    """Velocity (m/s) as the smoothed derivative of position (m) against time (s).

    A Savitzky-Golay filter (quadratic, ``window`` samples, odd) differentiates both position and
    time against the sample index, and v = (dx/di) / (dt/di): this holds for uneven sampling
    (several sample rates in one run) without resampling. Missing positions are interpolated
    first; samples whose time does not increase get NaN.
    """
    t = np.asarray(time_s, dtype=float)
    x = np.asarray(position_m, dtype=float)
    n = len(x)
    if n < 2:
        return np.zeros(n)
    bad = ~np.isfinite(x)
    if bad.any():
        if bad.all():
            return np.full(n, np.nan)
        x = x.copy()
        idx = np.arange(n)
        x[bad] = np.interp(idx[bad], idx[~bad], x[~bad])
    if n < 3:
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.gradient(x, t)
    w = max(3, min(int(window), n))
    if w % 2 == 0:
        w -= 1
    v = np.empty(n)
    # blocks with a halo of a window on each side give the same numbers as one pass over the
    # whole run, with temporaries of one block instead of several copies of a long run
    block, halo = 1 << 20, w
    for a in range(0, n, block):
        b = min(n, a + block)
        lo, hi = max(0, a - halo), min(n, b + halo)
        ww = min(w, hi - lo if (hi - lo) % 2 else hi - lo - 1)
        dx = savgol_derivative(x[lo:hi], ww)
        dt = savgol_derivative(t[lo:hi], ww)
        with np.errstate(divide="ignore", invalid="ignore"):
            part = dx[a - lo:b - lo] / dt[a - lo:b - lo]
        part[~(dt[a - lo:b - lo] > 0)] = np.nan
        v[a:b] = part
    return v
