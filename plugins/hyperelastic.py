"""Hyperelastic model (Yeoh, Neo-Hooke, Mooney-Rivlin, Ogden) from quasi-static stress-strain
tests in uniaxial tension, pure shear and equibiaxial tension, fitted to all modes at once
(thesis sections 2.9.1, 2.9.3, 4.3.1; physics.md section 3).

Data preparation as in the thesis: in each multi-hysteresis test, the chosen cycle (default the
5th, after the Mullins softening has settled) of the chosen amplitude step (groups of cycles with
the same peak strain), and its middle line between loading and unloading (both branches
interpolated on a common strain grid and averaged), up to ``max_strain`` (default 0.6, the
largest local strain expected in sliding). By default ``max_strain`` is the uniaxial strain and
the other modes stop at the strain of the same first invariant I1 (54.66 % pure shear, 31.9 %
equibiaxial), which is how the thesis' Table 7 amplitude steps are built, so the default takes the
thesis' 4th amplitude step in every mode; ``max_strain_measure=engineering`` applies 0.6 to all.
The fit minimises relative residuals with every mode weighted equally
(``labfric.models.hyperelastic.fit_hyperelastic``); Drucker stability is checked in all three
modes over ``stability_range`` and can be enforced (``drucker=true``). A test whose file gives no
mode takes it from the ``mode`` parameter, else from its file name (with a warning).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from labfric import hookimpl
from labfric.analysis import Analysis, Inputs, Parameter, ReportSection, Result
from labfric.errors import InputError
from labfric.headline import Headline
from labfric.models import hyperelastic as hm

#: relative 95 % half-width above which a parameter counts as poorly determined
POORLY_DETERMINED = 0.25
MODE_ALIASES = {"uniaxial": "uniaxial", "tension": "uniaxial", "uniaxial_tension": "uniaxial",
                "pure_shear": "pure_shear", "planar": "pure_shear", "planar_tension": "pure_shear",
                "pureshear": "pure_shear", "equibiaxial": "equibiaxial", "biaxial": "equibiaxial",
                "equi_biaxial": "equibiaxial"}


def _mode_from_name(name: str) -> str | None:
    """A mode named in a file name (zwick_equibiaxial_de.csv), or None; 'biaxial' counts as equibiaxial."""
    words = name.lower().replace("-", "_").replace(".", "_").replace(" ", "_")
    found = {mode for key, mode in MODE_ALIASES.items() if key in words and key not in ("tension", "planar")}
    if "equibiaxial" in found or "biaxial" in words:
        found = {m for m in found if m != "uniaxial"} | {"equibiaxial"}
    return found.pop() if len(found) == 1 else None


def _mode_of(m, default: str, warnings: list) -> str:
    """The test mode: the reader's metadata, else the ``mode`` parameter, else the file name."""
    path = m.provenance.path if m.provenance else None
    where = "" if path else f"{m.label}: "
    raw = m.metadata.get("mode") or default
    if not raw and path:
        raw = _mode_from_name(Path(path).name)
        if raw:
            warnings.append(f"{Path(path).name}: no test mode in the file; {raw} taken from the file name "
                            "(--param mode=... overrides)")
    if not raw:
        raise InputError(f"{where}no test mode in the metadata; pass --param mode=uniaxial|pure_shear|equibiaxial",
                         path)
    key = str(raw).strip().lower().replace("-", "_").replace(" ", "_")
    if key not in MODE_ALIASES:
        raise InputError(f"{where}mode {raw!r} is not uniaxial, pure_shear or equibiaxial", path)
    return MODE_ALIASES[key]


def strain_limit(mode: str, params: dict) -> float:
    """The largest engineering strain fitted in ``mode``: ``max_strain`` itself, or (the default
    'uniaxial_equivalent') the strain of the same I1 as uniaxial tension at ``max_strain``."""
    if params["max_strain_measure"] == "engineering":
        return params["max_strain"]
    return hm.equivalent_strain(mode, params["max_strain"])


