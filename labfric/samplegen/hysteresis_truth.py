"""An independent reference for hysteresis friction: the transient from rest, marched in time.

Why this module exists: the demo's prediction runs (``samplegen/tribometer.py``) need mu_hys(v)
and the contact-area fraction A_c/A0 (v) of the thesis' compound on the multi-indenter and on the
granite profile. Copying them from labfric's own spectral solver made the demo's prediction a
comparison of the solver with itself. This module computes them from documented equations with a
method that shares no code with ``labfric/contact/`` (it imports nothing from there): a different
formulation (time domain, internal variables), its own elastic contact solver and its own
geometry. So the prediction's comparison tests the solver as well as the chain DMA -> Prony ->
hysteresis -> prediction.

Problem (the same physics as thesis sections 2.9.4 and 4.3, physics.md sections 1 and 5)
-----------------------------------------------------------------------------------------
A rubber block, plane strain, incompressible (nu = 0.5), height ``h`` (10 mm, bonded to a rigid
back; ``None`` = half-space), linear viscoelastic in shear with the Prony series

    G(t) = G0 (g_inf + sum_i g_i exp(-t / tau_i))

slides at speed v over a rigid periodic substrate z(x) (period L) under the nominal pressure p0,
frictionless contact. Material: the thesis' H-CB40, Table 18 (25 terms) with G0 = 2 C10 / g_inf and
C10 of Table 10, at 20 degC (the reference temperature of the DMA data that ``samplegen/ares.py``
writes from the same series). Substrates: the multi-indenter of thesis 4.3.2 (2 mm wavelength,
2 mm peak to valley, crests blunted to a 210 um radius by the circular arc tangent to the sinusoid,
as ``labfric/contact/substrates.py`` documents it; rebuilt here by :func:`multi_indenter`), and the
granite profile that ``samplegen/profilometer.py`` writes (its 4096 Fourier modes, resampled
band-limited by :func:`granite`).

Equations
---------
Surface displacement into the rubber u(X, t) at material point X (rubber frame). For constant nu
the spatial and temporal parts separate: u = c * q (spatial convolution), with the unit-modulus
compliance of the layer (Carbone & Mangialardi, J. Mech. Phys. Solids 56 (2008) 684, nu = 0.5)

    c_k = 2 S(|k| h) / |k|,   S(s) = (sinh 2s - 2s) / (cosh 2s + 2 s^2 + 1)   (S = 1: half-space),

c_0 = 0 (the mean pressure only moves the block rigidly), and the pressure is the hereditary
integral of q at each material point, written with one internal variable r_i per Prony term
(a generalised Maxwell model, plane-strain modulus M = 4 G for nu = 0.5):

    p - p0 = M_inf q + sum_i M_i (q - r_i),   dr_i/dt = (q - r_i) / tau_i,
    M_inf = 4 G0 g_inf, M_i = 4 G0 g_i.

Time step dt = dx / v (the substrate moves by one grid cell per step: no interpolation of the
profile), q linear within the step; the exact exponential update (thesis Eq. 84 in
internal-variable form), e_i = exp(-dt/tau_i), beta_i = (1 - e_i) tau_i / dt:

    r_i <- e_i r_i + (1 - e_i) q_old + (1 - beta_i)(q_new - q_old),
    p_new - p0 = M_eff q_new + rest,   M_eff = M_inf + sum M_i beta_i,
    rest = -sum_i M_i (e_i r_i + (beta_i - e_i) q_old).

Each step is therefore an elastic periodic contact with modulus M_eff on the profile
z_eff = z(X + v t) + c * rest / M_eff: find p >= 0 with mean p0 and gap D + u - z >= 0, p gap = 0,
solved by this module's own Polonsky-Keer constrained conjugate gradient (Wear 231 (1999) 206;
FFT for the circulant compliance). Friction: the pressure on the slopes,
mu = <p(X) z'(X + v t)> / p0, averaged over one period of the substrate's passage; contact
fraction: the share of grid points with p > 0, averaged likewise.

Start and periodicity: from rest (the relaxed static contact, r_i = q). Terms with tau_i much longer
than a period (Table 18 reaches 1e5 s) would need ~tau_i to forget the start; after each period
every internal variable is therefore replaced by the periodic solution of its own linear equation
under the period's q history, r_i* = r_i(0) + (r_i(T) - r_i(0)) / (1 - exp(-T/tau_i)) (exact for that
history: r(T) = E r(0) + F gives r* = F / (1 - E)), and the march goes on until mu of two
successive periods agree to ``PERIOD_TOL`` and the reset moves the state by less than that.

Convergence check: each speed is solved on two grids, N and N/2; the result is the finer one and
the relative difference |mu_N - mu_N/2| / mu_N is reported as its error estimate (it is the coarse
grid's error, so it overstates the fine grid's while the error falls with N). On the
multi-indenter, 1024 against 512 points: 0.16-0.30 % in mu, 0-1.7 % in the contact fraction (which
counts grid points: 1/1024 is 1 % of it); 9-11 periods to periodicity. ``resolution_check``
returns both. Granite: :func:`granite` builds the generator's periodic profile, but the stored
granite truth is not from this module: the granite needs ~65536 points or more per period, and
this march needs one contact solve per grid cell of travel; it comes from the steady-sliding
reference ``samplegen/hysteresis_steady_truth.py`` (see tribometer.py).
The numbers that ``tribometer.py`` stores and the resolution they were computed at are listed
there; ``tests/samplegen/test_hysteresis_truth.py`` recomputes them (slow test) and checks this
method against Hunter's closed form for an SLS (fast test).
"""

