"""An independent reference for hysteresis friction at fine resolution: steady sliding in the
substrate's frame, solved mode by mode.

Why this module exists: the demo's granite prediction runs (``samplegen/tribometer.py``) need
mu_hys(v) and the contact-area fraction A_c/A0 (v) of the thesis' compound on the granite profile,
from documented equations and not from labfric's own solver. The time march of
``samplegen/hysteresis_truth.py`` (the multi-indenter's reference) needs one contact solve per grid
cell of travel and cannot reach the ~65,536 points per 102 mm period that the granite needs (29 min
for 5 periods at 4096 points). This module solves the steady state directly: one contact problem per
speed. Like the march it shares no code with ``labfric/contact/`` or ``labfric/models/`` (it imports
the march module's material table, layer factor, multi-indenter geometry and its own
Polonsky-Keer elastic contact, all in ``samplegen``, and nothing else of labfric's but the thesis
tables through ``labfric.data``).

Problem (thesis sections 2.9.4 and 4.3, physics.md sections 1 and 5)
--------------------------------------------------------------------
The same as the march's: a plane-strain incompressible rubber block of height ``h`` (10 mm,
bonded to a rigid back; ``None`` = half-space), linear viscoelastic in shear with the Prony series
G(t) = G0 (g_inf + sum_i g_i exp(-t / tau_i)) of the thesis' H-CB40 (Table 18, G0 = 2 C10 / g_inf
with Table 10's C10, at 20 degC: the material ``samplegen/ares.py`` writes the DMA data from, not
the scene's fitted series), slides at speed v (the rubber moves +x) over a rigid periodic profile
z(x) of period L under the nominal (mean) pressure p0, frictionless contact, no inertia.

Equations
---------
In steady sliding every field is stationary in the substrate's frame. A surface-pressure mode
p_k e^{ikx} is seen by a material point X = x - v t as e^{ikX} e^{i k v t}: a harmonic load at
the angular frequency omega = k v (signed). For constant nu = 1/2 the correspondence principle
applies mode by mode (the layer's spatial solution does not depend on the modulus), so the surface
displacement into the rubber is (Carbone & Putignano, J. Mech. Phys. Solids 61 (2013) 1822, Eq. 9
in periodic form; Persson, J. Chem. Phys. 115 (2001) 3840, Eq. 11 for the half-space)

    u_k = A_k p_k,   A_k = c_|k| / M*(k v),   c_k = 2 S(|k| h) / |k|   (c_0 = 0),

with S(s) = (sinh 2s - 2s) / (cosh 2s + 2 s^2 + 1) the factor of an incompressible layer bonded to
a rigid back (Carbone & Mangialardi, J. Mech. Phys. Solids 56 (2008) 684; S = 1 for the
half-space), and the plane-strain modulus M* = E* / (1 - nu^2) = 4 G* for nu = 1/2, in the
e^{+i omega t} convention (the Prony series' Fourier transform)

    M*(omega) = 4 G0 (g_inf + sum_i g_i i omega tau_i / (1 + i omega tau_i)),   M*(-omega) = conj M*(omega).

Contact (unilateral, frictionless): find p >= 0 with mean p0 and a rigid approach D such that the
gap g = D + u - z >= 0, p g = 0, u = A p (FFT on the uniform grid of N points, the pressure
constant per cell). The operator A is not symmetric (its imaginary part is the loss), so the
symmetric Polonsky-Keer conjugate gradient (Wear 231 (1999) 206) cannot solve it directly. It is
split as A = B + (A - B) with the real, symmetric, positive compliance of the storage modulus,
B_k = c_|k| / M'(k v), and iterated

    p_{n+1} = PK_B(z - (A - B) p_n)

(each step an elastic contact with compliance B on a corrected profile, solved by Polonsky-Keer).
Why it converges: the LCP's solution map is non-expansive in the B-energy norm, and in that norm
(A - B) shrinks by max_k |B_k^{-1} (A_k - B_k)| = max sin(delta(k v)) < 1 (delta the loss angle;
B = c / M' is the real symbol that minimises this ratio), so the iteration contracts at least by
the largest sin delta on the grid (0.63 for H-CB40, at omega ~ 1e5 1/s). Anderson acceleration
(Walker & Ni, SIAM J. Numer. Anal. 49 (2011) 1715; on the corrected profile, which is
unconstrained) cuts the iterations; the answer is the fixed point, not the acceleration's.

Friction: the pressure on the slopes, mu = <p(x) z'(x)> / p0 (z' the exact slope of the profile),
and, as a check, from the dissipated power (the work of the pressure on the rubber's surface
velocity; equal in the continuum, a discretisation gap on the grid):
mu_energy = <p u'> / p0 = sum_{k>0} 2 k (-Im A_k) |p_k|^2 / p0 (p_k the Fourier coefficients of p, normalised by N).
Contact fraction: the share of grid points with p > 0.

Resolution: :func:`ladder` solves each speed on grids halving the spacing up to N points; for
geometric convergence of the last three (the two differences shrink by a ratio r > 1) the
Richardson tail |mu_N - mu_N/2| / (r - 1) / mu_N, otherwise the larger of the two differences over
mu_N; the estimate stored is the larger of that and the gap |mu_N - mu_energy,N| / mu_N (the two
forms agree in the continuum, so their gap is a discretisation error the ladder may not show).

Substrates: :func:`granite_as_step` rebuilds the granite exactly as the scene's
``hysteresis_granite`` step reads it: the heights of ``sample_data/profilometer_gwyddion.txt``
(the profilometer generator's samples at the file's 7 significant digits, x_i = i Width / N
as the Gwyddion export is read), the straight line through the first and last sample removed, the
first M = 4095 samples one period (L = 4095 x 25 um = 102.375 mm), band-limited (trigonometric)
interpolation onto the grid, slope the spectral derivative. The multi-indenter is
``hysteresis_truth.multi_indenter``. Checked (``tests/samplegen/test_hysteresis_steady_truth.py``)
against Hunter's closed form for an SLS cylinder, the march's multi-indenter values and the
granite ladder's own convergence; the granite numbers that ``tribometer.py`` stores and how they
were computed are listed there.
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from labfric.samplegen.hysteresis_truth import (BLOCK_HEIGHT_M, PRESSURE_PA, elastic_contact, multi_indenter,
                                                thesis_material, unit_compliance)

#: the fixed point stops when the corrected profile's pressure moves by less than this (relative, L1)
FIXED_POINT_TOL = 1e-9
MAX_FIXED_POINT = 200
ANDERSON_DEPTH = 5
#: the elastic sub-problem's tolerance (relative change of the pressure, L1)
CONTACT_TOL = 1e-11


# --- material and substrates ---------------------------------------------------------------------

def plane_strain_modulus(material: dict, omega) -> np.ndarray:
    """M*(omega) = 4 G*(omega) (nu = 1/2), e^{+i omega t} convention; omega signed."""
    omega = np.asarray(omega, float)
    g, tau = np.asarray(material["g"], float), np.asarray(material["tau_s"], float)
    wt = omega[..., None] * tau
    relaxing = (g * (1j * wt) / (1.0 + 1j * wt)).sum(axis=-1)
    return 4.0 * material["G0_Pa"] * (material["g_inf"] + relaxing)


def granite_heights() -> tuple[np.ndarray, float]:
    """The heights (m) and spacing (m) of ``profilometer_gwyddion.txt`` as written: the
    profilometer generator's profile from its own stream, at the export's '%.6e'."""
    from labfric.samplegen import SEED, profilometer

    _, z = profilometer.profile(np.random.default_rng([SEED, zlib.crc32(b"profilometer")]))
    heights = np.array([float(f"{zi:.6e}") for zi in z])
    width_m = float(f"{profilometer.N_POINTS * profilometer.DX_M * 1e3:.3f}") * 1e-3  # '# Width: ... mm'
    return heights, width_m / heights.size


def granite_as_step(n: int, heights: np.ndarray | None = None, spacing: float | None = None):
    """Grid x, heights, slopes and period of the granite as the hysteresis step sees it (module
    docstring): end-point line removed, M = len - 1 samples one period, band-limited onto n points."""
    if heights is None:
        heights, spacing = granite_heights()
    z = np.asarray(heights, float)
    s = np.arange(z.size) / (z.size - 1)
    z = z - (z[0] + (z[-1] - z[0]) * s)  # the line through the end points: the profile closes
    samples = z[:-1]                     # the last sample repeats the first
    m = samples.size
    period = m * spacing
    spectrum = np.fft.rfft(samples)
    full = np.zeros(n // 2 + 1, complex)
    keep = min(spectrum.size, full.size)
    full[:keep] = spectrum[:keep]
    if m % 2 == 0 and keep == spectrum.size and n > m:
        full[keep - 1] *= 0.5  # the samples' Nyquist cosine is half of a +-k pair on the finer grid
    if n < m:
        full[-1] = full[-1].real
    full[0] = 0.0  # the mean height does not matter (the approach D absorbs it)
    k = 2.0 * np.pi * np.arange(full.size) / period
    slope_spectrum = 1j * k * full
    if n % 2 == 0:
        slope_spectrum[-1] = 0.0
    x = np.arange(n) * (period / n)
    return x, np.fft.irfft(full, n=n) * (n / m), np.fft.irfft(slope_spectrum, n=n) * (n / m), period


# --- the steady contact -------------------------------------------------------------------------

def steady_sliding(z: np.ndarray, slope: np.ndarray, period: float, material: dict, speed: float,
                   pressure: float = PRESSURE_PA, height: float | None = BLOCK_HEIGHT_M,
                   tol: float = FIXED_POINT_TOL, max_iter: int = MAX_FIXED_POINT,
                   start: np.ndarray | None = None) -> dict:
    """Steady sliding at ``speed`` (m/s, the rubber moving +x) on the periodic grid profile z.
    Returns mu (pressure on the slopes), mu_energy (dissipation), the contact fraction, the
    pressure, the fixed-point iterations and whether it converged. ``start``: a first guess of the
    pressure (e.g. a coarser grid's, repeated), only a warm start: the answer is the fixed point."""
    n = z.size
    c = unit_compliance(n, period, height)
    k = 2.0 * np.pi * np.arange(n // 2 + 1) / period
    modulus = plane_strain_modulus(material, k * speed)
    A = c / modulus
    B = c / modulus.real
    correction_symbol = A - B
    total = pressure * n

    def correction(p):
        return np.fft.irfft(correction_symbol * np.fft.rfft(p), n=n)

    if start is None:
        f = z.copy()
        p = elastic_contact(B, f, pressure, tol=CONTACT_TOL, max_iter=20000)
    else:
        f = z - correction(np.asarray(start, float))
        p = elastic_contact(B, f, pressure, p=np.asarray(start, float), tol=CONTACT_TOL, max_iter=20000)
    history_f, history_r = [], []
    converged, iterations = False, 0
    for iterations in range(1, max_iter + 1):
        target = z - correction(p)       # F(f): the profile that the current pressure asks for
        residual = target - f
        # Anderson (type II) on f -> F(f): least-squares mix of the last few steps
        history_f.append(f.copy())
        history_r.append(residual)
        if len(history_f) > ANDERSON_DEPTH + 1:
            history_f.pop(0)
            history_r.pop(0)
        if len(history_r) > 1:
            dR = np.array([history_r[j + 1] - history_r[j] for j in range(len(history_r) - 1)]).T
            dF = np.array([history_f[j + 1] - history_f[j] for j in range(len(history_f) - 1)]).T
            gamma, *_ = np.linalg.lstsq(dR, residual, rcond=None)
            f_next = f + residual - (dF + dR) @ gamma
        else:
            f_next = target
        p_next = elastic_contact(B, f_next, pressure, p=p, tol=CONTACT_TOL, max_iter=20000)
        move = float(np.abs(p_next - p).sum()) / total
        f, p = f_next, p_next
        if move < tol:
            converged = True
            break
    # the fixed point's own residual: the gap of the full (nonsymmetric) problem
    u = np.fft.irfft(A * np.fft.rfft(p), n=n)
    gap = u - z
    contact = p > 0.0
    gap -= gap[contact].mean()
    scale = float(np.ptp(z))
    P = np.fft.rfft(p) / n
    dissipation = 2.0 * k[1:] * (-A[1:].imag) * np.abs(P[1:]) ** 2
    if n % 2 == 0:
        dissipation[-1] = 0.0  # the grid's Nyquist cosine has no slope on the grid (irfft drops its Im A)
    return {"mu": float(np.mean(p * slope)) / pressure,
            "mu_energy": float(dissipation.sum()) / pressure,
            "contact_fraction": float(np.mean(contact)),
            "pressure": p, "iterations": iterations, "converged": converged,
            "gap_in_contact": float(np.abs(gap[contact]).max()) / scale,
            "overlap_outside": float(max(-gap[~contact].min(), 0.0)) / scale if (~contact).any() else 0.0,
            "points": n}


def richardson(values) -> tuple[float, str]:
    """The relative error estimate of the last of three values on grids halving the spacing."""
    a, b, c = (float(v) for v in values[-3:])
    d1, d2 = b - a, c - b
    if d2 == 0.0:
        return (abs(d1) / abs(c) if d1 else 0.0), "exact"
    ratio = d1 / d2
    if ratio > 1.0:
        return abs(d2) / (ratio - 1.0) / abs(c), "richardson"
    return max(abs(d1), abs(d2)) / abs(c), "rungs"


def ladder(substrate: str, speeds, n: int, material: dict | None = None, pressure: float = PRESSURE_PA,
           height: float | None = BLOCK_HEIGHT_M, rungs: int = 3) -> dict:
    """mu and A_c/A0 at each speed on n points, with the rungs n / 2^(rungs-1) ... n (each warm-started
    from the one below) and the estimates of the module docstring from the last three."""
    material = material or thesis_material()
    build = {"multi_indenter": multi_indenter, "granite": granite_as_step}[substrate]
    grids = [n >> j for j in range(rungs - 1, -1, -1)]
    profiles = {m: build(m) for m in grids}
    out = {"speeds_m_s": [float(v) for v in speeds], "points": n, "grids": grids, "mu_hys": [],
           "mu_hys_energy": [], "contact_area_fraction": [], "mu_error_estimate": [], "mu_estimate_kind": [],
           "area_error_estimate": [], "mu_richardson_estimate": [], "energy_gap": [], "mu_per_grid": [],
           "area_per_grid": []}
    for v in speeds:
        runs = []
        for m in grids:
            _, z, slope, period = profiles[m]
            # warm start from the coarser grid's pressure (each cell split in two): a first guess only
            start = np.repeat(runs[-1]["pressure"], m // runs[-1]["points"]) if runs else None
            runs.append(steady_sliding(z, slope, period, material, v, pressure, height, start=start))
            if not runs[-1]["converged"]:
                raise RuntimeError(f"steady sliding did not converge at {v} m/s on {m} points")
        mus = [r["mu"] for r in runs]
        areas = [r["contact_fraction"] for r in runs]
        estimate, kind = richardson(mus)
        area_estimate, _ = richardson(areas)
        gap = abs(mus[-1] - runs[-1]["mu_energy"]) / abs(mus[-1])
        out["mu_hys"].append(mus[-1])
        out["mu_hys_energy"].append(runs[-1]["mu_energy"])
        out["contact_area_fraction"].append(areas[-1])
        out["mu_richardson_estimate"].append(estimate)
        out["energy_gap"].append(gap)
        out["mu_error_estimate"].append(max(estimate, gap))
        out["mu_estimate_kind"].append(kind)
        out["area_error_estimate"].append(area_estimate)
        out["mu_per_grid"].append(mus)
        out["area_per_grid"].append(areas)
    return out