def prepare(measurements, params: dict, warnings: list) -> list[tuple[object, hm.PreparedCurve]]:
    out = []
    for m in measurements:
        mode = _mode_of(m, params.get("mode") or "", warnings)
        d = m.data
        strain = pd.to_numeric(d["strain"], errors="coerce").to_numpy(float)
        stress = pd.to_numeric(d["stress_Pa"], errors="coerce").to_numpy(float)
        cycle = d["cycle"].to_numpy() if "cycle" in d else None
        good = np.isfinite(strain) & np.isfinite(stress)
        if good.sum() < 10:
            raise InputError("fewer than 10 rows with strain and stress" if m.provenance
                             else f"{m.label}: fewer than 10 rows with strain and stress",
                             m.provenance.path if m.provenance else None)
        try:
            curve = hm.middle_line(mode, strain[good], stress[good], None if cycle is None else cycle[good],
                                   cycle_in_step=params["cycle"], amplitude_step=params["amplitude_step"],
                                   max_strain=strain_limit(mode, params), n_points=params["n_points"],
                                   permanent_set=params.get("permanent_set") or "remove")
        except ValueError as exc:
            raise InputError(str(exc) if m.provenance else f"{m.label}: {exc}",
                             m.provenance.path if m.provenance else None) from None
        warnings += curve.notes
        out.append((m, curve))
    return out


def _parameter_keys(fit: hm.HyperelasticFit) -> dict:
    p = fit.params
    if fit.model == "ogden":
        return {"mu_Pa": p["mu"], "alpha": p["alpha"]}
    if fit.model == "mooney_rivlin":
        return {"C10_Pa": p["C10"], "C01_Pa": p["C01"]}
    # neo-Hooke is the Yeoh model with C20 = C30 = 0: consumers of Yeoh constants can take it as is
    return {"C10_Pa": p["C10"], "C20_Pa": p.get("C20", 0.0), "C30_Pa": p.get("C30", 0.0)}