from __future__ import annotations

import math
import zlib

import numpy as np
from scipy.optimize import brentq

#: the period-to-period agreement of mu at which the march stops (relative)
PERIOD_TOL = 2e-4
MAX_PERIODS = 40
#: the elastic sub-problem: relative change of the pressure at which Polonsky-Keer stops
CONTACT_TOL = 1e-9

BLOCK_HEIGHT_M = 10e-3
PRESSURE_PA = 0.26e6
COMPOUND = "H-CB40"


# --- material and substrates ---------------------------------------------------------------------

def thesis_material(compound: str = COMPOUND) -> dict:
    """The thesis' Prony series: Table 18 g_i, tau_i; G0 = 2 C10 / g_inf with Table 10's C10 (Pa)."""
    from labfric.data import read_table

    t = read_table("prony_table18.csv")
    rows = t[t["compound"] == compound].sort_values("element")
    g = rows["g_i"].to_numpy(float)
    tau = rows["tau_i_s"].to_numpy(float)
    g_inf = 1.0 - math.fsum(g)
    y = read_table("yeoh_table10.csv")
    c10 = float(y.loc[y["compound"] == compound, "C10_MPa"].iloc[0]) * 1e6
    return {"G0_Pa": 2.0 * c10 / g_inf, "g": g, "tau_s": tau, "g_inf": g_inf}


def multi_indenter(n: int, wavelength: float = 2e-3, height: float = 2e-3, tip_radius: float = 210e-6):
    """Grid x (one period), heights and slopes of the thesis' multi-indenter: z = A cos(k x) with
    its crests replaced by the arc of radius R tangent to it at |x| = x_t, the smallest root of
    x_t / sqrt(R^2 - x_t^2) = A k sin(k x_t) (same height and slope there)."""
    A, k, R = height / 2.0, 2.0 * math.pi / wavelength, tip_radius
    f = lambda x: x / math.sqrt(R * R - x * x) - A * k * math.sin(k * x)  # noqa: E731
    # f < 0 just right of 0 (A k^2 > 1/R: the sinusoid's crest is sharper than the arc)
    xs = np.linspace(1e-9 * R, 0.999 * min(R, wavelength / 4), 2000)
    vals = np.array([f(x) for x in xs])
    j = int(np.flatnonzero(np.sign(vals[1:]) != np.sign(vals[:-1]))[0])
    x_t = brentq(f, xs[j], xs[j + 1], xtol=1e-15)
    z_c = A * math.cos(k * x_t) - math.sqrt(R * R - x_t * x_t)
    x = np.arange(n) * (wavelength / n)
    s = np.mod(x + wavelength / 2, wavelength) - wavelength / 2  # distance to the crest at 0
    on_arc = np.abs(s) < x_t
    z = np.where(on_arc, z_c + np.sqrt(np.clip(R * R - s * s, 0.0, None)), A * np.cos(k * s))
    slope = np.where(on_arc, -s / np.sqrt(np.clip(R * R - s * s, 1e-300, None)), -A * k * np.sin(k * s))
    return x, z, slope, wavelength


