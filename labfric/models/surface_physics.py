"""Formulas shared by the wetting and roughness analyses (physics.md sections 6 and 7).

Units: surface energies in mN/m (as the contract writes them), everything else SI. Only numpy
at import; scipy where a function needs it.

Wetting
    OWRK [111]      (1 + cos theta) gamma_L / (2 sqrt(gamma_L^d)) = sqrt(gamma_S^p) x + sqrt(gamma_S^d),
                    x = sqrt(gamma_L^p / gamma_L^d): a line y = m x + c, m^2 polar, c^2 dispersive.
    Eq. 112         gamma_ij = (sqrt(gamma_i^d) - sqrt(gamma_j^d))^2 + (sqrt(gamma_i^p) - sqrt(gamma_j^p))^2
    Eq. 25          S = gamma_RF - (gamma_RL + gamma_FL)
    Wilhelmy [104]  theta = arccos(F(h=0) / (l gamma_lv)), l = 2 (b + d)
Film thickness
    Hamrock & Dowson, "Elastohydrodynamic lubrication of elliptical contacts for materials of low
    elastic modulus I - fully flooded conjunction", J. Lubr. Technol. 100 (1978) 236-245: the
    isoviscous-elastic ("soft EHL") regime, where the pressures are far too low to raise the
    viscosity and the film is shaped by the elastic deformation of the soft body:
        H_min = h_min / R_x = 7.43 (1 - 0.85 exp(-0.31 k)) U^0.65 W^-0.21,
        U = eta u / (E' R_x),   W = w / (E' R_x^2),   E' = 2 / ((1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b),
    u the mean (entraining) surface speed, w the load, k the ellipticity (1 for a sphere).
Roughness
    HDC [26]        C(lambda) = <(z(x + lambda) - z(x))^2>, averaged over the N - k pairs of a
                    non-periodic profile at lag lambda = k dx;
    Eq. 27          C(lambda) = xi_perp^2 (lambda / xi_par)^(2H) below xi_par, a plateau above;
    PSD (1D)        C1D(q_k) = |dx sum_i z_i exp(-i q_k x_i)|^2 / L,  q_k = 2 pi k / L,  L = N dx,
                    in m^3; with it, z_rms^2 = (1/L) sum_{all k} C1D(q_k) (Parseval), i.e.
                    (1/pi) int_0^inf C1D(q) dq. This is the convention of Jacobs, Junge and Pastewka,
                    Surf. Topogr.: Metrol. Prop. 5 (2017) 013001 and of SurfaceTopography
                    (``power_spectrum_from_profile``); Persson's convention divides by 2 pi.
                    For a self-affine profile C1D ~ q^-(1 + 2H). A window (default: the periodic
                    Hann window, scaled so that the mean of its square is 1) tames the leakage of a
                    non-periodic profile's ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

G_STANDARD = 9.80665  # m/s2


# ---------------------------------------------------------------------------------------------
# OWRK and interfacial energies
# ---------------------------------------------------------------------------------------------

def owrk_coordinates(theta_deg, gamma_L, gamma_Ld, gamma_Lp):
    """OWRK plot coordinates (both in sqrt(mN/m)): x = sqrt(gamma_L^p / gamma_L^d) and
    y = (1 + cos theta) gamma_L / (2 sqrt(gamma_L^d))."""
    theta = np.radians(np.asarray(theta_deg, dtype=float))
    gamma_L = np.asarray(gamma_L, dtype=float)
    gamma_Ld = np.asarray(gamma_Ld, dtype=float)
    gamma_Lp = np.asarray(gamma_Lp, dtype=float)
    x = np.sqrt(gamma_Lp / gamma_Ld)
    y = (1.0 + np.cos(theta)) * gamma_L / (2.0 * np.sqrt(gamma_Ld))
    return x, y


def owrk_dy_dtheta(theta_deg, gamma_L, gamma_Ld):
    """dy/dtheta of the OWRK ordinate, per degree (to turn angle scatter into y scatter)."""
    theta = np.radians(np.asarray(theta_deg, dtype=float))
    return -np.sin(theta) * np.asarray(gamma_L, float) / (2.0 * np.sqrt(np.asarray(gamma_Ld, float))) \
        * (math.pi / 180.0)


def owrk_contact_angle(solid_dispersive, solid_polar, gamma_L, gamma_Ld, gamma_Lp):
    """The contact angle (deg) the OWRK model predicts for a liquid on a solid (all in mN/m):
    cos theta = 2 (sqrt(gS^d gL^d) + sqrt(gS^p gL^p)) / gL - 1; a liquid that would need
    cos theta > 1 spreads (0 deg)."""
    cos_theta = 2.0 * (np.sqrt(solid_dispersive * np.asarray(gamma_Ld, float))
                       + np.sqrt(solid_polar * np.asarray(gamma_Lp, float))) / np.asarray(gamma_L, float) - 1.0
    return np.degrees(np.arccos(np.clip(cos_theta, -1.0, 1.0)))


def interfacial_energy(dispersive_i, polar_i, dispersive_j, polar_j):
    """Interfacial energy between phases i and j from their components, Eq. 112 (OWRK geometric
    mean), in the components' unit (mN/m)."""
    return ((np.sqrt(dispersive_i) - np.sqrt(dispersive_j)) ** 2
            + (np.sqrt(polar_i) - np.sqrt(polar_j)) ** 2)