def hyperelastic(inputs: Inputs, params: dict) -> Result:
    measurements = inputs.of_kind("quasistatic.stress_strain")
    if not measurements:
        raise InputError("hyperelastic needs quasistatic.stress_strain measurements (strain, stress_Pa, cycle; "
                         "metadata mode)")
    warnings: list[str] = []
    given = list(params["stability_range"] or [-0.5, 1.5])
    lo, hi = (given + [math.nan, math.nan])[:2]
    if len(given) != 2 or not (-1.0 < lo < 0.0 < hi):
        raise InputError(f"stability_range = {params['stability_range']}: expected two nominal strains, "
                         "min in (-1, 0) and max > 0, e.g. -0.5,1.5")
    curves = prepare(measurements, params, warnings)
    datasets = [hm.ModeData(c.mode, c.strain, c.stress) for _, c in curves]
    model = params["model"]
    try:
        fit = hm.fit_hyperelastic(datasets, model=model, drucker=params["drucker"], check_range=(lo, hi),
                                  ogden_terms=params["ogden_terms"])
    except ValueError as exc:
        raise InputError(str(exc)) from None
    warnings += fit.notes
    modes = sorted({c.mode for _, c in curves}, key=hm.MODES.index)
    missing = [m for m in hm.MODES if m not in modes]

    stability = {m: hm.stability_range(model, fit.params, m, lo, hi) for m in hm.MODES}
    fitted_range = {m: [min(float(c.strain[0]) for _, c in curves if c.mode == m),
                        max(float(c.strain[-1]) for _, c in curves if c.mode == m)] for m in modes}
    stable_fitted = {m: bool(stability[m].stable_min <= 0.0 and stability[m].stable_max >= fitted_range[m][1])
                     for m in modes}
    for m in hm.MODES:
        s = stability[m]
        if not s.stable_everywhere:
            spans = ", ".join(f"{a:.3g} to {b:.3g}" for a, b in s.unstable)
            warnings.append(f"Drucker unstable in {m} at nominal strains {spans} (checked {lo:g} to {hi:g})"
                            + ("" if params["drucker"] else "; drucker=true enforces stability"))

    relative_ci = {}
    if model != "ogden":
        for name, value in fit.params.items():
            half = fit.confidence_95[name]
            relative_ci[name] = float(half / abs(value)) if value else float("inf")
    higher = [n for n in relative_ci if n != "C10"]
    poor = [n for n in higher if relative_ci[n] > POORLY_DETERMINED]
    if missing and poor:
        warnings.append(f"no {' or '.join(missing)} data: {', '.join(poor)} poorly determined (95 % interval "
                        + ", ".join(f"{n} ±{100 * relative_ci[n]:.0f} %" for n in poor)
                        + "); a fit from fewer modes predicts the others unreliably")
    elif poor:
        warnings.append(f"{', '.join(poor)} poorly determined (95 % interval "
                        + ", ".join(f"±{100 * relative_ci[n]:.0f} %" for n in poor) + ")")

    preparation = {m: [dict(c.info(), measurement=meas.label) for meas, c in curves if c.mode == m] for m in modes}
    out = {
        "model": model,
        **_parameter_keys(fit),
        "initial_shear_modulus_Pa": fit.initial_shear_modulus,
        "confidence_95_Pa": ({"mu": fit.confidence_95["mu"], "alpha": fit.confidence_95["alpha"]}
                             if model == "ogden" else dict(fit.confidence_95)),
        "rms_error_Pa": fit.rms_error_Pa,
        "rms_relative_error": fit.rms_relative_error,
        "modes": modes,
        "missing_modes": missing,
        "fitted_strain_range": fitted_range,
        "max_strain": {m: strain_limit(m, params) for m in modes},
        "max_strain_measure": params["max_strain_measure"],
        "cycle": params["cycle"],
        "preparation": preparation,
        "drucker": {"enforced": bool(params["drucker"]), "constraint_active": bool(fit.active_constraints),
                    "checked_strain_range": [lo, hi],
                    "modes": {m: stability[m].to_dict() for m in hm.MODES},
                    "stable_over_fitted_range": stable_fitted},
    }
    return Result(data=out, tables=_tables(fit, curves, (lo, hi)), warnings=warnings)


def _params_from_data(d: dict) -> dict:
    if d["model"] == "ogden":
        return {"mu": d["mu_Pa"], "alpha": d["alpha"]}
    keys = {"yeoh": ("C10", "C20", "C30"), "neo_hooke": ("C10",), "mooney_rivlin": ("C10", "C01")}[d["model"]]
    return {k: d[f"{k}_Pa"] for k in keys}


def _tables(fit, curves, check_range) -> dict:
    rows = []
    for meas, c in curves:
        model = hm.nominal_stress(fit.model, fit.params, c.mode, c.strain)
        rows.append(pd.DataFrame({"mode": c.mode, "measurement": meas.label, "strain": c.strain,
                                  "stress_Pa": c.stress, "loading_stress_Pa": c.loading,
                                  "unloading_stress_Pa": c.unloading, "model_stress_Pa": model}))
    curves_table = []
    top = max(float(c.strain[-1]) for _, c in curves)
    strain = np.linspace(0.0, top * 1.25, 80)
    for mode in hm.MODES:
        curves_table.append(pd.DataFrame({"mode": mode, "strain": strain,
                                          "model_stress_Pa": hm.nominal_stress(fit.model, fit.params, mode, strain)}))
    return {"middle_lines": pd.concat(rows, ignore_index=True),
            "model_curves": pd.concat(curves_table, ignore_index=True)}


# --- figures and report --------------------------------------------------------------------------

_COLORS = {"uniaxial": "C0", "pure_shear": "C2", "equibiaxial": "C3"}