def granite(n: int):
    """The granite profile of ``samplegen/profilometer.py`` (its Fourier modes, drawn from the
    generator's own stream), resampled band-limited on n >= 4096 points; slope spectrally."""
    from labfric.samplegen import SEED, profilometer

    rng = np.random.default_rng([SEED, zlib.crc32(b"profilometer")])
    _, z0 = profilometer.profile(rng)
    m = z0.size
    spectrum = np.fft.rfft(z0)
    length = m * profilometer.DX_M
    full = np.zeros(n // 2 + 1, complex)
    keep = min(spectrum.size, full.size)
    full[:keep] = spectrum[:keep]
    if n > m:
        full[m // 2] *= 0.5  # the Nyquist mode of m samples is one cosine: half of a +-k pair on n
    elif n < m:
        full[-1] = 0.0       # a coarser grid drops the modes above its Nyquist (a low-pass)
    z = np.fft.irfft(full * (n / m), n=n)
    k = 2.0 * np.pi * np.arange(full.size) / length
    slope = np.fft.irfft(1j * k * full * (n / m), n=n)
    x = np.arange(n) * (length / n)
    return x, z, slope, length


# --- the elastic periodic contact (Polonsky & Keer 1999) ----------------------------------------

def layer_factor(s):
    """S(s) of an incompressible layer bonded to a rigid back (Carbone & Mangialardi 2008)."""
    s = np.asarray(s, float)
    out = np.ones(s.shape)
    small = s < 20.0
    ss = s[small]
    out[small] = (np.sinh(2 * ss) - 2 * ss) / (np.cosh(2 * ss) + 2 * ss * ss + 1.0)
    return out


def unit_compliance(n: int, period: float, height: float | None) -> np.ndarray:
    """c_k (rfft layout) of u = c * q; c_0 = 0."""
    k = 2.0 * np.pi * np.arange(n // 2 + 1) / period
    c = np.zeros(k.size)
    c[1:] = 2.0 / k[1:]
    if height is not None:
        c[1:] *= layer_factor(k[1:] * height)
    return c


def elastic_contact(a: np.ndarray, z: np.ndarray, p0: float, p: np.ndarray | None = None,
                    tol: float = CONTACT_TOL, max_iter: int = 5000) -> np.ndarray:
    """p >= 0 with mean p0 and D + a * p - z >= 0, complementary, for the circulant compliance
    with rfft symbol ``a`` (a[0] = 0). Polonsky-Keer: conjugate gradient on the contact set,
    overlap points added, total load enforced each iteration."""
    n = z.size
    total = p0 * n
    p = np.full(n, p0) if p is None else np.array(p, float)
    t = np.zeros(n)
    g_norm_old, delta = 1.0, 0.0
    conv = lambda f: np.fft.irfft(a * np.fft.rfft(f), n=n)  # noqa: E731
    for _ in range(max_iter):
        S = p > 0.0
        g = conv(p) - z
        g -= g[S].mean()
        g_norm = float(np.dot(g[S], g[S]))
        t[S] = g[S] + delta * (g_norm / g_norm_old) * t[S]
        t[~S] = 0.0
        g_norm_old = g_norm
        r = conv(t)
        r -= r[S].mean()
        denominator = float(np.dot(r[S], t[S]))
        if denominator <= 0.0:
            break
        step = float(np.dot(g[S], t[S])) / denominator
        p_old = p.copy()
        p[S] -= step * t[S]
        p[p < 0.0] = 0.0
        overlap = (p <= 0.0) & (g < 0.0)
        delta = 0.0 if overlap.any() else 1.0
        p[overlap] -= step * g[overlap]
        p *= total / p.sum()
        if np.abs(p - p_old).sum() < tol * total:
            break
    return p


# --- the march -----------------------------------------------------------------------------------

def march(z: np.ndarray, slope: np.ndarray, period: float, material: dict, speed: float,
          pressure: float = PRESSURE_PA, height: float | None = BLOCK_HEIGHT_M,
          max_periods: int = MAX_PERIODS, period_tol: float = PERIOD_TOL) -> dict:
    """Slide the block at ``speed`` (m/s, > 0: the rubber moves +x) from rest until periodic.
    Returns mu and the contact fraction of the last period, mu of every period, the periods run
    and the last reset's relative move of the state."""
    n = z.size
    c = unit_compliance(n, period, height)
    G0, g_inf = material["G0_Pa"], material["g_inf"]
    g, tau = np.asarray(material["g"], float), np.asarray(material["tau_s"], float)
    M_inf, M = 4.0 * G0 * g_inf, 4.0 * G0 * g
    dt = period / n / speed
    one_minus_e = -np.expm1(-dt / tau)
    e = 1.0 - one_minus_e
    beta = one_minus_e * tau / dt
    M_eff = M_inf + float(np.sum(M * beta))
    one_minus_E = -np.expm1(-period / speed / tau)  # decay of each term over one period
    conv = lambda f, symbol: np.fft.irfft(symbol * np.fft.rfft(f), n=n)  # noqa: E731

    # rest: the relaxed static contact, every internal variable in equilibrium with q
    p = elastic_contact(c / M_inf, z, pressure)
    q = (p - pressure) / M_inf
    r = np.tile(q, (tau.size, 1))
    mus, areas, reset_move = [], [], math.inf
    for _ in range(max_periods):
        r_start = r.copy()
        mu_sum = area_sum = 0.0
        for m in range(1, n + 1):
            rest = -(M[:, None] * (e[:, None] * r + (beta - e)[:, None] * q[None, :])).sum(axis=0)
            z_m = np.roll(z, -m)
            # warm start: the last pressure, moved with the substrate (one cell towards -x)
            p = elastic_contact(c / M_eff, z_m + conv(rest, c) / M_eff, pressure, np.roll(p, -1))
            q_new = (p - pressure - rest) / M_eff
            r = e[:, None] * r + one_minus_e[:, None] * q[None, :] + (1.0 - beta)[:, None] * (q_new - q)[None, :]
            q = q_new
            mu_sum += float(np.mean(p * np.roll(slope, -m))) / pressure
            area_sum += float(np.mean(p > 0.0))
        mus.append(mu_sum / n)
        areas.append(area_sum / n)
        # the periodic solution of each term's linear equation under this period's history
        r_periodic = r_start + (r - r_start) / one_minus_E[:, None]
        scale = max(float(np.abs(M[:, None] * r).sum(axis=0).max()), 1e-300)
        reset_move = float(np.abs(M[:, None] * (r_periodic - r)).sum(axis=0).max()) / scale
        r = r_periodic
        if len(mus) >= 2 and abs(mus[-1] - mus[-2]) <= period_tol * abs(mus[-1]) and reset_move <= period_tol:
            break
    return {"mu": mus[-1], "contact_fraction": areas[-1], "mu_per_period": mus, "periods": len(mus),
            "reset_move": reset_move, "points": n, "converged": len(mus) < max_periods}


def resolution_check(substrate: str, speeds, n: int, material: dict | None = None,
                     pressure: float = PRESSURE_PA, height: float | None = BLOCK_HEIGHT_M) -> dict:
    """mu and A_c/A0 at each speed on n points, with the relative difference to n/2 points."""
    material = material or thesis_material()
    build = {"multi_indenter": multi_indenter, "granite": granite}[substrate]
    out = {"speeds_m_s": [float(v) for v in speeds], "points": n, "mu_hys": [], "contact_area_fraction": [],
           "mu_error_estimate": [], "area_error_estimate": [], "periods": []}
    fine_grid, coarse_grid = build(n), build(n // 2)
    for v in speeds:
        fine = march(fine_grid[1], fine_grid[2], fine_grid[3], material, v, pressure, height)
        coarse = march(coarse_grid[1], coarse_grid[2], coarse_grid[3], material, v, pressure, height)
        out["mu_hys"].append(fine["mu"])
        out["contact_area_fraction"].append(fine["contact_fraction"])
        out["mu_error_estimate"].append(abs(fine["mu"] - coarse["mu"]) / fine["mu"])
        out["area_error_estimate"].append(abs(fine["contact_fraction"] - coarse["contact_fraction"])
                                          / fine["contact_fraction"])
        out["periods"].append(fine["periods"])
    return out