def spreading_coefficient(gamma_RF, gamma_RL, gamma_FL):
    """S = gamma_RF - (gamma_RL + gamma_FL), Eq. 25 (R rubber, F substrate, L liquid); S < 0:
    the liquid film between rubber and substrate is unstable and dewets (dry patches)."""
    return np.asarray(gamma_RF, float) - (np.asarray(gamma_RL, float) + np.asarray(gamma_FL, float))


@dataclass
class LineFit:
    """y = slope x + intercept with the covariance of (slope, intercept)."""

    slope: float
    intercept: float
    covariance: np.ndarray  # 2x2, order (slope, intercept); NaN when not determined
    chi2: float  # weighted sum of squared residuals
    dof: int

    @property
    def slope_error(self) -> float:
        return float(math.sqrt(self.covariance[0, 0])) if np.isfinite(self.covariance[0, 0]) else float("nan")

    @property
    def intercept_error(self) -> float:
        return float(math.sqrt(self.covariance[1, 1])) if np.isfinite(self.covariance[1, 1]) else float("nan")


def fit_line(x, y, sigma=None, fix_slope: float | None = None, fix_intercept: float | None = None) -> LineFit:
    """Weighted least-squares line. ``sigma`` (standard errors of y) gives weights 1/sigma^2;
    the covariance is (X^T W X)^-1, scaled by the reduced chi-square when that is above 1 (the
    points scatter more than their error bars say: the larger of the two uncertainties is kept).
    Without ``sigma`` the scatter about the line sets the uncertainty (NaN with no degree of
    freedom left). ``fix_slope`` / ``fix_intercept`` pin one parameter (then its error is 0)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    weighted = sigma is not None
    w = np.ones_like(x) if not weighted else 1.0 / np.asarray(sigma, float) ** 2
    if fix_slope is not None:
        r = y - fix_slope * x
        c = float(np.sum(w * r) / np.sum(w))
        res = r - c
        dof = x.size - 1
        chi2 = float(np.sum(w * res ** 2))
        var_c = 1.0 / np.sum(w)
        var_c = _scaled_variance(var_c, chi2, dof, weighted)
        return LineFit(float(fix_slope), c, np.array([[0.0, 0.0], [0.0, var_c]]), chi2, dof)
    if fix_intercept is not None:
        r = y - fix_intercept
        m = float(np.sum(w * x * r) / np.sum(w * x * x))
        res = r - m * x
        dof = x.size - 1
        chi2 = float(np.sum(w * res ** 2))
        var_m = _scaled_variance(1.0 / np.sum(w * x * x), chi2, dof, weighted)
        return LineFit(m, float(fix_intercept), np.array([[var_m, 0.0], [0.0, 0.0]]), chi2, dof)
    X = np.column_stack([x, np.ones_like(x)])
    A = X.T @ (w[:, None] * X)
    if x.size < 2 or np.ptp(x) <= 1e-12 * max(1.0, float(np.max(np.abs(x)))):
        raise ValueError("a line needs two or more distinct x values (the slope is undetermined)")
    coef = np.linalg.solve(A, X.T @ (w * y))
    res = y - X @ coef
    dof = x.size - 2
    chi2 = float(np.sum(w * res ** 2))
    cov = np.linalg.inv(A)
    if weighted:
        if dof > 0 and chi2 / dof > 1.0:
            cov = cov * (chi2 / dof)
    else:
        cov = cov * (chi2 / dof) if dof > 0 else np.full((2, 2), np.nan)
    return LineFit(float(coef[0]), float(coef[1]), cov, chi2, dof)


def _scaled_variance(var: float, chi2: float, dof: int, weighted: bool) -> float:
    if weighted:
        return float(var * (chi2 / dof)) if dof > 0 and chi2 / dof > 1.0 else float(var)
    return float(var * chi2 / dof) if dof > 0 else float("nan")


# ---------------------------------------------------------------------------------------------
# Wilhelmy balance
# ---------------------------------------------------------------------------------------------

def wilhelmy_contact_angle(force_at_zero_N: float, wetted_length_m: float, gamma_mN_m: float):
    """theta in degrees from the wetting force extrapolated to zero immersion, Eq. 104, and the
    ratio F0 / (l gamma). A ratio >= 1 is a fully wetting plate (0 deg); <= -1 gives 180 deg."""
    ratio = force_at_zero_N / (wetted_length_m * gamma_mN_m * 1e-3)
    return float(np.degrees(np.arccos(np.clip(ratio, -1.0, 1.0)))), float(ratio)


# ---------------------------------------------------------------------------------------------
# soft EHL film thickness
# ---------------------------------------------------------------------------------------------

def effective_modulus(E_a: float, nu_a: float, E_b: float = math.inf, nu_b: float = 0.3) -> float:
    """Hamrock & Dowson's effective modulus E' = 2 / ((1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b) in Pa
    (twice the Hertz contact modulus E*); a rigid counter body (E_b = inf) gives 2 E_a/(1 - nu_a^2)."""
    compliance = (1.0 - nu_a ** 2) / E_a + (0.0 if math.isinf(E_b) else (1.0 - nu_b ** 2) / E_b)
    return 2.0 / compliance


@dataclass
class SoftEHLFilm:
    h_min_m: float
    U: float  # dimensionless speed
    W: float  # dimensionless load
    H_min: float  # h_min / R_x
    contact_radius_m: float  # Hertz contact radius of the dry contact
    approach_m: float  # Hertz approach (elastic deformation) of the dry contact


def hamrock_dowson_soft_min_film(viscosity_Pa_s: float, mean_speed_m_s: float, E_eff_Pa: float,
                                 radius_m: float, load_N: float, ellipticity: float = 1.0) -> SoftEHLFilm:
    """Minimum film thickness of a point contact in the isoviscous-elastic (soft EHL) regime,
    Hamrock & Dowson (1978): h_min = R_x 7.43 (1 - 0.85 exp(-0.31 k)) U^0.65 W^-0.21.
    ``mean_speed_m_s`` is the entraining speed u = (u_a + u_b)/2 (half the sliding speed over a
    stationary surface); ``E_eff_Pa`` the effective modulus of ``effective_modulus``. The Hertz
    contact radius a = (3 w R / (2 E'))^(1/3) and approach a^2 / R come along for the validity check."""
    U = viscosity_Pa_s * mean_speed_m_s / (E_eff_Pa * radius_m)
    W = load_N / (E_eff_Pa * radius_m ** 2)
    H_min = 7.43 * (1.0 - 0.85 * math.exp(-0.31 * ellipticity)) * U ** 0.65 * W ** -0.21
    a = (3.0 * load_N * radius_m / (2.0 * E_eff_Pa)) ** (1.0 / 3.0)
    return SoftEHLFilm(H_min * radius_m, U, W, H_min, a, a * a / radius_m)


# ---------------------------------------------------------------------------------------------
# profiles
# ---------------------------------------------------------------------------------------------

def uniform_profile(x, z, tolerance: float = 1e-3):
    """(dx, z on a uniform grid, note). Sorts by x; if the spacing varies by more than
    ``tolerance`` (relative), interpolates linearly onto the median spacing and says so."""
    x = np.asarray(x, float)
    z = np.asarray(z, float)
    keep = np.isfinite(x) & np.isfinite(z)
    x, z = x[keep], z[keep]
    order = np.argsort(x, kind="stable")
    x, z = x[order], z[order]
    steps = np.diff(x)
    if x.size < 8 or not np.all(steps > 0):
        raise ValueError("a profile needs at least 8 points with distinct x")
    dx = float(np.median(steps))
    if np.max(np.abs(steps - dx)) <= tolerance * dx:
        return float((x[-1] - x[0]) / (x.size - 1)), z, None
    n = int(round((x[-1] - x[0]) / dx)) + 1
    grid = x[0] + dx * np.arange(n)
    return dx, np.interp(grid, x, z), (f"non-uniform x spacing (steps {steps.min():.3g} to "
                                       f"{steps.max():.3g} m): interpolated onto {dx:.3g} m")


DETREND_MODES = ("none", "mean", "linear", "quadratic")


def detrend(z, mode: str = "linear"):
    """The profile minus its mean ('mean'), least-squares line ('linear', SurfaceTopography's
    'height'), or parabola ('quadratic', its 'curvature'); x is the grid index (the residual does
    not depend on the x origin or scale)."""
    z = np.asarray(z, float)
    if mode == "none":
        return z.copy()
    degree = {"mean": 0, "linear": 1, "quadratic": 2}[mode]
    t = np.linspace(-1.0, 1.0, z.size)
    coef = np.polynomial.polynomial.polyfit(t, z, degree)
    return z - np.polynomial.polynomial.polyval(t, coef)


def height_difference_correlation(z, dx: float):
    """HDC C(lambda_k) = 1/(N-k) sum_{i<N-k} (z_{i+k} - z_i)^2 for lags lambda_k = k dx,
    k = 0..N-1 (m, m^2): every pair of points inside the (non-periodic) profile, computed with one
    zero-padded FFT. The mean is removed first (C does not change; round-off does)."""
    from scipy.fft import irfft, next_fast_len, rfft

    z = np.asarray(z, float)
    z = z - z.mean()
    n = z.size
    size = next_fast_len(2 * n - 1, real=True)
    spectrum = rfft(z, size)
    products = irfft(np.abs(spectrum) ** 2, size)[:n]  # sum_i z_i z_{i+k}
    cumulative = np.concatenate([[0.0], np.cumsum(z * z)])
    k = np.arange(n)
    squares = cumulative[n - k] + (cumulative[n] - cumulative[k])  # sum z_i^2 + sum z_{i+k}^2
    hdc = (squares - 2.0 * products) / (n - k)
    hdc[0] = 0.0
    return k * dx, np.maximum(hdc, 0.0)


def window_function(name: str | None, n: int):
    """A window scaled so that the mean of its square is 1 (None or 'none': no window)."""
    if name in (None, "none", "None"):
        return None
    from scipy.signal import get_window

    w = get_window(name, n)
    return w * np.sqrt(n / np.sum(w * w))


def power_spectrum_1d(z, dx: float, window: str | None = "hann"):
    """One-sided 1D PSD C1D(q_k) = |dx FFT(w z)_k|^2 / L for q_k = 2 pi k / L, k = 0..N//2-1
    (rad/m, m^3); see the module docstring for the convention."""
    from scipy.fft import rfft

    z = np.asarray(z, float)
    n = z.size
    w = window_function(window, n)
    heights = z if w is None else z * w
    length = n * dx
    transform = dx * rfft(heights)
    k = np.arange(n // 2)
    return 2.0 * np.pi * k / length, np.abs(transform[: n // 2]) ** 2 / length


def log_bin(x, y, lo: float, hi: float, per_decade: int = 10):
    """Means of y (and of log x) in logarithmic bins of x between lo and hi; returns the bin
    centres (geometric mean of the x in the bin), the mean y and the counts of non-empty bins."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    n_bins = max(1, int(math.ceil(per_decade * math.log10(hi / lo))))
    edges = np.geomspace(lo, hi, n_bins + 1)
    edges[-1] = np.nextafter(hi, np.inf)
    index = np.digitize(x, edges) - 1
    inside = (index >= 0) & (index < n_bins) & (x > 0)
    counts = np.bincount(index[inside], minlength=n_bins)
    sums = np.bincount(index[inside], weights=y[inside], minlength=n_bins)
    logs = np.bincount(index[inside], weights=np.log(x[inside]), minlength=n_bins)
    full = counts > 0
    return np.exp(logs[full] / counts[full]), sums[full] / counts[full], counts[full]


@dataclass
class SelfAffineFit:
    """Eq. 27 fitted to a binned HDC: C = xi_perp^2 (lambda/xi_par)^(2H) below xi_par, xi_perp^2 above."""

    hurst: float
    xi_parallel_m: float
    xi_perp_m: float
    plateau_resolved: bool  # the knee lies inside the fitted range (a plateau was seen)
    rms_log_residual: float


def fit_hdc_self_affine(lags, hdc, lo: float, hi: float, per_decade: int = 10) -> SelfAffineFit:
    """Least squares in log-log of the broken power law of Eq. 27 on the log-binned HDC between
    ``lo`` and ``hi`` (m): for each candidate knee the two remaining parameters are linear, so the
    knee is scanned over the bins and then refined."""
    from scipy.optimize import minimize_scalar

    lam, c, _ = log_bin(lags, hdc, lo, hi, per_decade)
    good = c > 0
    u, v = np.log(lam[good]), np.log(c[good])
    if u.size < 3:
        raise ValueError("too few HDC points to fit (need 3 bins with data)")

    def solve(knee):
        t = np.minimum(u - knee, 0.0)
        X = np.column_stack([np.ones_like(u), t])
        coef, *_ = np.linalg.lstsq(X, v, rcond=None)
        r = v - X @ coef
        return float(r @ r), coef

    candidates = np.concatenate([u, [u[-1] + 0.5]])
    costs = [solve(b)[0] for b in candidates]
    i = int(np.argmin(costs))
    lo_b = candidates[max(i - 1, 0)]
    hi_b = candidates[min(i + 1, candidates.size - 1)]
    if hi_b > lo_b:
        best = minimize_scalar(lambda b: solve(b)[0], bounds=(lo_b, hi_b), method="bounded",
                               options={"xatol": 1e-6})
        knee = float(best.x) if best.fun <= costs[i] else float(candidates[i])
    else:
        knee = float(candidates[i])
    cost, (log_plateau, slope) = solve(knee)
    resolved = knee < u[-1] - 0.5 * (u[-1] - u[0]) / max(u.size - 1, 1)
    return SelfAffineFit(hurst=float(slope / 2.0), xi_parallel_m=float(np.exp(knee)),
                         xi_perp_m=float(np.exp(log_plateau / 2.0)), plateau_resolved=bool(resolved),
                         rms_log_residual=float(math.sqrt(cost / u.size)))


@dataclass
class PowerLawFit:
    hurst: float
    hurst_error: float
    slope: float
    n_modes: int
    q_min: float
    q_max: float


def fit_psd_hurst(q, psd, q_min: float, q_max: float) -> PowerLawFit:
    """H from C1D ~ q^-(1 + 2H): least squares of log C1D against log q over every mode in
    [q_min, q_max] (each mode one point, so the dense high-q end is not outvoted by sparse bins)."""
    q = np.asarray(q, float)
    psd = np.asarray(psd, float)
    use = (q >= q_min) & (q <= q_max) & (psd > 0)
    if use.sum() < 4:
        raise ValueError("too few PSD modes in the self-affine range")
    fit = fit_line(np.log(q[use]), np.log(psd[use]))
    hurst = (-fit.slope - 1.0) / 2.0
    return PowerLawFit(float(hurst), float(fit.slope_error / 2.0), float(fit.slope), int(use.sum()),
                       float(q[use].min()), float(q[use].max()))


def hdc_power_law_constant(hurst: float) -> float:
    """K(H) = int_0^inf (1 - cos u) u^-(1 + 2H) du = pi / (2 Gamma(1 + 2H) sin(pi H)), 0 < H < 1:
    a PSD C1D = B q^-(1 + 2H) (this module's convention) has the small-lag HDC
    C(lambda) = (2/pi) B K(H) lambda^(2H)."""
    from scipy.special import gamma

    return math.pi / (2.0 * gamma(1.0 + 2.0 * hurst) * math.sin(math.pi * hurst))


def cutoffs_from_psd(q, psd, hurst: float, q_min: float, q_max: float, rms_height: float):
    """Eq. 27's cut-offs implied by a PSD power law: the prefactor B = mean of C1D q^(1 + 2H) over
    the modes of the band's lowest half decade, [q_min, min(q_max, sqrt(10) q_min)] (a mean of
    ratios: unbiased, unlike the intercept of a fit in logs; taken next to the knee so that an
    error in H is extrapolated over a short lever arm), the plateau xi_perp^2 = 2 z_rms^2 of a
    stationary profile, and xi_par where the HDC asymptote (2/pi) B K lambda^(2H) reaches it.
    Returns (xi_par in m, xi_perp in m, B in m^(2 - 2H))."""
    q = np.asarray(q, float)
    psd = np.asarray(psd, float)
    use = (q >= q_min) & (q <= min(q_max, math.sqrt(10.0) * q_min)) & (psd > 0)
    prefactor = float(np.mean(psd[use] * q[use] ** (1.0 + 2.0 * hurst)))
    xi_perp = math.sqrt(2.0) * rms_height
    amplitude = 2.0 / math.pi * prefactor * hdc_power_law_constant(hurst)
    return (xi_perp ** 2 / amplitude) ** (1.0 / (2.0 * hurst)), xi_perp, prefactor


def band_pass(z, dx: float, lambda_min: float, lambda_max: float, keep_mean: bool = False):
    """The part of a profile with wavelengths in [lambda_min, lambda_max) (m), by an ideal FFT
    filter on the mirror-extended profile z_0..z_{N-1}, z_{N-2}..z_1 (even about both end points,
    period 2 (N - 1) dx): the extension is periodic and continuous, so the non-periodic ends do not
    leak into the short wavelengths as a jump would. ``keep_mean`` puts the mean (infinite
    wavelength) into this band."""
    from scipy.fft import irfft, rfft

    z = np.asarray(z, float)
    n = z.size
    extended = np.concatenate([z, z[-2:0:-1]])
    spectrum = rfft(extended)
    q = 2.0 * np.pi * np.fft.rfftfreq(extended.size, dx)
    with np.errstate(divide="ignore"):
        wavelength = np.where(q > 0, 2.0 * np.pi / np.where(q > 0, q, 1.0), np.inf)
    mask = (wavelength >= lambda_min) & (wavelength < lambda_max)
    mask[0] = keep_mean
    return irfft(spectrum * mask, extended.size)[:n]
