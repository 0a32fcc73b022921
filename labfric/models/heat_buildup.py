"""Heat build-up in a rubber block from its hysteresis losses (thesis section 4.6.2, Eqs. 115-117;
physics.md section 8).

The block is a semi-infinite solid y >= 0 (y the depth below the sliding surface) with the heat
source of the dissipated power, Q(y) = Q0 exp(-a y) (W/m^3; Q0 and a from the exponential fit of
the solver's dissipation profile), constant in time from t = 0, and starts at the lubricant's
temperature. With the conductivity K (W/(m K)) and the diffusivity k (m^2/s):

    d^2 T / dy^2 - (1/k) dT/dt + Q / K = 0                                         (Eq. 115)

``boundary='fixed'`` (the lubricated case, Eq. 116: the liquid's high heat transfer holds the
surface at its temperature, dT = 0 at y = 0) has the closed form of Carslaw & Jaeger (Conduction of
Heat in Solids, 2nd ed. 1959, section 2.14) that the thesis quotes as Eq. 117:

    dT = Q0/(K a^2) { -erf(w) + 1 - exp(-a y)
                      + 1/2 exp(u^2 - a y) erfc(u - w) - 1/2 exp(u^2 + a y) erfc(u + w) },
    u = a sqrt(k t), w = y / (2 sqrt(k t)).

It tends to the steady state Q0/(K a^2) (1 - exp(-a y)), at most Q0/(K a^2) deep in the block,
with the time scale 1/(k a^2). The products exp(.) erfc(.) are evaluated as
erfcx(.) exp(-w^2) (``scipy.special.erfcx``), which neither overflows nor loses precision for
a sqrt(k t) >> 1.

``boundary='insulated'`` (no heat leaves through the surface, dT/dy = 0 at y = 0; the dry limit
without heat transfer to the substrate) has no steady state; it is evaluated by Duhamel's
principle with the even image of the source: dT(y, t) = (k Q0 / K) int_0^t G(y, s) ds with
G(y, s) = 1/2 exp(a^2 k s) [exp(-a y) erfc((2 a k s - y)/(2 sqrt(k s))) + exp(a y) erfc((2 a k s + y)/(2 sqrt(k s)))],
the source convolved with the heat kernel (the same expression with a minus sign between the
terms is the fixed case, which the tests use as a check of both).
"""

from __future__ import annotations

import numpy as np

from labfric.errors import InputError


def _check(Q0, a, conductivity, diffusivity):
    if not (np.isfinite(Q0) and Q0 >= 0):
        raise InputError(f"heat build-up: Q0 must be >= 0 W/m^3, got {Q0}")
    if not (np.isfinite(a) and a > 0):
        raise InputError(f"heat build-up: the decay rate a (1/m) must be > 0, got {a}")
    if not (conductivity > 0 and diffusivity > 0):
        raise InputError("heat build-up: conductivity and diffusivity must be > 0")


def source_from_profile(depth_m, q_W_m3, power_W_m2: float | None = None, method: str = "moments") -> dict:
    """Q0 (W/m^3) and a (1/m) of the exponential source from a dissipation profile q(y) (see the
    module docstring): ``moments`` (Q0/a = the power, 1/a = the mean depth) or ``fit`` (least
    squares on ln q where q >= 1e-4 max q, Q0 and a as fitted). ``power_W_m2``: the dissipated power
    mu_hys sigma0 v the solver reports (default: the profile's own integral). Also returns the
    profile's integral, the power used, the unresolved share and the mean depth."""
    y = np.asarray(depth_m, float)
    q = np.asarray(q_W_m3, float)
    ok = np.isfinite(y) & np.isfinite(q) & (y >= 0)
    y, q = y[ok], np.maximum(q[ok], 0.0)
    if y.size < 3 or not np.any(q > 0):
        raise InputError("heat build-up: the dissipation profile needs at least 3 depths with q > 0")
    order = np.argsort(y)
    y, q = y[order], q[order]
    integral = float(np.trapezoid(q, y))
    moment = float(np.trapezoid(q * y, y))
    power = integral if power_W_m2 is None else float(power_W_m2)
    if not (power > 0 and np.isfinite(power)):
        raise InputError(f"heat build-up: the dissipated power must be > 0 W/m^2, got {power}")
    missing = max(power - integral, 0.0)
    # heat produced above the first sampled depth: at half of it (it matters little: shallow)
    mean_depth = (moment + missing * 0.5 * y[0]) / (integral + missing)
    out = {"profile_integral_W_m2": integral, "power_W_m2": power, "unresolved_share": missing / power,
           "mean_depth_m": mean_depth, "method": method}
    if method == "moments":
        a = 1.0 / mean_depth
        out.update(Q0_W_m3=power * a, a_1_m=a)
    elif method == "fit":
        keep = q >= 1e-4 * q.max()
        slope, intercept = np.polyfit(y[keep], np.log(q[keep]), 1)
        if not slope < 0:
            raise InputError("heat build-up: the dissipation profile does not decay with depth; no exponential fit")
        out.update(Q0_W_m3=float(np.exp(intercept)), a_1_m=float(-slope))
    else:
        raise InputError(f"heat build-up: source method must be 'moments' or 'fit', got {method!r}")
    out["energy_balance_error"] = out["Q0_W_m3"] / out["a_1_m"] / power - 1.0
    return out


