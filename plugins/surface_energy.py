"""Surface free energy of a solid from contact angles: the OWRK method (Owens, Wendt, Rabel,
Kaelble; thesis Eq. 111, physics.md section 6).

For every test liquid the mean angle over its drops gives one point of the OWRK plot,
    x = sqrt(gamma_L^p / gamma_L^d),   y = (1 + cos theta) gamma_L / (2 sqrt(gamma_L^d)),
and the solid's components follow from the straight line y = m x + c: polar part m^2, dispersive
part c^2. The line is fitted by weighted least squares, each liquid weighted by the standard error
of its mean angle (the scatter of repeated drops, turned into y through dy/dtheta); the parameter
covariance is scaled up by the reduced chi-square when the liquids scatter about the line more than
their drops scatter (the larger uncertainty is kept). The components' standard errors are the exact
variances of squares of normal variables, so a polar part near 0 still gets an honest error.
A negative slope (or intercept) has no meaning (square roots of energies): the fit is repeated
with that parameter pinned at 0, with a warning.

Which rows are drops: a per-frame log (a ``time_s`` column) is one drop, averaged over its frames;
a table with a ``drop`` column has one drop per (liquid, drop); otherwise every row is one drop.

The liquids' surface tension components come, in this order, from the ``liquids`` CSV parameter
(the user's explicit choice), from the angle table's own ``gamma_*_mN_m`` columns (two of the
three at least; a lone total, as an instrument header gives it, only checks the database value),
or from ``labfric.models.liquids`` (``liquid_data`` chooses the built-in set: literature values with
their sources by default).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from labfric import hookimpl
from labfric.analysis import Analysis, Inputs, Parameter, ReportSection, Result
from labfric.errors import InputError
from labfric.headline import Headline
from labfric.models import liquids as liquid_db
from labfric.models.surface_physics import fit_line, owrk_coordinates, owrk_dy_dtheta

#: angles are read to 0.1 deg; drops that agree exactly still have this much uncertainty
ANGLE_RESOLUTION_DEG = 0.1
#: x-range below which the liquids cannot tell polar from dispersive (sqrt(mN/m) units)
MIN_X_SPAN = 0.5
#: at or above this angle the drop does not wet: the value is a bound, not a point of the line
NON_WETTING_DEG = 179.5

_COMPONENT_COLUMNS = ("gamma_total_mN_m", "gamma_dispersive_mN_m", "gamma_polar_mN_m")


def _drop_column(m) -> pd.Series | None:
    for frame in (m.data, m.extra):
        if frame is None:
            continue
        for col in frame.columns:
            if str(col).strip().lower() in ("drop", "drop_no", "drop no.", "drop number", "tropfen"):
                return frame[col].reset_index(drop=True)
    return None


def collect_drops(measurements) -> pd.DataFrame:
    """One row per drop: liquid (canonical name), label (as written), theta_deg, the component
    columns the table carried (NaN where absent) and the measurement it came from."""
    rows = []
    for index, m in enumerate(measurements):
        d = m.data.reset_index(drop=True)
        if "liquid" not in d or "theta_deg" not in d:
            raise InputError(f"{m.label}: contact angle data need columns liquid and theta_deg")
        theta = pd.to_numeric(d["theta_deg"], errors="coerce").to_numpy(float)
        outside = np.isfinite(theta) & ((theta < 0.0) | (theta > 180.0)) | np.isinf(theta)
        if outside.any():
            k = int(np.flatnonzero(outside)[0])
            raise InputError(f"{m.label}: contact angle {theta[k]:g} deg of {d['liquid'].iloc[k]} (row {k + 1}) "
                             f"is outside 0..180 deg ({int(outside.sum())} such value(s))",
                             m.provenance.path if m.provenance else None)
        comps = {c: (pd.to_numeric(d[c], errors="coerce").to_numpy(float) if c in d else np.full(len(d), np.nan))
                 for c in _COMPONENT_COLUMNS}
        labels = d["liquid"].astype(str).to_numpy()
        if "time_s" in d:
            keys = labels
        else:
            drops = _drop_column(m)
            keys = (labels + "\0" + drops.astype(str).to_numpy()) if drops is not None and len(drops) == len(d) \
                else np.arange(len(d)).astype(str)
        _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
        for group in np.argsort(first, kind="stable"):
            members = np.flatnonzero(inverse == group)
            t = theta[members]
            t = t[np.isfinite(t)]
            if t.size == 0:
                continue
            label = labels[members[0]]
            row = {"liquid": liquid_db.canonical_name(label), "label": label, "theta_deg": float(t.mean())}
            for c in _COMPONENT_COLUMNS:
                values = comps[c][members]
                values = values[np.isfinite(values)]
                row[c] = float(values[0]) if values.size else np.nan
            row.update({"measurement": m.label, "measurement_index": index})
            rows.append(row)
    return pd.DataFrame(rows)


def liquid_components(drops: pd.DataFrame, table: dict, source: str, warnings: list) -> dict:
    """Canonical liquid name -> Liquid with the components to use: the user's liquids table (an
    explicit parameter) first, then the angle table's own columns, then the built-in database."""
    out = {}
    for name, group in drops.groupby("liquid", sort=False):
        given = group[list(_COMPONENT_COLUMNS)].dropna(how="all")
        label = group["label"].iloc[0]
        if table and name in table:
            out[name] = table[name]
            continue
        n_given = int(given.notna().sum(axis=1).max()) if not given.empty else 0
        if n_given == 1 and given["gamma_total_mN_m"].notna().any():
            # only the total (an instrument header's surface tension): keep the database's split
            known = liquid_db.lookup(label, source, table)
            measured = float(given["gamma_total_mN_m"].dropna().iloc[0])
            if abs(measured - known.gamma_total_mN_m) > 0.5:
                warnings.append(f"{label}: the file's surface tension {measured:g} mN/m differs from the "
                                f"database's {known.gamma_total_mN_m:g} mN/m (contamination? temperature?); the "
                                "database's components are used")
            out[name] = known
            continue
        if n_given >= 2:
            first = given.iloc[0]
            spread = (given.max() - given.min()).fillna(0.0)
            if (spread > 0.05).any():
                warnings.append(f"{label}: the angle table gives different surface tension components for "
                                f"this liquid in different rows; the first row's are used")
            try:
                base = liquid_db.lookup(name, source, table)
            except InputError:
                base = liquid_db.Liquid(name, math.nan, math.nan, math.nan)
            out[name] = liquid_db.with_components(
                base, first["gamma_total_mN_m"], first["gamma_dispersive_mN_m"], first["gamma_polar_mN_m"],
                source="angle table (measurement)")
        else:
            out[name] = liquid_db.lookup(label, source, table)
    return out


