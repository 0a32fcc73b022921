"""Advancing and receding contact angles from a dynamic (modified) Wilhelmy run on a DCAT
tensiometer (thesis section 3.8, Eqs. 100-104; physics.md section 6).

The balance, tared with the dry plate in air, reads
    F(h) = l gamma_lv cos(theta) - rho g b d h          (l = 2 (b + d), immersion depth h),
so each branch is a straight line in h whose intercept F(0) is the wetting force without buoyancy:
    theta = arccos(F(0) / (l gamma_lv)).
Every advancing (immersion) and receding (emersion) segment is fitted by least squares over its
straight part: by default the middle of the segment's depth range with ``trim`` (a fraction) cut
at each end, where the contact line is still pinned after a reversal or the meniscus is forming;
``fit_min_depth`` / ``fit_max_depth`` give the range in m instead. F(0)/(l gamma) >= 1 means the
liquid wets the plate completely (0 deg). The fitted slope is compared with the buoyancy slope
-rho g b d when the plate's cross-section and the liquid's density are known: a large difference
means the fit range holds something other than a straight wetting line.

Geometry and liquid come from the measurement's metadata (``specimen`` {``wetted_length_m`` or
``width_m`` and ``thickness_m``}, ``liquid`` {``name``, ``gamma_total_mN_m``, ``density_kg_m3``}),
then from ``labfric.models.liquids`` by the liquid's name; parameters override both.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from labfric import hookimpl
from labfric.models import liquids as liquid_db
from labfric.analysis import Analysis, Inputs, Parameter, ReportSection, Result
from labfric.errors import InputError
from labfric.headline import Headline
from labfric.models.surface_physics import G_STANDARD, fit_line, wilhelmy_contact_angle

BUOYANCY_TOLERANCE = 0.3  # relative difference of fitted and expected slope that earns a warning


def segments(phase: pd.Series) -> list[tuple[str, np.ndarray]]:
    """(phase, row positions) of each run of equal phase, in the order measured."""
    values = phase.astype(str).str.strip().str.lower().to_numpy()
    out, start = [], 0
    for i in range(1, values.size + 1):
        if i == values.size or values[i] != values[start]:
            out.append((values[start], np.arange(start, i)))
            start = i
    return out


def _geometry(m, params):
    spec = m.metadata.get("specimen") or {}
    width = params.get("width") or spec.get("width_m")
    thickness = params.get("thickness") or spec.get("thickness_m")
    wetted = params.get("wetted_length")
    if wetted is None and (params.get("width") or params.get("thickness")) and width and thickness:
        wetted = 2.0 * (width + thickness)
    if wetted is None:
        wetted = spec.get("wetted_length_m")
    if wetted is None and width and thickness:
        wetted = 2.0 * (width + thickness)
    if not wetted or wetted <= 0:
        raise InputError(f"{m.label}: no wetted length: give parameter wetted_length (m) or width and thickness (m)")
    return float(wetted), width, thickness


def _liquid(m, params):
    meta = m.metadata.get("liquid") or {}
    name = params.get("liquid") or meta.get("name")
    gamma = params.get("surface_tension") or meta.get("gamma_total_mN_m")
    density = params.get("density") or meta.get("density_kg_m3")
    source = "measurement" if gamma else None
    if (gamma is None or density is None) and name:
        try:
            known = liquid_db.lookup(name, params["liquid_data"])
        except InputError:
            known = None
        if known is not None:
            if gamma is None:
                gamma, source = known.gamma_total_mN_m, known.source
            if density is None:
                density = known.density_kg_m3
    if params.get("surface_tension"):
        source = "parameter"
    if not gamma:
        raise InputError(f"{m.label}: the liquid's surface tension is unknown: give parameter surface_tension "
                         "(mN/m) or a known liquid name")
    return name, float(gamma), (float(density) if density else None), source


def analyse_run(m, params) -> tuple[list[dict], dict, list[str]]:
    d = m.data.reset_index(drop=True)
    for col in ("depth_m", "force_N", "phase"):
        if col not in d:
            raise InputError(f"{m.label}: a Wilhelmy run needs columns depth_m, force_N and phase")
    warnings: list[str] = []
    wetted, width, thickness = _geometry(m, params)
    name, gamma, density, gamma_source = _liquid(m, params)
    depth = d["depth_m"].to_numpy(float)
    force = d["force_N"].to_numpy(float)
    tare = 0.0
    in_air = depth < 0.0
    if params["tare"] and in_air.sum() >= 3:
        tare = float(np.mean(force[in_air]))
        force = force - tare
    expected_slope = (-density * G_STANDARD * width * thickness
                      if density and width and thickness else None)
    rows = []
    cycle = {"advancing": 0, "receding": 0}
    for phase, idx in segments(d["phase"]):
        if phase not in cycle:
            continue
        cycle[phase] += 1
        h, f = depth[idx], force[idx]
        ok = np.isfinite(h) & np.isfinite(f) & (h >= 0.0)
        h, f = h[ok], f[ok]
        if h.size < 3:
            continue
        if params.get("fit_min_depth") is not None or params.get("fit_max_depth") is not None:
            lo = params.get("fit_min_depth") if params.get("fit_min_depth") is not None else h.min()
            hi = params.get("fit_max_depth") if params.get("fit_max_depth") is not None else h.max()
        else:
            span = h.max() - h.min()
            lo, hi = h.min() + params["trim"] * span, h.max() - params["trim"] * span
        use = (h >= lo) & (h <= hi)
        if use.sum() < 3 or np.ptp(h[use]) <= 0:
            warnings.append(f"{m.label}: {phase} segment {cycle[phase]} has fewer than 3 points at distinct depths "
                            f"in the fit range {lo * 1e3:.3g}-{hi * 1e3:.3g} mm; skipped")
            continue
        fit = fit_line(h[use], f[use])
        theta, ratio = wilhelmy_contact_angle(fit.intercept, wetted, gamma)
        sin_t = math.sin(math.radians(theta))
        se = fit.intercept_error
        theta_error = (math.degrees(se / (wetted * gamma * 1e-3 * sin_t))
                       if sin_t > 1e-6 and np.isfinite(se) else None)
        rows.append({"measurement": m.label, "phase": phase, "cycle": cycle[phase],
                     "force_at_zero_N": fit.intercept, "force_at_zero_error_N": se,
                     "slope_N_m": fit.slope, "expected_slope_N_m": expected_slope,
                     "cos_theta": ratio, "theta_deg": theta, "theta_error_deg": theta_error,
                     "fully_wetting": bool(ratio >= 1.0), "fit_depth_min_m": float(h[use].min()),
                     "fit_depth_max_m": float(h[use].max()), "n_points": int(use.sum())})
        if ratio >= 1.0:
            warnings.append(f"{m.label}: {phase} segment {cycle[phase]}: F(0)/(l gamma) = {ratio:.3f} >= 1, the "
                            "liquid wets the plate completely (0 deg)")
        elif ratio <= -1.0:
            warnings.append(f"{m.label}: {phase} segment {cycle[phase]}: F(0)/(l gamma) = {ratio:.3f} <= -1; "
                            "clipped to 180 deg (check the wetted length and surface tension)")
        if expected_slope and abs(fit.slope - expected_slope) > BUOYANCY_TOLERANCE * abs(expected_slope) \
                + 3.0 * fit.slope_error:
            warnings.append(f"{m.label}: {phase} segment {cycle[phase]}: slope {fit.slope * 1e3:.4g} mN/m differs from "
                            f"the buoyancy slope -rho g b d = {expected_slope * 1e3:.4g} mN/m; check the fit range")
    info = {"measurement": m.label, "liquid": name, "gamma_lv_mN_m": gamma, "gamma_source": gamma_source,
            "density_kg_m3": density, "wetted_length_m": wetted, "width_m": width, "thickness_m": thickness,
            "tare_N": tare}
    return rows, info, warnings


def wilhelmy(inputs: Inputs, params: dict) -> Result:
    runs = inputs.of_kind("wetting.wilhelmy")
    if not runs:
        raise InputError("wilhelmy needs wetting.wilhelmy measurements (depth_m, force_N, phase)")
    if not 0.0 <= params["trim"] < 0.5:
        raise InputError("parameter trim must be in [0, 0.5)")
    rows, infos, warnings = [], [], []
    for m in runs:
        r, info, w = analyse_run(m, params)
        rows += r
        infos.append(info)
        warnings += w
    table = pd.DataFrame(rows)
    skip = int(params["skip_cycles"])
    if not table.empty and skip > 0:
        table = table[table["cycle"] > skip]
    if table.empty:
        raise InputError("no advancing or receding segment could be fitted")
    liquids = {i["liquid"] for i in infos}
    if len(liquids) > 1:
        warnings.append(f"runs in different liquids ({', '.join(map(str, liquids))}) are averaged together")

    def mean_of(phase):
        t = table.loc[table["phase"] == phase, "theta_deg"].to_numpy(float)
        if t.size == 0:
            return None, None, 0
        return float(t.mean()), (float(t.std(ddof=1)) if t.size > 1 else None), int(t.size)

    adv, adv_std, n_adv = mean_of("advancing")
    rec, rec_std, n_rec = mean_of("receding")
    if adv is None or rec is None:
        warnings.append("only one kind of segment was found: no hysteresis")
    data = {"advancing_deg": adv, "receding_deg": rec,
            "hysteresis_deg": (adv - rec) if adv is not None and rec is not None else None,
            "advancing_std_deg": adv_std, "receding_std_deg": rec_std, "n_advancing": n_adv,
            "n_receding": n_rec, "runs": infos, "segments": table.to_dict(orient="records")}
    curves = pd.concat([m.data[["depth_m", "force_N", "phase"]].assign(measurement=m.label) for m in runs],
                       ignore_index=True)
    return Result(data=data, tables={"segments": table, "curves": curves}, warnings=warnings)


def plot(result: Result) -> dict:
    from labfric.figures import new_figure

    curves = result.tables.get("curves")
    segs = pd.DataFrame(result.data["segments"])
    fig, ax = new_figure(6.0, 4.0)
    if curves is not None:
        for (name, phase), g in curves.groupby(["measurement", "phase"], sort=False):
            ax.plot(g["depth_m"] * 1e3, g["force_N"] * 1e3, ".", ms=1.5,
                    color="C0" if phase == "advancing" else "C1", alpha=0.5)
    for _, s in segs.iterrows():
        h = np.array([0.0, s["fit_depth_max_m"]])
        ax.plot(h * 1e3, (s["force_at_zero_N"] + s["slope_N_m"] * h) * 1e3, "-", lw=1.0,
                color="C0" if s["phase"] == "advancing" else "C1")
    d = result.data
    if d["advancing_deg"] is not None:
        ax.plot([], [], "-", color="C0", label=f"advancing {d['advancing_deg']:.1f}°")
    if d["receding_deg"] is not None:
        ax.plot([], [], "-", color="C1", label=f"receding {d['receding_deg']:.1f}°")
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("immersion depth (mm)")
    ax.set_ylabel("force (mN)")
    ax.legend(fontsize=8)
    return {"wilhelmy": fig}


def report(result: Result) -> ReportSection:
    d = result.data
    fmt = lambda v: "–" if v is None else f"{v:.2f}°"  # noqa: E731
    runs = "; ".join(f"{r['measurement']}: {r['liquid']}, γ = {r['gamma_lv_mN_m']:.1f} mN/m, l = "
                     f"{r['wetted_length_m'] * 1e3:.2f} mm" for r in d["runs"])
    html = (f"<p>Dynamic Wilhelmy method (Eqs. 102-104): advancing angle <b>{fmt(d['advancing_deg'])}</b>, "
            f"receding <b>{fmt(d['receding_deg'])}</b>, hysteresis <b>{fmt(d['hysteresis_deg'])}</b> "
            f"({d['n_advancing']} advancing and {d['n_receding']} receding segments, extrapolated to zero "
            f"immersion). {runs}.</p>")
    table = pd.DataFrame(d["segments"])[["measurement", "phase", "cycle", "force_at_zero_N", "slope_N_m",
                                         "cos_theta", "theta_deg", "fit_depth_min_m", "fit_depth_max_m"]]
    return ReportSection(title="Dynamic contact angles (Wilhelmy)", html=html, figures=list(plot(result).items()),
                         tables=[("Segments", table)], order=61)


ANALYSIS = Analysis(
    name="wilhelmy",
    function=wilhelmy,
    version="1",
    description="advancing/receding contact angles from DCAT force-depth runs (Eqs. 102-104)",
    inputs=("wetting.wilhelmy",),
    parameters=(
        Parameter("wetted_length", None, "m", "wetted length l = 2 (b + d) (default: from the file)"),
        Parameter("width", None, "m", "plate width b (default: from the file)"),
        Parameter("thickness", None, "m", "plate thickness d (default: from the file)"),
        Parameter("liquid", None, "", "liquid name, for its surface tension and density", type="str"),
        Parameter("surface_tension", None, "mN/m", "liquid surface tension (default: file, then database)"),
        Parameter("density", None, "kg/m3", "liquid density (for the buoyancy check)"),
        Parameter("liquid_data", "literature", "", "built-in set of liquid data", type="str",
                  choices=tuple(liquid_db.SOURCES)),
        Parameter("trim", 0.15, "", "fraction of each segment's depth range left out at each end"),
        Parameter("fit_min_depth", None, "m", "fit the branches from this depth (overrides trim)"),
        Parameter("fit_max_depth", None, "m", "fit the branches up to this depth (overrides trim)"),
        Parameter("skip_cycles", 0, "", "leave out the first n immersion cycles", type="int"),
        Parameter("tare", True, "", "subtract the mean force of rows with negative depth (plate in air)",
                  type="bool"),
    ),
    plot=plot,
    report=report,
    headline=(Headline("advancing_deg", "advancing angle", error="advancing_std_deg"),
              Headline("receding_deg", "receding angle", error="receding_std_deg"),
              Headline("hysteresis_deg", "contact angle hysteresis")),
    captions={'wilhelmy': 'Wilhelmy force against immersion depth, advancing and receding branches with their fits'},
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
