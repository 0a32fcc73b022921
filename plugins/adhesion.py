"""adhesion: the adhesion friction mu_adh(v) = tau_s(v) A_c(v) / (sigma0 A0) of the hybrid model
(thesis section 4.5.1, Eqs. 40, 105, 110; physics.md section 5; numerics in
``labfric.models.adhesion``).

Inputs: the hysteresis solution (a ``hysteresis`` result, or a CSV table with ``speed_m_s``,
``mu_hys``, ``contact_area_fraction``) and the measured dry friction (a ``friction_curve`` result,
its per-speed ``summary``, or a CSV with ``speed_m_s``, ``mu`` [, ``mu_std``]).

1. Speeds: when the friction was measured at another temperature than the hysteresis was computed
   for, the measured speeds are reduced to the hysteresis' temperature with the material's WLF
   shift (``mastering`` result): v_eq = v a_T(T_measured) / a_T(T_hysteresis). Without a shift law
   mismatched temperatures (more than ``temperature_tolerance``) are an error.
2. mu_hys and A_c/A0 at the measured speeds: linear interpolation in log v between the computed
   speeds; speeds outside them (beyond 2 %) are refused, naming both ranges.
3. Pressure sigma0: the ``pressure`` parameter (scene ``conditions.pressure_Pa``; a
   ``[conditions.<name>]`` table of the run's condition may give its own ``pressure_Pa``); with
   ``nominal_area`` (m^2) the measurement's own, normal force / area. It must match the hysteresis
   result's pressure within ``pressure_tolerance``: A_c and mu_hys depend on it.
4. E_inf/E_0 (``modulus_step``): the parameter, else 1 / g_inf of the ``prony`` result, else the
   span max/min of the ``mastering`` master curve's storage modulus (a lower bound of the step
   unless the curve reaches both the rubbery and the glassy plateau).
5. tau_s0, v_c, n: each given is held, each absent fitted to y = mu_dry - mu_hys, weighted by the
   measured scatter of each speed (``mu_std``; relative weights without it), with 95 % intervals
   (None bounds where the data do not determine a parameter; see the models module).

Output (CLI contract "Prediction"): ``tau_s0_Pa``, ``v_c_m_s``, ``n``, ``modulus_step``, ``ci95``,
``fitted``, ``undetermined``, ``curve`` [{``speed_m_s``, ``tau_s_Pa``, ``contact_area_fraction``,
``mu_adh``, ``mu_hys``, ``mu_predicted``, ``mu_measured``, ``mu_measured_std``}], plus ``grid``
(the same model on 41 log-spaced speeds over the hysteresis' range and its own speeds, with ``mu_adh_std`` from the
fit's covariance, for the wet and prediction steps), ``pressure_Pa``, ``condition``,
``speed_reduction`` and ``covariance`` (of ln tau_s0, ln v_c, n).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from labfric import hookimpl
from labfric.analysis import Analysis, Inputs, Parameter, ReportSection, Result
from labfric.errors import InputError
from labfric.models.friction_data import condition_table, measured_friction
from labfric.models.adhesion import PARAMETERS, AdhesionFit, fit_adhesion, interpolate_log_speed, shear_strength

GRID_POINTS = 41


def hysteresis_curve(inputs: Inputs) -> dict:
    """{speeds, mu_hys, area, pressure, temperature_C, error (per speed), step, per_scale} from the
    ``hysteresis`` result or a CSV table."""
    r = inputs.results.get("hysteresis")
    if r is not None:
        d = r.data
        missing = [k for k in ("speeds_m_s", "mu_hys", "contact_area_fraction") if d.get(k) is None]
        if missing:
            raise InputError(f"hysteresis result has no {', '.join(missing)}")
        v = np.asarray(d["speeds_m_s"], float)
        keep = v > 0
        err = d.get("error_estimate_per_speed") or [d.get("error_estimate") or 0.0] * len(v)
        per_scale = [{"scale": s.get("scale"), "mu_hys": list(np.asarray(s["mu_hys"], float)[keep])}
                     for s in (d.get("mu_hys_per_scale") or [])]
        return {"speeds": v[keep], "mu_hys": np.asarray(d["mu_hys"], float)[keep],
                "area": np.asarray(d["contact_area_fraction"], float)[keep],
                "error": np.asarray(err, float)[keep], "pressure": d.get("pressure_Pa"),
                "temperature_C": (d.get("temperature") or {}).get("temperature_C"),
                "step": r.info.get("step"), "per_scale": per_scale, "source": "hysteresis result"}
    for name, t in inputs.tables.items():
        if {"speed_m_s", "mu_hys", "contact_area_fraction"} <= set(t.columns):
            return {"speeds": t["speed_m_s"].to_numpy(float), "mu_hys": t["mu_hys"].to_numpy(float),
                    "area": t["contact_area_fraction"].to_numpy(float), "error": np.zeros(len(t)),
                    "pressure": None, "temperature_C": None, "step": None, "per_scale": [],
                    "source": f"table {name}"}
    raise InputError("adhesion needs the hysteresis solution: a hysteresis result or a CSV table with "
                     "speed_m_s, mu_hys, contact_area_fraction")


def reduce_speeds(v, T_measured, T_model, inputs: Inputs, tolerance: float, what: str):
    """Speeds measured at T_measured as the equivalent speeds at T_model (WLF of ``mastering``)."""
    if T_measured is None or T_model is None or abs(T_measured - T_model) <= tolerance:
        return np.asarray(v, float), {"log10_factor": 0.0, "source": "same temperature" if T_measured is not None
                                      and T_model is not None else "temperatures not known: none"}
    m = inputs.results.get("mastering")
    if m is None or not m.data.get("wlf"):
        raise InputError(f"{what}: the friction was measured at {T_measured:.1f} degC but the hysteresis computed "
                         f"at {T_model:.1f} degC; give a mastering result (WLF) to reduce the speeds, or compute "
                         "the hysteresis at the measurement's temperature")
    from labfric.models.viscoelastic import wlf_log10_aT

    C1, C2 = float(m.data["wlf"]["C1"]), float(m.data["wlf"]["C2"])
    Tr = float(m.data["reference_temperature_C"])
    for T in (T_measured, T_model):
        if C2 + T - Tr <= 0:
            raise InputError(f"{what}: {T} degC is below the WLF singularity of the mastering result")
    factor = float(wlf_log10_aT(T_measured, C1, C2, Tr) - wlf_log10_aT(T_model, C1, C2, Tr))
    return np.asarray(v, float) * 10.0 ** factor, {"log10_factor": factor,
                                                   "source": f"WLF of the mastering result ({T_measured:.1f} -> "
                                                             f"{T_model:.1f} degC)"}


def modulus_step_of(inputs: Inputs, params: dict) -> tuple[float, str]:
    if params.get("modulus_step") is not None:
        return float(params["modulus_step"]), "parameter modulus_step"
    p = inputs.results.get("prony")
    if p is not None and p.data.get("g_inf"):
        g_inf = float(p.data["g_inf"])
        if g_inf > 0:
            return 1.0 / g_inf, "prony result (1 / g_inf)"
    m = inputs.results.get("mastering")
    curve = (m.data.get("master_curve_smooth") or m.data.get("master_curve")) if m is not None else None
    if curve:
        storage = np.array([row["storage_modulus_Pa"] for row in curve if row.get("storage_modulus_Pa")], float)
        storage = storage[storage > 0]
        if len(storage) >= 2:
            # the measured span of G': the true step only if the curve reaches both plateaus
            return float(storage.max() / storage.min()), ("mastering result (max / min storage modulus of the "
                                                          "master curve: a lower bound unless both plateaus are measured)")
    raise InputError("adhesion needs E_inf/E_0: give modulus_step, a prony result with g_inf > 0 or a mastering result")


def fit_from_data(d: dict) -> AdhesionFit:
    """The AdhesionFit stored in an adhesion result's data."""
    return AdhesionFit(tau_s0_Pa=d["tau_s0_Pa"], v_c_m_s=d["v_c_m_s"], n=d["n"], modulus_step=d["modulus_step"],
                       fitted=list(d.get("fitted") or []), ci95=d.get("ci95") or {}, undetermined=list(d.get("undetermined") or []),
                       covariance=d.get("covariance"))