def steady_rise_K(Q0: float, a: float, conductivity: float) -> float:
    """The largest rise of the fixed-surface case, reached deep in the block as t -> inf."""
    return Q0 / (conductivity * a * a)


def temperature_rise_fixed(y, t, Q0: float, a: float, conductivity: float, diffusivity: float):
    """dT (K) at depths ``y`` (m) and times ``t`` (s), broadcast together; Eq. 117."""
    from scipy.special import erf, erfcx

    _check(Q0, a, conductivity, diffusivity)
    y = np.asarray(y, float)
    t = np.asarray(t, float)
    if np.any(y < 0) or np.any(t < 0):
        raise InputError("heat build-up: depths and times must be >= 0")
    y, t = np.broadcast_arrays(y, t)
    out = np.zeros(y.shape)
    pos = t > 0
    yy, tt = y[pos], t[pos]
    root = np.sqrt(diffusivity * tt)
    u = a * root
    w = yy / (2.0 * root)
    # 1/2 exp(u^2 - a y) erfc(u - w): u^2 - a y = u^2 - 2 u w; for u - w >= 0 use erfcx
    d = u - w
    plus_term = np.where(d >= 0, erfcx(np.maximum(d, 0)) * np.exp(-w * w),
                         np.exp(np.minimum(u * u - 2 * u * w, 700.0)) * (2.0 - erfcx(np.maximum(-d, 0)) * np.exp(-d * d)))
    minus_term = erfcx(u + w) * np.exp(-w * w)
    out[pos] = (Q0 / (conductivity * a * a)) * (-erf(w) + 1.0 - np.exp(-a * yy) + 0.5 * plus_term - 0.5 * minus_term)
    return out


def _kernel(y, s, a, k, sign):
    from scipy.special import erfcx

    root = np.sqrt(k * s)
    w = y / (2 * root)
    u = a * root
    # exp(a^2 k s - a y) erfc(u - w) and exp(a^2 k s + a y) erfc(u + w), as in temperature_rise_fixed
    d = u - w
    first = np.where(d >= 0, erfcx(np.maximum(d, 0)) * np.exp(-w * w),
                     np.exp(np.minimum(u * u - 2 * u * w, 700.0)) * (2.0 - erfcx(np.maximum(-d, 0)) * np.exp(-d * d)))
    second = erfcx(u + w) * np.exp(-w * w)
    return 0.5 * (first + sign * second)


def temperature_rise_duhamel(y, t, Q0: float, a: float, conductivity: float, diffusivity: float,
                             boundary: str = "insulated"):
    """dT (K) by Duhamel's integral over the source's history (see the module docstring); ``y`` and
    ``t`` scalars or 1-D arrays broadcast together. ``boundary`` 'insulated' or 'fixed'."""
    from scipy.integrate import quad

    _check(Q0, a, conductivity, diffusivity)
    if boundary not in ("fixed", "insulated"):
        raise InputError(f"heat build-up: boundary must be 'fixed' or 'insulated', got {boundary!r}")
    sign = -1.0 if boundary == "fixed" else 1.0
    y, t = np.broadcast_arrays(np.asarray(y, float), np.asarray(t, float))
    out = np.zeros(y.shape)
    for idx in np.ndindex(y.shape):
        if t[idx] <= 0:
            continue
        yy = float(y[idx])
        val, _ = quad(lambda s: float(_kernel(yy, s, a, diffusivity, sign)), 0.0, float(t[idx]),
                      limit=200, epsabs=0.0, epsrel=1e-10)
        out[idx] = diffusivity * Q0 / conductivity * val
    return out


def temperature_rise(y, t, Q0, a, conductivity, diffusivity, boundary: str = "fixed"):
    """dT (K): the closed form for 'fixed', Duhamel's integral for 'insulated'."""
    if boundary == "fixed":
        return temperature_rise_fixed(y, t, Q0, a, conductivity, diffusivity)
    return temperature_rise_duhamel(y, t, Q0, a, conductivity, diffusivity, boundary)


def diffusivity_from(conductivity: float, specific_heat: float, density: float) -> float:
    """k = K / (rho c) in m^2/s from K (W/(m K)), c (J/(kg K)) and rho (kg/m^3)."""
    if not (conductivity > 0 and specific_heat > 0 and density > 0):
        raise InputError("heat build-up: conductivity, specific heat and density must be > 0")
    return conductivity / (specific_heat * density)