def plot(result: Result) -> dict:
    from labfric.figures import new_figure

    d = result.data
    params = _params_from_data(d)
    fig, (ax, ax_st) = new_figure(10.0, 4.2, ncols=2)
    mids = result.tables.get("middle_lines")
    ranges = d["fitted_strain_range"]
    uniaxial_top = ranges.get("uniaxial", [0, max(r[1] for r in ranges.values())])[1]
    lo, hi = d["drucker"]["checked_strain_range"]
    for mode in hm.MODES:
        color = _COLORS[mode]
        if mids is not None and len(mids):
            sel = mids[mids["mode"] == mode]
            if len(sel):
                ax.plot(sel["strain"], sel["loading_stress_Pa"] / 1e6, "-", color=color, lw=0.6, alpha=0.35)
                ax.plot(sel["strain"], sel["unloading_stress_Pa"] / 1e6, "-", color=color, lw=0.6, alpha=0.35)
                ax.plot(sel["strain"], sel["stress_Pa"] / 1e6, "o", ms=3, mfc="none", color=color,
                        label=f"{mode} middle line")
        # each mode a little beyond its own fitted range (a missing mode: to the same I1 as uniaxial)
        top = ranges[mode][1] if mode in ranges else hm.equivalent_strain(mode, uniaxial_top)
        e = np.linspace(0.0, 1.15 * top, 100)
        style = "-" if mode in d["modes"] else ":"
        ax.plot(e, hm.nominal_stress(d["model"], params, mode, e) / 1e6, style, color=color,
                label=f"{d['model']} {mode}" + ("" if mode in d["modes"] else " (predicted)"))
        es = np.linspace(lo, hi, 400)
        eig = hm.drucker_min_eigenvalue(d["model"], params, mode, es)
        at_zero = float(hm.drucker_min_eigenvalue(d["model"], params, mode, 0.0)[0])
        ax_st.plot(es, eig / abs(at_zero) if at_zero else eig, "-", color=color, label=mode)
    ax.set_xlabel("engineering strain")
    ax.set_ylabel("nominal stress (MPa)")
    ax.set_title("chosen cycle (thin), middle line (o) and model", fontsize=9)
    ax.legend(fontsize=7)
    ax_st.axhline(0.0, color="k", lw=0.6)
    ax_st.set_yscale("symlog", linthresh=0.1)
    ax_st.set_xlabel("nominal strain of the mode (negative: compression)")
    ax_st.set_ylabel("smallest Drucker eigenvalue / its value at zero strain")
    ax_st.set_title("Drucker stability: stable where > 0", fontsize=9)
    ax_st.legend(fontsize=7)
    return {"hyperelastic": fig}


def report(result: Result) -> ReportSection:
    d = result.data
    ci = d["confidence_95_Pa"]
    if d["model"] == "ogden":
        values = ", ".join(f"&mu;<sub>{i + 1}</sub> = {m / 1e6:.4g} MPa, &alpha;<sub>{i + 1}</sub> = {a:.4g}"
                           for i, (m, a) in enumerate(zip(d["mu_Pa"], d["alpha"])))
    else:
        values = ", ".join(f"{k[:-3]} = {d[k] / 1e6:.4g} ± {ci[k[:-3]] / 1e6:.2g} MPa"
                           for k in ("C10_Pa", "C01_Pa", "C20_Pa", "C30_Pa") if k in d and k[:-3] in ci)
    prep = "; ".join(f"{m}: step {p['amplitude_step']} of {p['amplitude_steps_found']} "
                     f"(peak {p['step_peak_strain']:.3g}), "
                     f"cycle {p['cycle_in_step']}, strain {p['strain_range'][0]:.3g} to {p['strain_range'][1]:.3g}"
                     for m, ps in d["preparation"].items() for p in ps)
    errs = ", ".join(f"{m} {v / 1e3:.3g} kPa ({100 * d['rms_relative_error'][m]:.2g} %)"
                     for m, v in d["rms_error_Pa"].items())
    st = d["drucker"]
    stab = "; ".join(f"{m}: stable from {s['stable_strain_min']:.3g} to {s['stable_strain_max']:.3g}"
                     for m, s in st["modes"].items())
    html = (f"<p>{d['model']} fitted to the middle lines of {', '.join(d['modes'])} at once (relative residuals, "
            f"modes weighted equally): <b>{values}</b> (95 % intervals). rms error: {errs}.</p>"
            f"<p>Data: {prep}.</p>"
            f"<p>Drucker stability checked over nominal strain {st['checked_strain_range'][0]:g} to "
            f"{st['checked_strain_range'][1]:g}{' and enforced' if st['enforced'] else ''}: {stab}.</p>")
    if d["missing_modes"]:
        html += f"<p>Not measured: {', '.join(d['missing_modes'])} (dotted curves are predictions).</p>"
    table = pd.DataFrame([{"mode": m, "rms_error_Pa": d["rms_error_Pa"][m],
                           "rms_relative_error": d["rms_relative_error"][m],
                           "strain_min": d["fitted_strain_range"][m][0], "strain_max": d["fitted_strain_range"][m][1],
                           "stable_over_fitted_range": st["stable_over_fitted_range"][m]} for m in d["modes"]])
    return ReportSection(title=f"Hyperelastic model ({d['model']})", html=html, figures=list(plot(result).items()),
                         tables=[("Fit per mode", table)], order=25)