def summarise_liquids(drops: pd.DataFrame, liquids: dict) -> pd.DataFrame:
    rows = []
    for name, group in drops.groupby("liquid", sort=False):
        liq = liquids[name]
        theta = group["theta_deg"].to_numpy(float)
        n = theta.size
        rows.append({"liquid": name, "label": group["label"].iloc[0], "n_drops": n,
                     "theta_deg": float(theta.mean()),
                     "theta_std_deg": float(theta.std(ddof=1)) if n > 1 else math.nan,
                     "gamma_total_mN_m": liq.gamma_total_mN_m,
                     "gamma_dispersive_mN_m": liq.gamma_dispersive_mN_m,
                     "gamma_polar_mN_m": liq.gamma_polar_mN_m, "component_source": liq.source})
    return pd.DataFrame(rows)


def _variance_of_squares(m: float, c: float, cov: np.ndarray) -> tuple[float, float, float]:
    """Variances of m^2, c^2 and m^2 + c^2 for (m, c) normal with covariance ``cov``."""
    vm, vc, vmc = cov[0, 0], cov[1, 1], cov[0, 1]
    var_p = 4 * m * m * vm + 2 * vm * vm
    var_d = 4 * c * c * vc + 2 * vc * vc
    var_t = var_p + var_d + 8 * m * c * vmc + 4 * vmc * vmc
    return var_p, var_d, var_t


