"""wet_adhesion: the dry-patch fraction alpha(v) of a lubricated run, measured (thesis Eq. 114) and
predicted from the wetting analyses (``labfric.models.wet_grip``, whose docstring derives the model
and states its assumptions).

Inputs: the dry ``adhesion`` result (its ``grid``: mu_adh,dry and mu_hys against speed; or a CSV
``curve`` with ``speed_m_s``, ``mu_adh``, ``mu_hys``), the wet friction (``friction_curve`` result
or CSV ``speed_m_s``, ``mu``), and for the prediction a ``spreading`` result (S of rubber, substrate
and this lubricant) and a ``dewetting`` result (v_d against speed).

- Measured: alpha = (mu_wet - mu_hys) / mu_adh,dry at each speed of the wet run; points outside
  [0, 1] are flagged (``out_of_range``) and warned about, never clipped.
- Predicted: alpha = alpha_max (1 - exp(-t_c/t_d)) for S < 0, 0 for S >= 0, at the wet run's
  speeds and on the adhesion grid (``alpha_grid``, for the prediction curves).
- Lubricants that the thesis treats as pure hysteresis (soapy water, soap: parameter
  ``hysteresis_only``, default every liquid whose name contains "soap") predict alpha = 0; the
  measured alpha is still reported, so the assumption is visible.

The lubricant: the parameter ``liquid``, else the ``liquid`` of the run's ``[conditions.<name>]``
table, else the run's condition name; matched to the spreading / dewetting liquids exactly, else by
prefix ("water+soap" finds "water+soap5%").

Output (CLI contract): ``alpha`` [{``speed_m_s``, ``alpha_measured``, ``alpha_predicted``,
``out_of_range``, ``mu_measured``, ``mu_measured_std``, ``mu_hys``, ``mu_adh_dry``}], ``model``
{``name``, ``source``, ``alpha_max``, ...}, ``alpha_grid`` [{``speed_m_s``, ``alpha_predicted``}],
``condition``, ``liquid``, ``spreading_coefficient_mN_m``, ``hysteresis_only``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from labfric import hookimpl
from labfric.analysis import Analysis, Inputs, Parameter, ReportSection, Result
from labfric.errors import InputError
from labfric.models.adhesion import interpolate_log_speed
from labfric.models.wet_grip import MODEL_NAME, MODEL_SOURCE, measured_alpha, predicted_alpha

from labfric.models.friction_data import condition_table, measured_friction


def _dry_grid(inputs: Inputs) -> tuple[pd.DataFrame, dict]:
    r = inputs.results.get("adhesion")
    if r is not None:
        g = pd.DataFrame(r.data.get("grid") or [])
        if g.empty:
            raise InputError("wet_adhesion: the adhesion result has no grid")
        return g, r.data
    for name, t in inputs.tables.items():
        if {"speed_m_s", "mu_adh", "mu_hys"} <= set(t.columns):
            return t.copy(), {}
    raise InputError("wet_adhesion needs the dry adhesion: an adhesion result or a CSV with speed_m_s, mu_adh, mu_hys")


def match_liquid(name: str, known) -> str | None:
    known = list(known)
    if name in known:
        return name
    low = name.lower()
    exact = [k for k in known if k.lower() == low]
    if exact:
        return exact[0]
    prefix = [k for k in known if k.lower().startswith(low)]
    return prefix[0] if len(prefix) == 1 else None


def _spreading(inputs: Inputs, liquid: str, params: dict):
    if params.get("spreading_coefficient") is not None:
        return float(params["spreading_coefficient"]), "parameter spreading_coefficient"
    r = inputs.results.get("spreading")
    if r is None:
        return None, "no spreading result"
    table = r.data.get("spreading_coefficient_mN_m") or {}
    key = match_liquid(liquid, table)
    if key is None:
        return None, f"spreading result has no liquid {liquid!r} (it has {', '.join(table) or 'none'})"
    return float(table[key]), f"spreading result ({key})"


def _dewetting_speed(inputs: Inputs, liquid: str):
    """(speeds, v_d) of the dewetting result for this liquid, or (None, reason)."""
    r = inputs.results.get("dewetting")
    if r is None:
        return None, "no dewetting result"
    table = r.data.get("dewetting_speed_m_s") or {}
    key = match_liquid(liquid, table)
    if key is None:
        return None, f"dewetting result has no liquid {liquid!r}"
    v = np.asarray(r.data["speeds_m_s"], float)
    vd = np.asarray([np.nan if x is None else x for x in table[key]], float)
    keep = (v > 0) & np.isfinite(vd)
    return (v[keep], vd[keep]), f"dewetting result ({key})"


def _vd_at(v, known):
    vk, vdk = known
    # v_d spans decades: interpolate log v_d in log v (v_d = 0 only for S >= 0, handled before)
    pos = vdk > 0
    if not pos.any():
        return np.zeros(np.shape(v))
    return 10.0 ** interpolate_log_speed(v, vk[pos], np.log10(vdk[pos]), "wet_adhesion (dewetting speeds)")


def wet_adhesion(inputs: Inputs, params: dict) -> Result:
    warnings: list[str] = []
    grid, dry = _dry_grid(inputs)
    meas = measured_friction(inputs, exclude_columns=("mu_adh", "mu_hys"))
    condition = meas.get("condition") or params.get("condition")
    ctable = condition_table(inputs.scene, condition)
    liquid = params.get("liquid") or ctable.get("liquid") or condition
    if not liquid:
        raise InputError("wet_adhesion: which lubricant? give the parameter liquid, or label the wet run's input "
                         "with condition = \"water\" in the scene")
    if dry.get("condition") and condition and dry["condition"] == condition:
        raise InputError(f"wet_adhesion: the wet run has the same condition ({condition}) as the dry adhesion fit")
    hysteresis_only = params.get("hysteresis_only")
    if hysteresis_only is None:
        hysteresis_only = "soap" in str(liquid).lower()
    S, s_source = _spreading(inputs, str(liquid), params)
    vd_known, vd_source = _dewetting_speed(inputs, str(liquid))
    alpha_max = float(params["alpha_max"])
    vg = grid["speed_m_s"].to_numpy(float)

    def predict(v):
        if hysteresis_only:
            return np.zeros(np.shape(v))
        if S is None:
            return None
        if S >= 0:
            return np.zeros(np.shape(v))
        if vd_known is None:
            return None
        return predicted_alpha(v, S, _vd_at(v, vd_known), alpha_max, params.get("contact_length"),
                               params.get("dewetting_length"))

    rows = []
    if meas:
        v = meas["speeds"]
        mu_hys = interpolate_log_speed(v, vg, grid["mu_hys"].to_numpy(float), "wet_adhesion")
        mu_adh = interpolate_log_speed(v, vg, grid["mu_adh"].to_numpy(float), "wet_adhesion")
        alpha, flagged = measured_alpha(meas["mu"], mu_hys, mu_adh)
        pred = predict(v)
        for i in range(len(v)):
            rows.append({"speed_m_s": float(v[i]), "alpha_measured": float(alpha[i]),
                         "alpha_predicted": None if pred is None else float(pred[i]),
                         "out_of_range": bool(flagged[i]), "mu_measured": float(meas["mu"][i]),
                         "mu_measured_std": float(meas["mu_std"][i]), "mu_hys": float(mu_hys[i]),
                         "mu_adh_dry": float(mu_adh[i])})
        if flagged.any():
            bad = ", ".join(f"{v[i]:.3g} m/s: {alpha[i]:.3f}" for i in np.flatnonzero(flagged))
            warnings.append(f"alpha outside [0, 1] at {bad} (kept, not clipped): the wet friction is below the "
                            "hysteresis or above the dry friction there")
    pred_grid = predict(vg)
    if pred_grid is None:
        reason = s_source if S is None else vd_source
        if not meas:
            raise InputError(f"wet_adhesion: neither a wet measurement nor the wetting analyses to predict alpha ({reason})")
        warnings.append(f"no predicted alpha: {reason}")
    model = {"name": "hysteresis only (alpha = 0)" if hysteresis_only else MODEL_NAME,
             "source": ("thesis section 4.7: soapy water as pure hysteresis" if hysteresis_only else MODEL_SOURCE),
             "alpha_max": alpha_max, "contact_length_m": params.get("contact_length"),
             "dewetting_length_m": params.get("dewetting_length"), "spreading_source": s_source,
             "dewetting_source": vd_source}
    data = {"alpha": rows, "model": model, "condition": condition, "liquid": liquid,
            "spreading_coefficient_mN_m": S, "hysteresis_only": bool(hysteresis_only),
            "alpha_grid": [] if pred_grid is None else [{"speed_m_s": float(a), "alpha_predicted": float(b)}
                                                        for a, b in zip(vg, pred_grid)],
            "adhesion_condition": dry.get("condition"), "measurement_source": meas.get("source")}
    tables = {}
    if rows:
        tables["alpha"] = pd.DataFrame(rows).rename(columns={
            "speed_m_s": "speed (m/s)", "alpha_measured": "alpha measured (-)", "alpha_predicted": "alpha predicted (-)",
            "out_of_range": "outside [0, 1]", "mu_measured": "mu wet measured (-)", "mu_measured_std": "mu wet std (-)",
            "mu_hys": "mu_hys (-)", "mu_adh_dry": "mu_adh dry (-)"})
    return Result(data=data, tables=tables, warnings=warnings)


def plot(result: Result) -> dict:
    from labfric.figures import new_figure

    d = result.data
    fig, ax = new_figure(5.8, 3.8)
    if d["alpha_grid"]:
        g = pd.DataFrame(d["alpha_grid"])
        ax.plot(g["speed_m_s"], g["alpha_predicted"], "-", color="C0", label=f"predicted ({d['model']['name'][:30]})")
    if d["alpha"]:
        a = pd.DataFrame(d["alpha"])
        ok = ~a["out_of_range"]
        ax.plot(a["speed_m_s"][ok], a["alpha_measured"][ok], "o", color="k", label="measured (Eq. 114)")
        if (~ok).any():
            ax.plot(a["speed_m_s"][~ok], a["alpha_measured"][~ok], "x", color="C3", label="measured, outside [0, 1]")
    ax.axhspan(0, 1, color="0.95", zorder=-1)
    ax.set_xscale("log")
    ax.set_xlabel("sliding speed (m/s)")
    ax.set_ylabel("dry-patch fraction α")
    ax.set_title(f"{d['liquid']}", fontsize=9)
    ax.legend(fontsize=8)
    return {"wet_adhesion": fig}


def report(result: Result) -> ReportSection:
    d = result.data
    S = d["spreading_coefficient_mN_m"]
    html = (f"<p>Dry-patch fraction α of the {d['liquid']} run: measured α = (μ_wet − μ_hys)/μ_adh,dry (Eq. 114) "
            f"and predicted by {d['model']['name']} (α_max = {d['model']['alpha_max']:.3g}; "
            f"S = {'unknown' if S is None else f'{S:.4g} mN/m'}, {d['model']['spreading_source']}; "
            f"{d['model']['dewetting_source']}).</p>")
    return ReportSection(title=f"Wet adhesion ({d['liquid']})", html=html,
                         figures=[("Measured and predicted dry-patch fraction", plot(result)["wet_adhesion"])],
                         tables=[("Measured and predicted α per speed", t) for t in [result.tables.get("alpha")]
                                 if t is not None], order=21)


ANALYSIS = Analysis(
    name="wet_adhesion",
    headline=({"path": "alpha[].alpha_measured", "label": "α measured", "unit": "", "over": "speed_m_s"},
              {"path": "alpha[].alpha_predicted", "label": "α predicted", "unit": "", "over": "speed_m_s"}),
    function=wet_adhesion,
    version="1",
    description="dry-patch fraction alpha of a lubricated run: measured (Eq. 114) and predicted from the "
                "spreading coefficient, the dewetting speed and the contact time",
    inputs=(),
    uses=("adhesion", "friction_curve", "spreading", "dewetting"),
    parameters=(
        Parameter("liquid", None, "", "the lubricant (default: the run's condition)", type="str"),
        Parameter("condition", None, "", "condition name when the wet run is not given (prediction only)", type="str"),
        Parameter("alpha_max", 1.0, "", "largest dry-patch fraction (dewetting complete within the contact)"),
        Parameter("contact_length", None, "m", "L_c: contact time t_c = L_c / v (with dewetting_length)"),
        Parameter("dewetting_length", None, "m", "l_d: dewetting time t_d = l_d / v_d (with contact_length)"),
        Parameter("spreading_coefficient", None, "mN/m", "S (default: the spreading result)"),
        Parameter("hysteresis_only", None, "", "treat the lubricant as pure hysteresis, alpha = 0 "
                  "(default: liquids named *soap*)", type="bool"),
    ),
    plot=plot,
    report=report,
    scene_keys=("conditions",),
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