ANALYSIS = Analysis(
    name="hyperelastic",
    function=hyperelastic,
    version="1",
    description="Yeoh / Neo-Hooke / Mooney-Rivlin / Ogden fit of quasi-static multi-hysteresis tests in "
                "several modes at once (middle line of the chosen cycle), with Drucker stability",
    inputs=("quasistatic.stress_strain",),
    parameters=(
        Parameter("model", "yeoh", "", "strain energy function", type="str", choices=hm.MODELS),
        Parameter("cycle", 5, "", "which cycle of the amplitude step (1-based; the 5th has settled Mullins "
                  "softening)", type="int"),
        Parameter("amplitude_step", 0, "", "which amplitude step (1-based, in test order); 0 = the smallest "
                  "whose peak strain reaches max_strain (else the largest)", type="int"),
        Parameter("max_strain", 0.6, "1", "largest strain fitted (engineering strain of uniaxial tension; "
                  "see max_strain_measure for the other modes)"),
        Parameter("max_strain_measure", "uniaxial_equivalent", "", "how max_strain applies to pure shear and "
                  "equibiaxial tests: 'uniaxial_equivalent' = the strain of the same I1 (as Table 7's amplitude "
                  "steps: 60 % uniaxial = 54.66 % pure shear = 31.9 % equibiaxial, the thesis' 4th step), "
                  "'engineering' = the same engineering strain in every mode", type="str",
                  choices=("uniaxial_equivalent", "engineering")),
        Parameter("drucker", False, "", "enforce Drucker stability over stability_range in all modes",
                  type="bool"),
        Parameter("stability_range", [-0.5, 1.5], "1", "nominal strain range (min,max) where Drucker "
                  "stability is checked (and enforced with drucker=true), in every mode", type="floats"),
        Parameter("ogden_terms", 2, "", "number of Ogden terms (model=ogden)", type="int"),
        Parameter("n_points", 60, "", "points of each middle line", type="int"),
        Parameter("permanent_set", "remove", "", "a cycle slack at its low-strain end (a permanent set): 'remove' "
                  "fits the set state (strain and stress referred to the set length), 'keep' fits it as measured",
                  type="str", choices=hm.PERMANENT_SET),
        Parameter("mode", "", "", "test mode for measurements whose metadata has none", type="str"),
    ),
    plot=plot,
    report=report,
    headline=tuple(Headline(f"{c}_Pa", f"Yeoh {c}" if c != "C01" else c, "MPa", 1e-6, f"confidence_95_Pa.{c}")
                   for c in ("C10", "C20", "C30", "C01"))
    + (Headline("initial_shear_modulus_Pa", "initial shear modulus", "MPa", 1e-6),),
    captions={'hyperelastic': 'Nominal stress against strain per test mode with the fitted model, and the Drucker stability check'},
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