def surface_energy(inputs: Inputs, params: dict) -> Result:
    measurements = inputs.of_kind("wetting.contact_angles")
    if not measurements:
        raise InputError("surface_energy needs wetting.contact_angles measurements (liquid, theta_deg)")
    warnings: list[str] = []
    table = liquid_db.read_liquid_table(params["liquids"]) if params.get("liquids") else None
    source = params["liquid_data"]
    drops = collect_drops(measurements)
    if drops.empty:
        raise InputError("no contact angles found (every theta_deg is empty)")
    liquids = liquid_components(drops, table, source, warnings)
    for liq in liquids.values():
        if abs(liquid_db.mismatch(liq)) > liquid_db.MISMATCH_TOLERANCE:
            warnings.append(f"{liq.name}: gamma_total {liq.gamma_total_mN_m:g} mN/m is not dispersive + polar "
                            f"({liq.gamma_dispersive_mN_m:g} + {liq.gamma_polar_mN_m:g}); the values are used "
                            f"as given ({liq.source})")
    summary = summarise_liquids(drops, liquids)
    non_wetting = summary["theta_deg"] >= NON_WETTING_DEG
    if non_wetting.any():
        # at 180 deg (1 + cos theta) and its slope vanish: the point would carry an almost infinite
        # weight for an angle that is only a bound (the drop does not wet; the true angle may be lower)
        names = ", ".join(summary.loc[non_wetting, "label"])
        warnings.append(f"{names}: theta about 180 deg (the drop does not wet): the angle is only a bound, not a "
                        "point of the OWRK line; left out of the fit")
        summary = summary.loc[~non_wetting].reset_index(drop=True)
        if summary.empty:
            raise InputError(f"OWRK: every liquid ({names}) sits at about 180 deg; no point of the OWRK line is left")
    if len(summary) < 2:
        raise InputError(f"OWRK needs contact angles of at least two liquids, got only {summary['label'].iloc[0]!r} "
                         "(add a polar liquid such as water and a dispersive one such as diiodomethane)")
    if (summary["gamma_dispersive_mN_m"] <= 0).any():
        bad = ", ".join(summary.loc[summary["gamma_dispersive_mN_m"] <= 0, "label"])
        raise InputError(f"OWRK needs a dispersive part > 0 for every liquid ({bad} has none)")

    x, y = owrk_coordinates(summary["theta_deg"], summary["gamma_total_mN_m"],
                            summary["gamma_dispersive_mN_m"], summary["gamma_polar_mN_m"])
    slope_y = np.abs(owrk_dy_dtheta(summary["theta_deg"], summary["gamma_total_mN_m"],
                                    summary["gamma_dispersive_mN_m"]))
    n = summary["n_drops"].to_numpy(float)
    std = summary["theta_std_deg"].to_numpy(float)
    replicated = np.isfinite(std)
    weighted = bool(replicated.any())
    if weighted:
        pooled = float(np.sqrt(np.sum((n[replicated] - 1) * std[replicated] ** 2) / np.sum(n[replicated] - 1)))
        if not replicated.all():
            single = ", ".join(summary.loc[~replicated, "label"])
            warnings.append(f"one drop only for {single}: its weight uses the pooled drop scatter "
                            f"({pooled:.2f} deg) of the other liquids")
        std = np.where(replicated, std, pooled)
        std = np.maximum(std, ANGLE_RESOLUTION_DEG)
        theta_se = std / np.sqrt(n)
        # second order too: at 0 deg dy/dtheta vanishes, and the curvature keeps the weight finite.
        # The term y''/2 d^2 of a normal angle error d (spread s) has the standard deviation
        # |y''| s^2 / sqrt(2), since Var(d^2) = 2 s^4; y'' = -gamma_L cos(theta) / (2 sqrt(gamma_L,d)).
        curvature = math.sqrt(0.5) * np.abs(np.cos(np.radians(summary["theta_deg"].to_numpy(float)))) \
            * summary["gamma_total_mN_m"].to_numpy(float) \
            / (2.0 * np.sqrt(summary["gamma_dispersive_mN_m"].to_numpy(float))) * np.radians(theta_se) ** 2
        sigma_y = np.sqrt((slope_y * theta_se) ** 2 + curvature ** 2)
    else:
        theta_se = np.full(n.size, math.nan)
        sigma_y = None
    if len(summary) == 2:
        warnings.append("two liquids: the OWRK line passes through both points exactly, so the fit cannot "
                        "check the model; a third liquid (e.g. ethylene glycol or formamide) gives a check")
    span = float(np.max(x) - np.min(x))
    if span <= 1e-6 * max(1.0, float(np.max(np.abs(x)))):
        ratios = ", ".join(f"{lab} {xv:.3g}" for lab, xv in zip(summary["label"], x))
        raise InputError("OWRK cannot split polar from dispersive: every liquid has the same polar ratio "
                         f"sqrt(gamma_p/gamma_d) ({ratios}"
                         + ("; all purely dispersive" if np.all(np.abs(x) <= 1e-9) else "")
                         + "); add a liquid of another polarity, e.g. water with diiodomethane")
    if span < MIN_X_SPAN:
        warnings.append(f"the liquids do not span polar and dispersive character (sqrt(gamma_p/gamma_d) from "
                        f"{np.min(x):.2f} to {np.max(x):.2f}); the split into polar and dispersive parts is "
                        "ill-conditioned: use a polar liquid (water) and a dispersive one (diiodomethane)")
    spread = summary.loc[summary["theta_deg"] <= 0.5, "label"].tolist()
    if spread:
        warnings.append(f"{', '.join(spread)} spread(s) on the solid (theta about 0): the angle is only a bound")

    fit = fit_line(x, y, sigma_y)
    pinned = None
    if fit.slope < 0:
        warnings.append(f"the OWRK slope came out negative ({fit.slope:.3f} sqrt(mN/m)): the polar part is set to 0 "
                        "and the line refitted through the points' weighted mean")
        fit = fit_line(x, y, sigma_y, fix_slope=0.0)
        pinned = "slope"
    elif fit.intercept < 0:
        warnings.append(f"the OWRK intercept came out negative ({fit.intercept:.3f} sqrt(mN/m)): the dispersive part "
                        "is set to 0 and the line refitted through the origin")
        fit = fit_line(x, y, sigma_y, fix_intercept=0.0)
        pinned = "intercept"
    m, c = fit.slope, fit.intercept
    polar, dispersive = m * m, c * c
    if np.all(np.isfinite(fit.covariance)):
        var_p, var_d, var_t = _variance_of_squares(m, c, fit.covariance)
        errors = (math.sqrt(var_d), math.sqrt(var_p), math.sqrt(var_t))
    else:
        errors = (None, None, None)
        warnings.append("no standard errors: single drops and no degree of freedom left "
                        "(measure several drops per liquid, or a third liquid)")
    fitted = m * x + c
    ss_res = float(np.sum((y - fitted) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    per_liquid = summary.assign(theta_error_deg=theta_se, x_sqrt_mN_m=x, y_sqrt_mN_m=y,
                                y_error_sqrt_mN_m=sigma_y if sigma_y is not None else np.nan,
                                y_fit_sqrt_mN_m=fitted, residual_sqrt_mN_m=y - fitted)
    data = {
        "dispersive_mN_m": dispersive, "polar_mN_m": polar, "total_mN_m": dispersive + polar,
        "dispersive_error_mN_m": errors[0], "polar_error_mN_m": errors[1], "total_error_mN_m": errors[2],
        "polarity": polar / (dispersive + polar) if dispersive + polar > 0 else None,
        "owrk_slope_sqrt_mN_m": m, "owrk_intercept_sqrt_mN_m": c,
        "owrk_slope_error_sqrt_mN_m": fit.slope_error, "owrk_intercept_error_sqrt_mN_m": fit.intercept_error,
        "reduced_chi2": fit.chi2 / fit.dof if (weighted and fit.dof > 0) else None,
        "r_squared": 1.0 - ss_res / ss_tot if ss_tot > 0 else None,
        "weighted": weighted, "pinned": pinned, "n_liquids": int(len(summary)),
        "n_drops": int(summary["n_drops"].sum()), "liquid_data": source,
        "liquids": per_liquid.to_dict(orient="records"),
    }
    return Result(data=data, tables={"owrk": per_liquid, "drops": drops}, warnings=warnings)


def plot(result: Result) -> dict:
    from labfric.figures import new_figure

    d = result.data
    t = pd.DataFrame(d["liquids"])
    fig, ax = new_figure(5.6, 4.0)
    err = t["y_error_sqrt_mN_m"].to_numpy(float)
    ax.errorbar(t["x_sqrt_mN_m"], t["y_sqrt_mN_m"], yerr=np.where(np.isfinite(err), err, 0.0),
                fmt="o", ms=5, capsize=3, color="C0", label="test liquids")
    for _, row in t.iterrows():
        ax.annotate(str(row["label"]), (row["x_sqrt_mN_m"], row["y_sqrt_mN_m"]), textcoords="offset points",
                    xytext=(5, 5), fontsize=8)
    xs = np.linspace(0.0, max(1.0, float(t["x_sqrt_mN_m"].max()) * 1.1), 50)
    ax.plot(xs, d["owrk_slope_sqrt_mN_m"] * xs + d["owrk_intercept_sqrt_mN_m"], "-", color="C3",
            label=f"y = {d['owrk_slope_sqrt_mN_m']:.3f} x + {d['owrk_intercept_sqrt_mN_m']:.3f}")
    ax.set_xlabel(r"$\sqrt{\gamma_L^p/\gamma_L^d}$")
    ax.set_ylabel(r"$(1+\cos\theta)\,\gamma_L / (2\sqrt{\gamma_L^d})$  ($\sqrt{\mathrm{mN/m}}$)")
    ax.set_xlim(left=0.0)
    ax.legend(fontsize=8, loc="upper left")
    return {"owrk": fig}


def _pm(value, error) -> str:
    return f"{value:.2f}" + (f" ± {error:.2f}" if error is not None else "")


def report(result: Result) -> ReportSection:
    d = result.data
    html = (f"<p>OWRK (thesis Eq. 111) over {d['n_liquids']} liquids and {d['n_drops']} drops: dispersive part "
            f"<b>{_pm(d['dispersive_mN_m'], d['dispersive_error_mN_m'])} mN/m</b>, polar part "
            f"<b>{_pm(d['polar_mN_m'], d['polar_error_mN_m'])} mN/m</b>, total "
            f"<b>{_pm(d['total_mN_m'], d['total_error_mN_m'])} mN/m</b> (standard errors; "
            f"{'weighted by the drop scatter' if d['weighted'] else 'unweighted'}). Liquid components: "
            f"{d['liquid_data']} set unless the angle table gives them (column component_source).</p>")
    table = pd.DataFrame(d["liquids"])[["label", "n_drops", "theta_deg", "theta_std_deg", "gamma_total_mN_m",
                                        "gamma_dispersive_mN_m", "gamma_polar_mN_m", "x_sqrt_mN_m",
                                        "y_sqrt_mN_m", "residual_sqrt_mN_m", "component_source"]]
    return ReportSection(title="Surface free energy (OWRK)", html=html, figures=list(plot(result).items()),
                         tables=[("Test liquids", table)], order=60)


ANALYSIS = Analysis(
    name="surface_energy",
    function=surface_energy,
    version="1",
    description="dispersive and polar surface free energy of a solid from contact angles (OWRK, Eq. 111)",
    inputs=("wetting.contact_angles",),
    parameters=(
        Parameter("liquids", None, "", "CSV of liquid surface tensions (liquid, gamma_total_mN_m, "
                  "gamma_dispersive_mN_m, gamma_polar_mN_m) overriding the built-in values", type="path"),
        Parameter("liquid_data", "literature", "", "built-in set of liquid components", type="str",
                  choices=tuple(liquid_db.SOURCES)),
    ),
    plot=plot,
    report=report,
    headline=(Headline("total_mN_m", "surface energy", error="total_error_mN_m"),
              Headline("dispersive_mN_m", "dispersive part", error="dispersive_error_mN_m"),
              Headline("polar_mN_m", "polar part", error="polar_error_mN_m")),
    captions={'owrk': 'OWRK plot: one point per liquid, the fitted line gives the polar and dispersive parts'},
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