def adhesion(inputs: Inputs, params: dict) -> Result:
    warnings: list[str] = []
    hys = hysteresis_curve(inputs)
    meas = measured_friction(inputs)
    condition = meas.get("condition")
    ctable = condition_table(inputs.scene, condition)
    pressure = ctable.get("pressure_Pa", params.get("pressure"))
    pressure_source = f"[conditions.{condition}]" if "pressure_Pa" in ctable else "parameter pressure"
    if params.get("nominal_area") is not None and meas.get("normal_force_N"):
        pressure = float(meas["normal_force_N"]) / float(params["nominal_area"])
        pressure_source = "measured normal force / nominal_area"
    if pressure is None or not float(pressure) > 0:
        raise InputError("adhesion: the nominal pressure is unknown (parameter pressure, Pa)")
    pressure = float(pressure)
    if hys["pressure"] is not None and abs(hys["pressure"] - pressure) > params["pressure_tolerance"] * pressure:
        raise InputError(f"adhesion: the hysteresis result was computed at {hys['pressure']:.4g} Pa but the "
                         f"measurement is at {pressure:.4g} Pa ({pressure_source}); A_c and mu_hys depend on the "
                         "pressure: compute the hysteresis at the measurement's pressure")
    r, r_source = modulus_step_of(inputs, params)
    fixed = {"tau_s0_Pa": params.get("tau_s0"), "v_c_m_s": params.get("v_c"), "n": params.get("n")}
    T_meas = ctable.get("temperature_C", meas.get("temperature_C"))

    curve = []
    fit = None
    if meas:
        v_eq, reduction = reduce_speeds(meas["speeds"], T_meas, hys["temperature_C"], inputs,
                                        params["temperature_tolerance"], "adhesion")
        mu_hys = interpolate_log_speed(v_eq, hys["speeds"], hys["mu_hys"], "adhesion")
        area = interpolate_log_speed(v_eq, hys["speeds"], hys["area"], "adhesion")
        y = meas["mu"] - mu_hys
        if np.any(y <= 0):
            warnings.append(f"the measured dry friction is at or below mu_hys at {int(np.sum(y <= 0))} speed(s): "
                            "no adhesion there (a lubricated run given as dry?)")
        std = meas["mu_std"]
        sigma = std if np.all(std > 0) else None
        if all(fixed[k] is not None for k in PARAMETERS):
            fit = AdhesionFit(tau_s0_Pa=fixed["tau_s0_Pa"], v_c_m_s=fixed["v_c_m_s"], n=fixed["n"], modulus_step=r,
                              fitted=[], ci95={k: [None, None] for k in PARAMETERS})
        else:
            fit = fit_adhesion(v_eq, y, area, pressure, r, sigma=sigma, fixed=fixed)
        mu_adh = fit.mu_adh(v_eq, area, pressure)
        tau = shear_strength(v_eq, fit.tau_s0_Pa, fit.v_c_m_s, fit.n, r)
        for i in range(len(v_eq)):
            curve.append({"speed_m_s": float(meas["speeds"][i]), "speed_reduced_m_s": float(v_eq[i]),
                          "tau_s_Pa": float(tau[i]), "contact_area_fraction": float(area[i]),
                          "mu_adh": float(mu_adh[i]), "mu_hys": float(mu_hys[i]),
                          "mu_predicted": float(mu_hys[i] + mu_adh[i]), "mu_measured": float(meas["mu"][i]),
                          "mu_measured_std": float(meas["mu_std"][i])})
    else:
        missing = [k for k in PARAMETERS if fixed[k] is None]
        if missing:
            raise InputError("adhesion: no dry friction measurement (a friction_curve result or a CSV with "
                             f"speed_m_s, mu) to fit {', '.join(missing)}; give them as parameters "
                             "(tau_s0, v_c, n) or add the dry run")
        fit = AdhesionFit(tau_s0_Pa=fixed["tau_s0_Pa"], v_c_m_s=fixed["v_c_m_s"], n=fixed["n"], modulus_step=r,
                          fitted=[], ci95={k: [None, None] for k in PARAMETERS})
        reduction = {"log10_factor": 0.0, "source": "no measurement"}
    warnings += [n for n in fit.notes if "not determined" in n or "do not determine" in n]

    # the solver's own speeds are nodes, so interpolating the grid is interpolating the solver
    vg = np.union1d(np.logspace(math.log10(hys["speeds"].min()), math.log10(hys["speeds"].max()), GRID_POINTS),
                    hys["speeds"])
    ag = interpolate_log_speed(vg, hys["speeds"], hys["area"])
    mg = interpolate_log_speed(vg, hys["speeds"], hys["mu_hys"])
    eg = interpolate_log_speed(vg, hys["speeds"], hys["error"])
    adh_g = fit.mu_adh(vg, ag, pressure)
    sd_g = fit.mu_adh_std(vg, ag, pressure)
    grid = [{"speed_m_s": float(vg[i]), "contact_area_fraction": float(ag[i]), "mu_hys": float(mg[i]),
             "mu_hys_error": float(eg[i] * abs(mg[i])), "mu_adh": float(adh_g[i]),
             "mu_adh_std": None if not np.isfinite(sd_g[i]) else float(sd_g[i])} for i in range(len(vg))]
    data = {
        "tau_s0_Pa": float(fit.tau_s0_Pa), "v_c_m_s": float(fit.v_c_m_s), "n": float(fit.n),
        "modulus_step": float(r), "modulus_step_source": r_source,
        "ci95": {k: [None if b is None else float(b) for b in fit.ci95.get(k, [None, None])] for k in PARAMETERS},
        "fitted": fit.fitted, "undetermined": fit.undetermined, "covariance": fit.covariance,
        "residual_std": fit.residual_std, "dof": fit.dof, "fit_notes": fit.notes,
        "curve": curve, "grid": grid, "pressure_Pa": pressure, "pressure_source": pressure_source,
        "condition": condition or ("dry" if meas else None), "speed_reduction": reduction,
        "hysteresis_source": hys["source"], "hysteresis_step": hys["step"],
        "measurement_source": meas.get("source"), "temperature_C": T_meas,
    }
    tables = {}
    if curve:
        tables["curve"] = pd.DataFrame(curve).rename(columns={
            "speed_m_s": "speed (m/s)", "speed_reduced_m_s": "reduced speed (m/s)", "tau_s_Pa": "tau_s (Pa)",
            "contact_area_fraction": "A_c/A0 (-)", "mu_adh": "mu_adh (-)", "mu_hys": "mu_hys (-)",
            "mu_predicted": "mu_hys + mu_adh (-)", "mu_measured": "mu measured (-)",
            "mu_measured_std": "mu measured std (-)"})
    tables["parameters"] = pd.DataFrame([
        {"parameter": name, "value": data[key], "unit": unit, "ci95 low": data["ci95"][key][0],
         "ci95 high": data["ci95"][key][1], "fitted": key in fit.fitted, "determined": key not in fit.undetermined}
        for name, key, unit in (("tau_s0", "tau_s0_Pa", "Pa"), ("v_c", "v_c_m_s", "m/s"), ("n", "n", "-"))])
    return Result(data=data, tables=tables, warnings=warnings)


