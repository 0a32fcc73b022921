"""friction_prediction: the hybrid model's friction of one compound on one substrate for every
condition of the scene, against the measured friction (thesis section 4.7, Eqs. 105, 106, 114;
physics.md section 5):

    mu_dry(v) = mu_hys(v) + mu_adh(v),      mu_wet(v) = mu_hys(v) + alpha(v) mu_adh(v)

mu_hys and its error from the solver (``hysteresis``: the substrate's step), mu_adh from the dry
``adhesion`` fit on that hysteresis, alpha per lubricant from the ``wet_adhesion`` steps built on
that adhesion step: the *predicted* alpha (``alpha_source=predicted``, the default: the dewetting
step's squeeze-out model, the same physics for every lubricant), or the measured one
(``alpha_source=measured``: the wet curve is then reproduced from its own data, a consistency
check, not a prediction; also the fallback, with a warning, where no prediction exists).

The step finds its partners itself: it collects every ``adhesion`` and ``wet_adhesion`` result of
the scene and keeps those computed on its own hysteresis step (their ``info["upstream"]``), so one
``friction_prediction`` step per substrate needs only ``results = { hysteresis = "<step>" }``.
Without a dry adhesion result on that hysteresis it stops: no prediction without a dry measurement
(or given adhesion parameters).

Per condition and measured speed: ``mu_predicted``, its band ``mu_predicted_lo/hi`` =
mu_predicted -+ (1.96 alpha sd(mu_adh) + |mu_hys| e_hys) (the adhesion fit's covariance by the
delta method, and the solver's relative error estimate e_hys), ``mu_hys``, ``mu_adh`` (= alpha
mu_adh,dry, the adhesion part of this condition), ``hysteresis_share`` = mu_hys / mu_predicted,
``mu_measured`` with its scatter ``mu_measured_std``, and ``relative_error`` = (mu_predicted -
mu_measured) / mu_measured; per condition the RMS and maximum |relative error|. Where the
hysteresis was solved per length scale (``scales=separate``), mu_hys is their sum and
``mu_hys_parts`` gives each scale's part. ``curves`` holds the predicted curve of every condition
on the adhesion grid (for the plot).

Frictional heating (``thermal = "flash"``, the default where thermal data exist; issue 19;
physics and sources in ``labfric.models.flash_temperature``): at each speed the heat mu sigma0 v
raises the contacts by the flash temperature (Jaeger's moving band, the solver's contacts as a
periodic array) plus the block's background rise (Table 17's rubber), both on the share of the heat
that enters the rubber; the rest leaves through the contacts into the substrate (Table 17's
interface conductance, the substrate's own conduction), both bodies at one contact temperature, and the rubber's response is taken at those temperatures through the
master curve's shift (the ``mastering`` result's WLF and Arrhenius b_T; else the hysteresis result's
WLF): mu_hys and A_c at the bulk temperature (mu_hys(a_T v) b'/b'', A_c(a_T v) b'^(1/2): the loss
tangent's and a line contact's vertical shifts), tau_s at the contacts' (tau_s(a_T v) / b'), solved
as a fixed point per speed (``thermal_tolerance``; ``iterations_max`` reported; divergence: exit 2
naming the speed and the last two temperatures). The dry adhesion step fitted the isothermal law to
a run that was itself heated; so its parameters are refitted here: the heated friction itself
(the same fixed point, shift and contacts as the prediction) fitted to the dry run by weighted
least squares (Gauss-Newton from the isothermal fit), its 95 % intervals from that model's
Jacobian (``adhesion_thermal``); and ``mu_predicted_isothermal`` is that material without heating,
``heating_share`` = 1 - mu_predicted / mu_predicted_isothermal. Missing thermal data: isothermal,
with one warning; a contact beyond the master curve's measured temperatures: a warning naming both.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pandas as pd

from labfric import hookimpl
from labfric.analysis import Analysis, Inputs, Parameter, ReportSection, Result
from labfric.errors import InputError
from labfric.models.adhesion import interpolate_log_speed

Z95 = 1.959963984540054
ORDER = {"dry": 0, "water": 1, "water+soap": 2, "soap": 3}


def _collected(inputs: Inputs, name: str) -> dict:
    """{step: result} of the collected results '<name>@<step>' (and a plain '<name>' one)."""
    out = {k.split("@", 1)[1]: r for k, r in inputs.results.items() if k.startswith(name + "@")}
    if name in inputs.results and not out:
        out[inputs.results[name].info.get("step") or name] = inputs.results[name]
    return out


def outside_uncertainty(pred, half, mu_meas, mu_std):
    """Per speed: does the measurement lie outside the prediction's 95 % band widened by the
    measurement's own 95 % scatter (|pred - meas| > half + 1.96 sd_meas)? Both uncertainties are the
    ones the prediction states; a miss beyond them is a model error, not noise."""
    pred, half, mu_meas = (np.asarray(a, float) for a in (pred, half, mu_meas))
    sd = np.nan_to_num(np.asarray(mu_std, float)) if mu_std is not None else np.zeros(len(pred))
    return np.abs(pred - mu_meas) > half + Z95 * sd


def _miss_warning(name, v, outside, rel, rms, alpha, alpha_measured) -> str | None:
    """The loud line when a condition's prediction misses its measurement beyond both uncertainties
    at more than half of its speeds (the report's error table alone is easy to overlook)."""
    n, k = len(outside), int(np.count_nonzero(outside))
    if n == 0 or 2 * k <= n:
        return None
    i = int(np.argmax(np.abs(rel)))
    text = (f"{name}: the prediction misses the measurement beyond both uncertainties at {k} of {n} speeds "
            f"(RMS relative error {rms:.0%}, {rel[i]:+.0%} at {v[i]:.3g} m/s)")
    if alpha_measured is not None:
        text += (f"; there alpha predicted {alpha[i]:.2f} against {alpha_measured[i]:.2f} from the run (Eq. 114): "
                 "the wet model is what misses")
    return text


def _interp_grid(v, grid: pd.DataFrame, column: str):
    values = grid[column].to_numpy(dtype=float)
    return interpolate_log_speed(v, grid["speed_m_s"].to_numpy(float), values, "friction_prediction")


# ---------------------------------------------------------------------------------------------
# frictional heating (issue 19): the flash temperature fed back into mu(v)
# ---------------------------------------------------------------------------------------------

#: the A_c dependence on the modulus level at a fixed excitation: A_c ~ (p / E)^(1/2), the 2-D Hertz
#: line contact of a rounded tip (contact half-width ~ sqrt(F R / E*))
AREA_MODULUS_EXPONENT = 0.5
#: the thermal refit stops after a Gauss-Newton step on the heated friction's own Jacobian that
#: changes no parameter by more (relative): what remains after it is of the order of its square
#: (4e-4), far inside the 95 % intervals (several per cent)
REFIT_TOLERANCE = 2e-2
#: at most this many Gauss-Newton steps, each halved at most REFIT_HALVINGS times
REFIT_ROUNDS = 8
REFIT_HALVINGS = 6
#: the heated friction's fixed point in the refit (K), each evaluation warm-started: the iteration
#: contracts by |T d ln mu / dT| ~ 0.05 per step, so the temperatures are within ~5e-5 K and mu
#: within ~1e-7 (relative), far below what the forward differences of REFIT_STEP change (~1e-3)
REFIT_TOLERANCE_K = 1e-3
#: the forward differences' fixed point (K): one step from the point's temperatures (see the refit)
REFIT_DIFFERENCE_TOLERANCE_K = 0.1
#: forward-difference step of the heated friction's Jacobian in ln tau_s0, ln v_c and n: its
#: truncation error (~ the step, relative) is far below the intervals' own precision
REFIT_STEP = 1e-3


@functools.lru_cache(maxsize=4)
def _table17(body: str) -> dict | None:
    from labfric.data import read_table

    t = read_table("thermal_table17.csv")
    rows = t[t["body"].str.strip().str.lower().str.startswith(body)]
    if rows.empty:
        return None
    r = rows.iloc[0]
    K = float(r["thermal_conductivity_W_per_mK"])
    return {"K": K, "k": K / (float(r["specific_heat_J_per_kgK"]) * float(r["density_g_per_cm3"]) * 1e3),
            "h": float(r["thermal_conductance_W_per_m2K"])}


def _log_interp(v, vk, values):
    """Linear in log10 v, extrapolated linearly beyond the ends (a hotter point reaches below the
    slowest computed speed); returns the values and whether any point was extrapolated."""
    x, xk = np.log10(np.asarray(v, float)), np.log10(np.asarray(vk, float))
    out = np.interp(x, xk, values)
    lo, hi = x < xk[0], x > xk[-1]
    slack = math.log10(1.02)  # 2 % beyond the ends counts as the end (as interpolate_log_speed)
    if len(xk) > 1:
        out = np.where(lo, values[0] + (values[1] - values[0]) / (xk[1] - xk[0]) * (x - xk[0]), out)
        out = np.where(hi, values[-1] + (values[-1] - values[-2]) / (xk[-1] - xk[-2]) * (x - xk[-1]), out)
    return out, bool(np.any((x < xk[0] - slack) | (x > xk[-1] + slack)))


def _contact_patches(hys) -> tuple[np.ndarray, np.ndarray] | None:
    """(speeds, contact patches per period) counted on the solver's contact pressure table."""
    t = getattr(hys, "tables", {}).get("contact_pressure") if hys is not None else None
    if t is None:
        return None
    speeds, counts = [], []
    for c in t.columns:
        if c.startswith("pressure_Pa_v="):
            loaded = t[c].to_numpy(float) > 0
            starts = int(np.sum(loaded & ~np.roll(loaded, 1)))
            speeds.append(float(c.split("=", 1)[1]))
            counts.append(max(starts, 1))
    return (np.array(speeds), np.array(counts, float)) if speeds else None


def _thermal_setup(inputs: Inputs, params: dict, hys, warnings: list) -> dict | None:
    """What the heating needs, or None (isothermal, said once) where thermal data are missing."""
    from labfric.models.flash_temperature import TemperatureShift, ThermalData

    if params["thermal"] == "none":
        return None
    missing = []
    m = inputs.results.get("mastering")
    shift = None
    if m is not None and m.data.get("wlf"):
        shift = TemperatureShift.from_mastering(m.data)
    elif hys is not None and (hys.data.get("temperature") or {}).get("wlf"):
        t = hys.data["temperature"]
        shift = TemperatureShift(float(t["wlf"]["C1"]), float(t["wlf"]["C2"]), float(t["reference_temperature_C"]),
                                 source="the hysteresis result's WLF (horizontal only)")
    else:
        missing.append("no WLF shift (a mastering result)")
    if hys is None:
        missing.append("no hysteresis result (contacts, temperature)")
    rubber = _table17("rubber")
    K_r = params.get("rubber_conductivity") or rubber["K"]
    k_r = params.get("rubber_diffusivity") or rubber["k"]
    substrate_name = " ".join(str(x) for x in ((hys.data.get("substrate") if hys is not None else "") or "",
                                               ((inputs.scene or {}).get("substrate") or {}).get("name") or ""))
    K_s, k_s = params.get("substrate_conductivity"), params.get("substrate_diffusivity")
    sub_source = "parameters"
    if (K_s is None or k_s is None) and any(w in substrate_name.lower() for w in ("multi-indenter", "alumin")):
        alu = _table17("alumin")
        K_s, k_s, sub_source = K_s or alu["K"], k_s or alu["k"], "thesis Table 17 (aluminium multi-indenter)"
    if K_s is None or k_s is None:
        missing.append(f"no thermal data of the substrate ({substrate_name.strip() or 'unnamed'}: give "
                       "substrate_conductivity and substrate_diffusivity)")
    if missing:
        warnings.append("thermal = flash: " + "; ".join(missing) + ": the prediction is isothermal")
        return None
    d = hys.data
    period = max(d["period_m"]) if isinstance(d.get("period_m"), list) else float(d.get("period_m") or 0.0)
    T0 = (d.get("temperature") or {}).get("temperature_C")
    if T0 is None:
        T0 = ((inputs.scene or {}).get("conditions") or {}).get("temperature_C", shift.T_ref)
    depth = None
    if d.get("dissipation_profile"):
        from labfric.models.heat_buildup import source_from_profile

        rows = sorted(d["dissipation_profile"], key=lambda r: r["speed_m_s"])
        depth = (np.array([r["speed_m_s"] for r in rows]),
                 np.array([source_from_profile(r["depth_m"], r["q_W_m3"])["mean_depth_m"] for r in rows]))
    data = ThermalData(float(K_r), float(k_r), float(K_s), float(k_s), params.get("contact_conductance") or rubber["h"],
                       float(params["block_length"]), float(params["sliding_distance"]),
                       source=f"rubber: {'parameters' if params.get('rubber_conductivity') else 'thesis Table 17'}; "
                              f"substrate: {sub_source}")
    return {"shift": shift, "data": data, "T0": float(T0), "period": period, "depth": depth,
            "patches": _contact_patches(hys), "pressure": float(d.get("pressure_Pa") or 0.26e6),
            "tolerance": float(params["thermal_tolerance"])}


def _heated(setup: dict, grid: pd.DataFrame, adh, name: str, v, alpha, warnings: list, start=None) -> dict:
    """mu_hys and mu_adh at the self-consistent temperatures of each speed ``v`` (see
    ``labfric.models.flash_temperature``): mu_hys and A_c at the bulk temperature, the interface's
    tau_s at the contact temperature, each through the master curve's shift."""
    from labfric.models.adhesion import shear_strength
    from labfric.models.flash_temperature import HeatingDiverged, solve_heating

    v = np.asarray(v, float)
    shift, T0 = setup["shift"], setup["T0"]
    vg = grid["speed_m_s"].to_numpy(float)
    mh_g, area_g, madh_g = (grid[c].to_numpy(float) for c in ("mu_hys", "contact_area_fraction", "mu_adh"))
    a = adh.data if hasattr(adh, "data") else adh

    def tau(speed):  # on the grid's speeds (the adhesion grid is tabulated at the hysteresis' speeds)
        return shear_strength(speed, a["tau_s0_Pa"], a["v_c_m_s"], a["n"], a["modulus_step"])

    area_iso = _log_interp(v, vg, area_g)[0]
    madh_iso = alpha * _log_interp(v, vg, madh_g)[0]
    tau_iso = tau(v)
    reached_out = []

    def friction_at(dTi, dTb):
        aTb, aTi = 10.0 ** shift.log10_aT(T0, dTb), 10.0 ** shift.log10_aT(T0, dTi)
        bSb, bLb = shift.bT(T0, dTb)
        bSi, _ = shift.bT(T0, dTi)
        mh, out1 = _log_interp(aTb * v, vg, mh_g)
        area, out2 = _log_interp(aTb * v, vg, area_g)
        reached_out.append(out1 or out2)
        mh = mh * bSb / bLb   # the loss tangent's vertical shift
        area = area * bSb ** AREA_MODULUS_EXPONENT
        madh = madh_iso * (tau(aTi * v) / bSi / tau_iso) * (area / area_iso)
        return mh + madh, area

    if setup["depth"] is not None:
        depth = np.exp(_log_interp(v, setup["depth"][0], np.log(setup["depth"][1]))[0])
    else:
        depth = np.full(v.shape, setup["period"] / (4.0 * math.pi))
    patches = 1.0
    if setup["patches"] is not None:
        sp, counts = setup["patches"]
        patches = counts[np.argmin(np.abs(np.log(v[:, None] / sp[None, :])), axis=1)]
    try:
        h = solve_heating(v, setup["pressure"], friction_at, setup["period"], depth, setup["data"],
                          lubricated=name != "dry", patches=patches, tolerance=setup["tolerance"], start=start)
    except HeatingDiverged as exc:
        raise InputError(f"friction_prediction ({name}): {exc}") from None
    aTb = 10.0 ** shift.log10_aT(T0, h.bulk_K)
    bSb, bLb = shift.bT(T0, h.bulk_K)
    mu_hys = _log_interp(aTb * v, vg, mh_g)[0] * bSb / bLb
    if any(reached_out):
        warnings.append(f"{name}: the heated rubber's equivalent speed a_T v reaches beyond the computed speeds "
                        f"({vg[0]:.3g}..{vg[-1]:.3g} m/s); mu_hys and A_c are extrapolated linearly in log v there")
    hottest = T0 + float(np.max(h.interface_K, initial=0.0))
    if shift.measured_C is not None and not (shift.measured_C[0] <= hottest <= shift.measured_C[1]):
        warnings.append(f"{name}: the contact reaches {hottest:.1f} degC, outside the master curve's measured range "
                        f"{shift.measured_C[0]:.1f}..{shift.measured_C[1]:.1f} degC (the shift is extrapolated)")
    return {"mu": h.mu, "mu_hys": mu_hys, "mu_adh": h.mu - mu_hys, "interface_K": h.interface_K, "bulk_K": h.bulk_K,
            "flash_K": h.flash_K, "background_K": h.background_K, "power_W_m2": h.power_W_m2,
            "area_fraction": h.area_fraction, "iterations": h.iterations}


def _mu_adh_grid(p: dict, a: dict, vg, ag, pressure: float):
    from labfric.models.adhesion import adhesion_friction

    return adhesion_friction(vg, ag, pressure, p["tau_s0_Pa"], p["v_c_m_s"], p["n"], float(a["modulus_step"]))


def _thermal_adhesion(setup: dict, grid: pd.DataFrame, adh, warnings: list):
    """The dry adhesion parameters whose *heated* friction reproduces the dry run: the adhesion step
    fits the isothermal Eq. 40 / 110 to a run that was heated, so its tau_s0, v_c, n carry the
    heating. Here the heated friction itself (``_heated``: the same fixed point, shift and contacts
    as the prediction) is fitted to the measured dry mu by weighted least squares (the adhesion
    step's weights: the measured scatter, else relative; its fixed parameters; n within its bounds):
    Gauss-Newton from the isothermal fit: the first step on Eq. 110's analytic Jacobian with the
    heating's factor held, then on the heated friction's Jacobian by forward differences (REFIT_STEP
    in ln tau_s0, ln v_c and n, each evaluation warm-started from the point's temperatures), a step
    halved while it does not lower the sum of squares, until one of the latter changes no parameter
    by more than REFIT_TOLERANCE (relative; that last step is taken on the linearised residual); its
    Jacobian
    gives the 95 % intervals (``linearised_intervals``, the adhesion fit's rules), so they carry how
    the heating moves with the parameters. Returns (parameters, grid with mu_adh of those
    parameters) or None where the step has no fitted curve."""
    from labfric.models.adhesion import (PARAMETERS, AdhesionFit, adhesion_friction, adhesion_gradient,
                                         check_v_c_reached, linearised_intervals, parameters_of)

    a = adh.data
    if not a.get("curve") or not a.get("fitted"):
        return None
    c = pd.DataFrame(a["curve"])
    v = c["speed_m_s"].to_numpy(float)
    mu_meas, std = c["mu_measured"].to_numpy(float), c["mu_measured_std"].to_numpy(float)
    scale = std if np.all(std > 0) else np.abs(mu_meas)
    pressure = float(a.get("pressure_Pa") or setup["pressure"])
    vg, ag = grid["speed_m_s"].to_numpy(float), grid["contact_area_fraction"].to_numpy(float)
    step = float(a["modulus_step"])
    free = [k for k in PARAMETERS if k in (a.get("fitted") or [])]
    held = {k: float(a[k]) for k in PARAMETERS}
    hot = {**setup, "tolerance": REFIT_TOLERANCE_K}
    # a forward difference moves the temperatures by ~1e-3 of the rise: one fixed-point step from
    # the point's own temperatures leaves |T d ln mu / dT| ~ 0.05 of that move, i.e. 5 % of the
    # heating's part of the derivative, some 0.1-0.3 % of the Jacobian
    differences = {**setup, "tolerance": REFIT_DIFFERENCE_TOLERANCE_K}
    start = [None]                     # each evaluation starts from the last point's temperatures
    evaluations = [0]

    def unpack(theta):
        return parameters_of(theta, free, held)

    def weighted(theta, warm, setting=hot):
        q = unpack(theta)
        g = grid.copy()
        g["mu_adh"] = _mu_adh_grid(q, a, vg, ag, pressure)
        h = _heated(setting, g, {**q, "modulus_step": step}, "dry", v, np.ones(len(v)), [], start=warm)
        evaluations[0] += 1
        return (h["mu"] - mu_meas) / scale, (h["interface_K"], h["bulk_K"])

    def frozen_factor_jacobian(theta, r):
        """Eq. 110's analytic Jacobian times the heating's factor heated / isothermal held fixed
        (what the heating does to the derivatives left out): the first step's, which costs nothing."""
        q = unpack(theta)
        area = _interp_grid(v, grid, "contact_area_fraction")
        iso = _interp_grid(v, grid, "mu_hys") + adhesion_friction(v, area, pressure, q["tau_s0_Pa"], q["v_c_m_s"],
                                                                  q["n"], step)
        factor = (r * scale + mu_meas) / iso
        grad = adhesion_gradient(v, area, pressure, q["tau_s0_Pa"], q["v_c_m_s"], q["n"], step)
        return factor[:, None] * grad[:, [PARAMETERS.index(k) for k in free]] / scale[:, None]

    theta = np.array([held[k] if k == "n" else math.log(held[k]) for k in free], float)
    r0, start[0] = weighted(theta, None)
    change = math.inf
    for rounds in range(1, REFIT_ROUNDS + 1):
        eye = np.eye(len(free))
        if rounds == 1:
            J = frozen_factor_jacobian(theta, r0)
        else:
            J = np.column_stack([(weighted(theta + REFIT_STEP * eye[k], start[0], differences)[0] - r0) / REFIT_STEP
                                 for k in range(len(free))])
        delta = np.linalg.lstsq(J, -r0, rcond=None)[0]
        # relative change: ln tau_s0 and ln v_c are relative already, n divided by its value
        change = max(abs(d) / (abs(t) if k == "n" else 1.0) for k, d, t in zip(free, delta, theta + delta))
        if change < REFIT_TOLERANCE and rounds > 1:
            # what remains is of the order of change^2: the step taken on the linearised residual
            theta, r0 = theta + delta, r0 + J @ delta
            break
        for _ in range(REFIT_HALVINGS):
            trial = theta + delta
            r1, warm = weighted(trial, start[0])
            if r1 @ r1 <= r0 @ r0:
                break
            delta = delta / 2.0
        theta, r0, start[0] = trial, r1, warm
    if change > 10 * REFIT_TOLERANCE:
        warnings.append(f"the thermal refit of the dry adhesion parameters still changes them by {change:.2g} "
                        f"after {rounds} rounds")
    dof = len(v) - len(free)
    s2 = float(r0 @ r0 / dof) if dof > 0 else float("nan")
    notes: list[str] = []
    ci, undetermined, cov = linearised_intervals(lambda _: J, theta, free, s2, dof, notes)
    q = unpack(theta)
    check_v_c_reached(v, q["v_c_m_s"], free, ci, undetermined, notes)   # the adhesion fit's rule
    fit = AdhesionFit(tau_s0_Pa=q["tau_s0_Pa"], v_c_m_s=q["v_c_m_s"], n=q["n"], modulus_step=step, fitted=free,
                      ci95=ci, undetermined=undetermined, covariance=None if cov is None else cov.tolist(),
                      residual_std=math.sqrt(s2) if np.isfinite(s2) else float("nan"), dof=dof, notes=notes)
    g = grid.copy()
    g["mu_adh"] = _mu_adh_grid(q, a, vg, ag, pressure)
    sd = fit.mu_adh_std(vg, ag, pressure)
    g["mu_adh_std"] = np.where(np.isfinite(sd), sd, np.nan)
    warnings += [f"thermal refit of the dry adhesion parameters: {n}" for n in notes]
    current = {k: q[k] for k in PARAMETERS}
    return ({**current, "modulus_step": step, "ci95": fit.ci95, "rounds": rounds, "evaluations": evaluations[0],
             "residual_std": fit.residual_std, "undetermined": fit.undetermined, "fitted": fit.fitted}, g)


def _chosen_steps(inputs: Inputs):
    """The hysteresis result, its step name, the one dry adhesion step on it (name, result) and the
    wet steps on that adhesion step: (hys, hys_step, adh_step, adh, wets)."""
    hys = inputs.results.get("hysteresis")
    hys_step = hys.info.get("step") if hys is not None else None
    adhesions = _collected(inputs, "adhesion")
    wets = _collected(inputs, "wet_adhesion")
    if hys_step is not None:
        adhesions = {s: r for s, r in adhesions.items()
                     if (r.info.get("upstream") or {}).get("hysteresis", r.data.get("hysteresis_step")) == hys_step}
    if not adhesions:
        where = f" on the hysteresis step {hys_step!r}" if hys_step else ""
        raise InputError(f"friction_prediction: no dry adhesion result{where}: a prediction needs a dry measurement "
                         "(an adhesion step with the dry friction_curve) or given tau_s0, v_c, n")
    if len(adhesions) > 1:
        raise InputError(f"friction_prediction: several adhesion steps ({', '.join(adhesions)}) on the same "
                         "hysteresis; give one friction_prediction step per adhesion step")
    adh_step, adh = next(iter(adhesions.items()))
    wets = {s: r for s, r in wets.items() if (r.info.get("upstream") or {}).get("adhesion", adh_step) == adh_step}
    return hys, hys_step, adh_step, adh, wets


def friction_prediction(inputs: Inputs, params: dict) -> Result:
    warnings: list[str] = []
    hys, hys_step, adh_step, adh, wets = _chosen_steps(inputs)
    grid = pd.DataFrame(adh.data["grid"])
    grid["mu_adh_std"] = grid["mu_adh_std"].astype(float)
    parts = []
    if hys is not None and hys.data.get("mu_hys_per_scale"):
        hv = np.asarray(hys.data["speeds_m_s"], float)
        parts = [(str(p.get("scale")), hv, np.asarray(p["mu_hys"], float)) for p in hys.data["mu_hys_per_scale"]]

    conditions = []
    curves = []
    vg = grid["speed_m_s"].to_numpy(float)
    setup = _thermal_setup(inputs, params, hys, warnings)
    max_iterations = [0]
    adhesion_thermal, heat_params = None, adh
    if setup is not None:
        refit = _thermal_adhesion(setup, grid, adh, warnings)
        if refit is not None:
            adhesion_thermal, grid = refit
            heat_params = adhesion_thermal

    def heated(name, v, alpha):
        if setup is None:
            return None
        h = _heated(setup, grid, heat_params, name, v, alpha, warnings)
        max_iterations[0] = max(max_iterations[0], h["iterations"])
        return h

    def condition_block(name, v, mu_meas, mu_std, alpha, alpha_note, alpha_measured=None):
        mu_hys = _interp_grid(v, grid, "mu_hys")
        mu_adh_dry = _interp_grid(v, grid, "mu_adh")
        sd = _interp_grid(v, grid, "mu_adh_std") if grid["mu_adh_std"].notna().all() else np.zeros(len(v))
        err_hys = _interp_grid(v, grid, "mu_hys_error")
        mu_adh = alpha * mu_adh_dry
        pred_iso = mu_hys + mu_adh
        heat = heated(name, v, alpha)
        if heat is not None:
            mu_hys_iso, mu_adh_iso = mu_hys, mu_adh
            mu_hys, mu_adh, pred = heat["mu_hys"], heat["mu_adh"], heat["mu"]
        else:
            mu_hys_iso, mu_adh_iso, pred = mu_hys, mu_adh, pred_iso
        half = Z95 * alpha * sd + err_hys
        rel = (pred - mu_meas) / mu_meas if mu_meas is not None else None
        points = _points(v, pred, half, mu_hys, mu_adh, alpha, mu_meas, mu_std, rel, pred_iso, mu_hys_iso, mu_adh_iso,
                         heat)
        if parts:
            for i, row in enumerate(points):
                row["mu_hys_parts"] = {s: float(interpolate_log_speed([v[i]], hv_, m_)[0]) for s, hv_, m_ in parts}
        rel_ok = np.abs(rel) if rel is not None else np.array([])
        rms = float(math.sqrt(np.mean(rel_ok ** 2))) if len(rel_ok) else None
        outside = outside_uncertainty(pred, half, mu_meas, mu_std) if mu_meas is not None else np.zeros(0, bool)
        miss = _miss_warning(name, v, outside, rel, rms, alpha, alpha_measured) if rms is not None else None
        if miss:
            warnings.append(miss)
        conditions.append({"name": name, "points": points, "alpha_source": alpha_note, "rms_relative_error": rms,
                           "max_relative_error": float(np.max(rel_ok)) if len(rel_ok) else None,
                           "speeds_outside_uncertainty": int(np.count_nonzero(outside))})

    # dry: the adhesion fit's own measurement
    curve = adh.data.get("curve") or []
    dry_name = adh.data.get("condition") or "dry"
    if curve:
        c = pd.DataFrame(curve)
        condition_block(dry_name, c["speed_m_s"].to_numpy(float), c["mu_measured"].to_numpy(float),
                        c["mu_measured_std"].to_numpy(float), np.ones(len(c)), "dry: alpha = 1")
    else:
        warnings.append("the adhesion parameters were given, not fitted: no dry measurement to compare with")
    curves.append(_curve(dry_name, vg, grid["mu_hys"].to_numpy() + grid["mu_adh"].to_numpy(), heated,
                         np.ones(len(vg))))

    for step, w in sorted(wets.items(), key=lambda kv: ORDER.get(kv[1].data.get("condition") or "", 9)):
        d = w.data
        name = d.get("condition") or d.get("liquid") or step
        warnings.extend(f"{name} ({step}): {text}" for text in w.warnings)  # the wet step's validity warnings
        rows = pd.DataFrame(d.get("alpha") or [])
        has_pred = bool(d.get("alpha_grid"))
        source = params["alpha_source"]
        if source == "predicted" and not has_pred:
            warnings.append(f"{name}: no predicted alpha ({d['model'].get('dewetting_source')}); the measured alpha "
                            "is used, so this curve is fitted to its own data, not predicted")
            source = "measured"
        if source == "measured" and rows.empty:
            warnings.append(f"{name}: neither measured nor predicted alpha; skipped")
            continue
        if has_pred:
            ag = pd.DataFrame(d["alpha_grid"])
            alpha_g = ag["alpha_predicted"].to_numpy(float)
            curves.append(_curve(name, ag["speed_m_s"].to_numpy(float),
                                 grid["mu_hys"].to_numpy() + alpha_g * grid["mu_adh"].to_numpy(), heated, alpha_g))
        if rows.empty:
            continue
        v = rows["speed_m_s"].to_numpy(float)
        if source == "predicted":
            alpha = rows["alpha_predicted"].to_numpy(float)
            note = f"predicted: {d['model']['name']}"
        else:
            alpha = rows["alpha_measured"].to_numpy(float)
            note = "measured (Eq. 114, the run's own data)"
        alpha_measured = rows["alpha_measured"].to_numpy(float) if source == "predicted" else None
        condition_block(name, v, rows["mu_measured"].to_numpy(float), rows["mu_measured_std"].to_numpy(float),
                        alpha, note, alpha_measured)

    substrate = None
    if hys is not None:
        substrate = hys.data.get("substrate")
    data = {"conditions": conditions, "curves": curves, "substrate": substrate, "hysteresis_step": hys_step,
            "adhesion_step": adh_step, "wet_steps": sorted(wets), "alpha_source": params["alpha_source"],
            "adhesion": {k: adh.data.get(k) for k in ("tau_s0_Pa", "v_c_m_s", "n", "ci95", "undetermined", "modulus_step")},
            "thermal": _thermal_summary(params, setup, max_iterations[0]), "adhesion_thermal": adhesion_thermal}
    return Result(data=data, tables=_tables(conditions), warnings=list(dict.fromkeys(warnings)))


def _points(v, pred, half, mu_hys, mu_adh, alpha, mu_meas, mu_std, rel, pred_iso, mu_hys_iso, mu_adh_iso,
            heat) -> list[dict]:
    """One row per speed of a condition (the CLI contract's ``points``)."""
    def temp(key, i):
        return 0.0 if heat is None else float(heat[key][i])

    return [{"speed_m_s": float(v[i]), "mu_predicted": float(pred[i]), "mu_predicted_lo": float(pred[i] - half[i]),
             "mu_predicted_hi": float(pred[i] + half[i]), "mu_hys": float(mu_hys[i]), "mu_adh": float(mu_adh[i]),
             "alpha": float(alpha[i]), "hysteresis_share": float(mu_hys[i] / pred[i]) if pred[i] else None,
             "mu_measured": None if mu_meas is None else float(mu_meas[i]),
             "mu_measured_std": None if mu_std is None else float(mu_std[i]),
             "relative_error": None if rel is None else float(rel[i]),
             "mu_predicted_isothermal": float(pred_iso[i]), "mu_hys_isothermal": float(mu_hys_iso[i]),
             "mu_adh_isothermal": float(mu_adh_iso[i]),
             "heating_share": float(1.0 - pred[i] / pred_iso[i]) if pred_iso[i] else None,
             "contact_temperature_rise_K": temp("interface_K", i), "bulk_temperature_rise_K": temp("bulk_K", i),
             "flash_temperature_K": temp("flash_K", i), "background_rise_K": temp("background_K", i)}
            for i in range(len(v))]


def _tables(conditions: list) -> dict:
    """The error table per condition and the points table (the report's and workbook's)."""
    error_table = pd.DataFrame([{"condition": c["name"], "points": len(c["points"]),
                                 "RMS relative error (%)": None if c["rms_relative_error"] is None else 100 * c["rms_relative_error"],
                                 "max relative error (%)": None if c["max_relative_error"] is None else 100 * c["max_relative_error"],
                                 "alpha": c["alpha_source"]} for c in conditions])
    point_rows = []
    for c in conditions:
        for p in c["points"]:
            point_rows.append({"condition": c["name"], "speed (m/s)": p["speed_m_s"], "mu predicted (-)": p["mu_predicted"],
                               "mu predicted low (-)": p["mu_predicted_lo"], "mu predicted high (-)": p["mu_predicted_hi"],
                               "mu_hys (-)": p["mu_hys"], "mu_adh (-)": p["mu_adh"], "alpha (-)": p["alpha"],
                               "hysteresis share (%)": None if p["hysteresis_share"] is None else 100 * p["hysteresis_share"],
                               "adhesion share (%)": None if p["hysteresis_share"] is None else 100 * (1 - p["hysteresis_share"]),
                               "mu measured (-)": p["mu_measured"], "mu measured std (-)": p["mu_measured_std"],
                               "relative error (%)": None if p["relative_error"] is None else 100 * p["relative_error"],
                               "mu predicted isothermal (-)": p["mu_predicted_isothermal"],
                               "heating share (%)": None if p["heating_share"] is None else 100 * p["heating_share"],
                               "contact temperature rise (K)": p["contact_temperature_rise_K"],
                               "bulk temperature rise (K)": p["bulk_temperature_rise_K"],
                               **{f"mu_hys {s} (-)": val for s, val in (p.get("mu_hys_parts") or {}).items()}})
    return {"errors": error_table, "points": pd.DataFrame(point_rows)}


def _curve(name, v, mu_iso, heated, alpha) -> dict:
    """A predicted curve for the plot; the heating computed at every fourth speed of the grid (and
    its ends) and interpolated in log v: the curve is smooth, the fixed point is the cost."""
    v, mu_iso = np.asarray(v, float), np.asarray(mu_iso, float)
    out = {"name": name, "speed_m_s": [float(x) for x in v], "mu_predicted_isothermal": [float(x) for x in mu_iso]}
    sub = np.unique(np.r_[np.arange(0, len(v), 4), len(v) - 1])
    heat = heated(name, v[sub], np.asarray(alpha, float)[sub])
    if heat is None:
        out["mu_predicted"] = out["mu_predicted_isothermal"]
        out["contact_temperature_rise_K"] = [0.0] * len(v)
        return out
    x, xs = np.log10(v), np.log10(v[sub])
    ratio = np.interp(x, xs, heat["mu"] / np.where(mu_iso[sub] != 0, mu_iso[sub], 1.0))
    out["mu_predicted"] = [float(x) for x in mu_iso * ratio]
    out["contact_temperature_rise_K"] = [float(t) for t in np.interp(x, xs, heat["interface_K"])]
    out["bulk_temperature_rise_K"] = [float(t) for t in np.interp(x, xs, heat["bulk_K"])]
    return out


def _thermal_summary(params: dict, setup: dict | None, iterations: int) -> dict:
    if setup is None:
        return {"model": "none", "requested": params["thermal"]}
    d = setup["data"]
    return {"model": "flash", "requested": params["thermal"], "shift_source": setup["shift"].source,
            "measured_range_C": list(setup["shift"].measured_C) if setup["shift"].measured_C else None,
            "test_temperature_C": setup["T0"], "thermal_data_source": d.source,
            "rubber_conductivity_W_mK": d.rubber_conductivity, "rubber_diffusivity_m2_s": d.rubber_diffusivity,
            "substrate_conductivity_W_mK": d.substrate_conductivity,
            "substrate_diffusivity_m2_s": d.substrate_diffusivity, "contact_conductance_W_m2K": d.contact_conductance,
            "block_length_m": d.block_length, "sliding_distance_m": d.sliding_distance,
            "tolerance_K": setup["tolerance"], "iterations_max": iterations,
            "contact_period_m": setup["period"]}


def _substrate_title(d: dict) -> str:
    """The substrate as a reader names it: a measured profile by its file and the hysteresis step
    that solved it ('hysteresis_granite: measured profile profilometer_gwyddion.txt'), not the
    hysteresis result's bare 'measurement FILE'."""
    text = str(d.get("substrate") or "")
    if text.startswith("measurement "):
        text = f"{d.get('hysteresis_step') or 'hysteresis'}: measured profile {text[len('measurement '):]}"
    return text[:80]


def plot(result: Result) -> dict:
    from labfric.figures import new_figure

    d = result.data
    thermal = (d.get("thermal") or {}).get("model") == "flash"
    # the page shows a figure at its width: three panels side by side would shrink the text below
    # 10 px, so the temperature rise goes under the friction (2 x 2, the fourth panel left out)
    fig, axes = new_figure(9.5, 7.6 if thermal else 4.0, ncols=2, nrows=2 if thermal else 1)
    if thermal:
        axes[3].set_axis_off()
    ax, ax2 = axes[0], axes[1]
    colours = {}
    # curves that nearly coincide (water+soap and soap) stay apart by their line style and width
    styles = [("-", 2.4), ("--", 1.8), ("-.", 1.6), (":", 2.0)]
    for i, c in enumerate(d["curves"]):
        colours[c["name"]] = f"C{i}"
        style, width = styles[i % len(styles)]
        ax.plot(c["speed_m_s"], c["mu_predicted"], style, color=f"C{i}", lw=width,
                label=f"{c['name']} predicted" + (" (flash temperature)" if thermal else ""),
                zorder=3 + len(d["curves"]) - i)
        if thermal:
            ax.plot(c["speed_m_s"], c["mu_predicted_isothermal"], style, color=f"C{i}", lw=0.8, alpha=0.6,
                    label=f"{c['name']} isothermal")
    for c in d["conditions"]:
        p = pd.DataFrame(c["points"])
        col = colours.setdefault(c["name"], f"C{len(colours)}")
        if p["mu_measured"].notna().any():
            marker = "osD^v"[list(colours).index(c["name"]) % 5]
            ax.errorbar(p["speed_m_s"], p["mu_measured"], yerr=p["mu_measured_std"], fmt=marker, color=col, ms=5,
                        capsize=3, label=f"{c['name']} measured")
        ax.fill_between(p["speed_m_s"], p["mu_predicted_lo"], p["mu_predicted_hi"], color=col, alpha=0.15, lw=0)
        ax2.plot(p["speed_m_s"], 100 * p["hysteresis_share"], "o-", color=col, ms=3, label=c["name"])
        if thermal:
            axes[2].plot(p["speed_m_s"], p["contact_temperature_rise_K"], "o-", color=col, ms=3,
                         label=f"{c['name']}: contacts")
            axes[2].plot(p["speed_m_s"], p["bulk_temperature_rise_K"], "s:", color=col, ms=3, mfc="none",
                         label=f"{c['name']}: bulk")
    ax.set_xscale("log")
    ax.set_xlabel("sliding speed (m/s)")
    ax.set_ylabel("friction coefficient μ")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    if thermal:  # ten entries would cover the curves: the legend fills the empty fourth panel
        axes[3].legend(*ax.get_legend_handles_labels(), loc="center", fontsize=8, ncol=2, frameon=False)
    else:
        ax.legend(fontsize=8, ncol=2)
    ax.set_title(_substrate_title(d), fontsize=9)
    ax2.set_xscale("log")
    ax2.set_ylim(0, 105)
    ax2.set_xlabel("sliding speed (m/s)")
    ax2.set_ylabel("hysteresis share of μ (%)")
    ax2.grid(True, which="both", lw=0.3, alpha=0.5)
    ax2.legend(fontsize=8)
    if thermal:
        ax3 = axes[2]
        ax3.set_xscale("log")
        ax3.set_xlabel("sliding speed (m/s)")
        ax3.set_ylabel("temperature rise (K)")
        ax3.grid(True, which="both", lw=0.3, alpha=0.5)
        ax3.legend(fontsize=8)
    return {"friction_prediction": fig}


def _thermal_html(d: dict) -> str:
    t = d.get("thermal") or {}
    if t.get("model") != "flash":
        return ("<p>Isothermal prediction (thermal = none" + ("" if t.get("requested") == "none" else
                                                           ": thermal data missing, see the warnings") + ").</p>")
    rows = []
    for c in d["conditions"]:
        fast = max(c["points"], key=lambda p: p["speed_m_s"])
        rows.append(f"{c['name']}: +{fast['contact_temperature_rise_K']:.2g} K at the contacts at "
                    f"{fast['speed_m_s']:g} m/s, μ {100 * (fast['heating_share'] or 0.0):+.2g} % lower than isothermal")
    return (f"<p>Frictional heating (thermal = flash): flash temperature of the contacts (Jaeger's moving band, "
            f"periodic) plus the block's background rise, fed back through the master curve's shift "
            f"({t['shift_source']}); thermal data {t['thermal_data_source']}; fixed point to {t['tolerance_K']:g} K "
            f"in at most {t['iterations_max']} iterations. " + "; ".join(rows) + ".</p>")


def _what_the_error_measures(alpha_note: str) -> str:
    if alpha_note.startswith("dry"):
        return "the fit itself: the adhesion parameters are fitted to this curve"
    if alpha_note.startswith("predicted"):
        return "a prediction: alpha from the wetting model, not fitted to this curve"
    return "fitted to its own data: alpha measured from this curve (Eq. 114)"


def _errors_in_words(result: Result):
    """The error table with what each number is (a fit's residual or a prediction's error)."""
    table = result.tables["errors"].copy()
    if "alpha" in table.columns:
        table.insert(1, "what the error measures", [_what_the_error_measures(str(a)) for a in table["alpha"]])
        # the wetting model's whole formula is its own section's; here one line per condition
        table["alpha"] = ["predicted by the wetting model (section 'Squeeze-out and dewetting')"
                          if str(a).startswith("predicted") else a for a in table["alpha"]]
    return table


def report(result: Result) -> ReportSection:
    from html import escape

    d = result.data
    a = d["adhesion"]
    und = ", ".join(a.get("undetermined") or []) or "none"
    html = (f"<p>Predicted friction on <b>{escape(str(d.get('substrate') or 'the substrate'))}</b> "
            f"(hysteresis step {escape(str(d['hysteresis_step']))}, adhesion step {escape(str(d['adhesion_step']))}, "
            f"wet steps {escape(', '.join(d['wet_steps']) or 'none')}): μ = μ_hys + α μ_adh (Eqs. 105, 106), "
            f"τ_s0 = {a['tau_s0_Pa']:.4g} Pa, v_c = {a['v_c_m_s']:.4g} m/s, n = {a['n']:.4g} (undetermined: {und}). "
            "The dry curve is the fit itself; wet curves use the predicted α unless stated. Band: the adhesion "
            "fit's 95 % interval plus the solver's error estimate.</p>" + _thermal_html(d))
    return ReportSection(title="Friction prediction", html=html, order=0,
                         figures=[("Measured (points, ± scatter) and predicted (lines, band) friction per condition; "
                                   "right: the hysteresis share", plot(result)["friction_prediction"])],
                         tables=[("Relative error of the prediction per condition", _errors_in_words(result)),
                                 ("Predicted and measured friction per speed", result.tables["points"])])


ANALYSIS = Analysis(
    name="friction_prediction",
    headline=({"path": "conditions[].rms_relative_error", "label": "RMS error against the measurement", "unit": "%",
               "scale": 100.0, "over": "name", "over_unit": ""},),
    function=friction_prediction,
    version="7",
    description="predicted dry and wet friction (hysteresis + alpha adhesion) per condition against the "
                "measured friction curves, with shares and errors",
    inputs=(),
    uses=("hysteresis", "mastering"),
    collects=("adhesion", "wet_adhesion"),
    collects_with="hysteresis",  # only the adhesion and wet steps built on its own hysteresis step
    parameters=(
        Parameter("alpha_source", "predicted", "", "alpha of the wet conditions: predicted (wetting model) or "
                  "measured (Eq. 114 of the same run)", type="str", choices=("predicted", "measured")),
        Parameter("thermal", "flash", "", "frictional heating: flash (flash temperature + the block's background "
                  "rise fed back through the master curve's shift, where thermal data exist) or none (isothermal)",
                  type="str", choices=("none", "flash")),
        Parameter("rubber_conductivity", None, "W/(m K)", "rubber's thermal conductivity (default thesis Table 17)"),
        Parameter("rubber_diffusivity", None, "m^2/s", "rubber's thermal diffusivity (default Table 17: K/(rho c))"),
        Parameter("substrate_conductivity", None, "W/(m K)", "substrate's thermal conductivity (default: Table 17 "
                  "for the aluminium multi-indenter, else needed for thermal=flash)"),
        Parameter("substrate_diffusivity", None, "m^2/s", "substrate's thermal diffusivity"),
        Parameter("contact_conductance", None, "W/(m^2 K)", "rubber-substrate interface conductance (default Table "
                  "17: 150)"),
        Parameter("block_length", 15.2e-3, "m", "length of the rubber block in the sliding direction"),
        Parameter("sliding_distance", 0.02, "m", "distance slid at each speed (the run's strokes), the time the "
                  "block's background rise builds up over"),
        Parameter("thermal_tolerance", 1e-3, "K", "the friction-temperature iteration stops when both temperatures "
                  "change by less"),
    ),
    plot=plot,
    report=report,
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