# --- two length scales (issue 19): the multi-indenter's micro wave inside the macro contact -------
#
# The thesis (section 4.3.2) superposes the multi-indenter's 2 mm macro wave and its 20 um / 8 um
# micro wave. The micro wave is excited only inside the macro contact (area fraction f), where the
# local mean pressure is sigma0 / f, so per nominal area it adds the power f mu_micro (sigma0 / f) v
# = mu_micro sigma0 v (mu_micro solved at the local pressure) and the dissipation density f q_micro(y).
# Eq. 115 is linear in Q, so the rise of the summed source Q0_1 exp(-a_1 y) + Q0_2 exp(-a_2 y) is the
# sum of Eq. 117 for each term: exact. The thesis' own procedure (section 4.6.2) instead fits one
# exponential to the total density (R^2 about 0.92 in its FE); ``single_exponential_fit`` does that
# with the power kept exact (Q0 = P a), and says by R^2 how far the sum is from one exponential.


def micro_in_macro_contact(depth_m, q_local_W_m3, mu_micro_local: float, local_pressure_Pa: float,
                           contact_fraction: float, speed_m_s: float) -> dict:
    """The micro wave's source per nominal area from its solution under the macro contact's local
    pressure: the profile f q_local(y), the power f mu_micro p_local v (= mu_micro sigma0 v when
    p_local = sigma0 / f), as ``source_from_profile`` (moments) returns it."""
    if not 0 < contact_fraction <= 1:
        raise InputError(f"heat build-up: the macro contact fraction must be in (0, 1], got {contact_fraction}")
    if not (mu_micro_local >= 0 and local_pressure_Pa > 0 and speed_m_s > 0):
        raise InputError("heat build-up: the micro wave needs mu >= 0, a local pressure > 0 and a speed > 0")
    power = contact_fraction * mu_micro_local * local_pressure_Pa * speed_m_s
    return source_from_profile(depth_m, contact_fraction * np.asarray(q_local_W_m3, float), power, "moments")


def superposed_rise(y, t, terms, conductivity: float, diffusivity: float, boundary: str = "fixed"):
    """dT (K) of the source sum_i Q0_i exp(-a_i y), ``terms`` [(Q0_i, a_i)]: the sum of each term's
    rise (Eq. 115 is linear)."""
    return sum(temperature_rise(y, t, Q0, a, conductivity, diffusivity, boundary) for Q0, a in terms)


def single_exponential_fit(depth_m, q_W_m3, power_W_m2: float, floor: float = 1e-4) -> dict:
    """One exponential q ~ Q0 exp(-a y) through a (summed) dissipation profile, the thesis' procedure:
    a from least squares on ln q over the depths where q >= ``floor`` max q, R^2 on ln q there, and
    Q0 = P a so that Q0 / a is the dissipated power P (the energy balance kept exact)."""
    y = np.asarray(depth_m, float)
    q = np.asarray(q_W_m3, float)
    keep = np.isfinite(y) & np.isfinite(q) & (q > 0)
    y, q = y[keep], q[keep]
    if y.size < 3:
        raise InputError("heat build-up: the profile needs at least 3 depths with q > 0 for an exponential fit")
    keep = q >= floor * q.max()
    slope, intercept = np.polyfit(y[keep], np.log(q[keep]), 1)
    if not slope < 0:
        raise InputError("heat build-up: the dissipation profile does not decay with depth; no exponential fit")
    ln_q = np.log(q[keep])
    resid = ln_q - (intercept + slope * y[keep])
    r2 = 1.0 - float(np.sum(resid**2) / np.sum((ln_q - ln_q.mean())**2))
    a = float(-slope)
    return {"a_1_m": a, "Q0_W_m3": float(power_W_m2) * a, "r_squared": r2, "power_W_m2": float(power_W_m2),
            "fitted_Q0_W_m3": float(np.exp(intercept))}


def summed_profile(profiles) -> tuple[np.ndarray, np.ndarray]:
    """The sum of dissipation profiles [(depth_m, q_W_m3)] on the union of their depths (log-log
    interpolation inside each profile; above its first depth a profile keeps its first value,
    below its last it is 0)."""
    y = np.unique(np.concatenate([np.asarray(d, float) for d, _ in profiles]))
    y = y[y > 0]
    total = np.zeros_like(y)
    for d, q in profiles:
        d, q = np.asarray(d, float), np.maximum(np.asarray(q, float), 1e-300)
        order = np.argsort(d)
        d, q = d[order], q[order]
        ok = d > 0
        part = np.exp(np.interp(np.log(y), np.log(d[ok]), np.log(q[ok])))
        part[y > d[ok][-1]] = 0.0
        total += part
    return y, total