def plot(result: Result) -> dict:
    from labfric.figures import new_figure

    d = result.data
    g = pd.DataFrame(d["grid"])
    fig, ax = new_figure(6.0, 4.0)
    ax.plot(g["speed_m_s"], g["mu_hys"], "--", color="C2", label="μ_hys (solver)")
    ax.plot(g["speed_m_s"], g["mu_adh"], "-.", color="C1", label="μ_adh (Eq. 110)")
    ax.plot(g["speed_m_s"], g["mu_hys"] + g["mu_adh"], "-", color="C0", label="μ_hys + μ_adh")
    if d["curve"]:
        c = pd.DataFrame(d["curve"])
        ax.errorbar(c["speed_m_s"], c["mu_measured"], yerr=c["mu_measured_std"], fmt="o", color="k", ms=4,
                    capsize=3, label="measured (dry)")
    ax.set_xscale("log")
    ax.set_xlabel("sliding speed (m/s)")
    ax.set_ylabel("friction coefficient μ")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=8)
    return {"adhesion": fig}


def _interval_text(d: dict, key: str, unit: str) -> str:
    lo, hi = d["ci95"][key]
    if key not in d["fitted"]:
        return "given"
    if lo is None:
        return "not determined by the data"
    return f"95 % interval {lo:.4g} .. {hi:.4g} {unit}"


def report(result: Result) -> ReportSection:
    d = result.data
    html = (f"<p>Adhesion friction μ_adh = τ_s(v) A_c/(σ0 A0) (Eqs. 40, 110) at σ0 = {d['pressure_Pa']:.4g} Pa, "
            f"E_∞/E_0 = {d['modulus_step']:.4g} ({d['modulus_step_source']}); A_c/A0 and μ_hys from "
            f"{d['hysteresis_source']}. τ_s0 = {d['tau_s0_Pa']:.4g} Pa ({_interval_text(d, 'tau_s0_Pa', 'Pa')}), "
            f"v_c = {d['v_c_m_s']:.4g} m/s ({_interval_text(d, 'v_c_m_s', 'm/s')}), n = {d['n']:.4g} "
            f"({_interval_text(d, 'n', '')}). Speed reduction: {d['speed_reduction']['source']}.</p>")
    tables = [(f"Adhesion parameters", result.tables.get("parameters"))]
    if "curve" in result.tables:
        tables.append(("Per measured speed", result.tables["curve"]))
    return ReportSection(title="Adhesion friction", html=html, tables=[t for t in tables if t[1] is not None],
                         figures=[("Dry friction: solver hysteresis plus fitted adhesion against the measurement",
                                   plot(result)["adhesion"])], order=20)


ANALYSIS = Analysis(
    name="adhesion",
    headline=({"path": "tau_s0_Pa", "label": "τ_s0", "unit": "kPa", "scale": 1e-3, "error": "ci95.tau_s0_Pa"},
              {"path": "v_c_m_s", "label": "v_c", "unit": "mm/s", "scale": 1e3, "error": "ci95.v_c_m_s"},
              {"path": "n", "label": "n", "unit": "", "error": "ci95.n"}),
    function=adhesion,
    version="1",
    description="adhesion friction tau_s(v) A_c/(sigma0 A0) (Eqs. 40, 110): tau_s0, v_c, n fitted to the dry "
                "friction minus the solver's hysteresis, with 95 % intervals",
    inputs=(),
    uses=("hysteresis", "friction_curve", "prony", "mastering"),
    parameters=(
        Parameter("tau_s0", None, "Pa", "shear strength at low speed (absent: fitted)"),
        Parameter("v_c", None, "m/s", "critical speed of Eq. 40 (absent: fitted)"),
        Parameter("n", None, "", "exponent of Eq. 40 (absent: fitted)"),
        Parameter("modulus_step", None, "", "E_inf/E_0, glassy over rubbery modulus (absent: 1/g_inf of prony)"),
        Parameter("pressure", 0.26e6, "Pa", "nominal pressure sigma0", scene="conditions.pressure_Pa"),
        Parameter("nominal_area", None, "m^2", "nominal contact area A0: the pressure is then the measured "
                  "normal force / A0"),
        Parameter("pressure_tolerance", 0.02, "", "relative difference of the hysteresis' and the "
                  "measurement's pressure that is still the same pressure"),
        Parameter("temperature_tolerance", 0.5, "K", "temperature difference below which no speed reduction "
                  "is needed"),
    ),
    plot=plot,
    report=report,
    scene_keys=("conditions",),
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
