"""Split a measured profile into length-scale bands for the multiscale hysteresis computation
(thesis sections 4.3 and 2.7.1: contributions of the macro and micro scales are computed
separately and added; physics.md section 5).

The detrended profile is band-passed by an ideal FFT filter on its mirror extension (even about
both end points), which is periodic and continuous, so the profile's ends do not leak into the
short wavelengths as a jump would. The bands partition the spectrum: they add up to the detrended profile exactly.
Bands are given by wavelength edges (``edges``, m; ``edges=2e-4`` splits into micro < 0.2 mm <=
macro), or as octaves (``octaves=true``: edges at 4 dx * 2^k up to the profile length). Each band
is described by its rms height and slope, peak-to-valley height and dominant wavelength (the
wavelength of its largest PSD mode), which are what a sinusoidal FE substrate of that scale needs.

``export_band`` (a band name or 1-based index) with ``export`` (a CSV path) writes that band as a
substrate profile table (``x_m``, ``z_m``), the format ``substrate = "profile:PATH"`` of the
hysteresis analysis reads. The band profiles are also in the result's table ``bands``.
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
from labfric.models.surface_physics import DETREND_MODES, band_pass, detrend, power_spectrum_1d, uniform_profile


def band_edges(params: dict, dx: float, length: float) -> list[float]:
    if params.get("edges"):
        edges = sorted(float(e) for e in params["edges"])
        if any(e <= 0 for e in edges):
            raise InputError("parameter edges: wavelengths must be > 0 m")
        return edges
    if params["octaves"]:
        edges, e = [], 4.0 * dx
        while e < length:
            edges.append(e)
            e *= 2.0
        return edges
    raise InputError("profile_scales: give the band edges (parameter edges, wavelengths in m) or octaves=true")


def band_names(edges: list[float], given) -> list[str]:
    n = len(edges) + 1
    if given:
        names = [s.strip() for s in str(given).split(",") if s.strip()]
        if len(names) != n:
            raise InputError(f"parameter names: {n} bands need {n} names (shortest wavelengths first), got {len(names)}")
        return names
    if n == 2:
        return ["micro", "macro"]
    return [f"band{i + 1}" for i in range(n)]


def profile_scales(inputs: Inputs, params: dict) -> Result:
    profiles = inputs.of_kind("surface.profile")
    if not profiles:
        raise InputError("profile_scales needs a surface.profile measurement (x_m, z_m)")
    warnings = []
    if len(profiles) > 1:
        warnings.append(f"{len(profiles)} profiles given: only the first ({profiles[0].label}) is split")
    m = profiles[0]
    try:
        dx, z, note = uniform_profile(m.data["x_m"].to_numpy(float), m.data["z_m"].to_numpy(float))
    except ValueError as exc:
        raise InputError(f"{m.label}: {exc}") from None
    if note:
        warnings.append(note)
    z = detrend(z, params["detrend"])
    n = z.size
    length = n * dx
    x = float(np.nanmin(m.data["x_m"])) + dx * np.arange(n)
    edges = band_edges(params, dx, length)
    names = band_names(edges, params.get("names"))
    bounds = [0.0] + edges + [math.inf]
    columns = {"x_m": x, "z_m": z}
    bands = []
    for i, name in enumerate(names):
        lo, hi = bounds[i], bounds[i + 1]
        part = band_pass(z, dx, lo, hi, keep_mean=(i == len(names) - 1))
        if lo < 2.0 * dx and hi <= 2.0 * dx:
            warnings.append(f"band {name} lies below the Nyquist wavelength 2 dx = {2 * dx:g} m: it is empty")
        if hi < math.inf and hi > length:
            warnings.append(f"band {name}: wavelengths up to {hi:g} m exceed the profile length {length:g} m")
        q, psd = power_spectrum_1d(part - part.mean(), dx, "hann")
        k = int(np.argmax(psd[1:])) + 1 if psd.size > 1 else 0
        slope = np.diff(part) / dx
        bands.append({"name": name, "lambda_min_m": lo, "lambda_max_m": (hi if math.isfinite(hi) else None),
                      "rms_height_m": float(np.std(part)), "rms_slope": float(np.sqrt(np.mean(slope ** 2))),
                      "peak_to_valley_m": float(part.max() - part.min()),
                      "dominant_wavelength_m": float(2.0 * math.pi / q[k]) if k > 0 else None})
        columns[f"z_{name}_m"] = part
    table = pd.DataFrame(columns)
    exported = None
    if params.get("export_band") or params.get("export"):
        if not (params.get("export_band") and params.get("export")):
            raise InputError("give both export_band (band name or number) and export (CSV path)")
        key = str(params["export_band"]).strip()
        if key.isdigit() and 1 <= int(key) <= len(names):
            key = names[int(key) - 1]
        if key not in names:
            raise InputError(f"export_band {key!r}: no such band (bands: {', '.join(names)})")
        path = Path(params["export"])
        if path.exists() and m.provenance is not None and path.resolve() == Path(m.provenance.path).resolve():
            raise InputError("export would overwrite the input profile", path)
        path.parent.mkdir(parents=True, exist_ok=True)
        out = pd.DataFrame({"x_m": x - x[0], "z_m": columns[f"z_{key}_m"]})
        from labfric.fsutil import atomic_path

        with atomic_path(path) as tmp:  # a reader of the band file never sees half of it
            out.to_csv(tmp, index=False, float_format="%.9e")
        exported = {"band": key, "path": str(path), "n_points": int(n)}
    data = {"bands": bands, "edges_m": edges, "dx_m": dx, "length_m": length, "detrend": params["detrend"],
            "rms_height_m": float(np.std(z)), "exported": exported}
    return Result(data=data, tables={"bands": table, "band_summary": pd.DataFrame(bands)}, warnings=warnings)


def plot(result: Result) -> dict:
    from labfric.figures import new_figure

    t = result.tables.get("bands")
    if t is None:
        return {}
    bands = result.data["bands"]
    fig, axes = new_figure(6.4, 1.5 * (len(bands) + 1), nrows=len(bands) + 1)
    step = max(1, len(t) // 4000)
    axes[0].plot(t["x_m"][::step] * 1e3, t["z_m"][::step] * 1e6, lw=0.6, color="0.2")
    axes[0].set_ylabel("z (µm)", fontsize=8)
    axes[0].set_title("detrended profile", fontsize=8)
    for ax, b in zip(axes[1:], bands):
        ax.plot(t["x_m"][::step] * 1e3, t[f"z_{b['name']}_m"][::step] * 1e6, lw=0.6)
        hi = "∞" if b["lambda_max_m"] is None else f"{b['lambda_max_m']:.3g}"
        ax.set_title(f"{b['name']}: {b['lambda_min_m']:.3g} m ≤ λ < {hi} m, rms {b['rms_height_m']:.3g} m",
                     fontsize=8)
        ax.set_ylabel("z (µm)", fontsize=8)
    axes[-1].set_xlabel("x (mm)")
    return {"bands": fig}


def report(result: Result) -> ReportSection:
    d = result.data
    html = (f"<p>Profile of {d['length_m'] * 1e3:.3g} mm split at {', '.join(f'{e:.3g}' for e in d['edges_m'])} m "
            f"into {len(d['bands'])} wavelength bands (FFT band-pass, mirror-extended; the bands add up to the "
            "detrended profile)."
            + (f" Band {d['exported']['band']} written to {d['exported']['path']}." if d.get("exported") else "")
            + "</p>")
    return ReportSection(title="Profile length scales", html=html, figures=list(plot(result).items()),
                         tables=[("Bands", pd.DataFrame(d["bands"]))], order=65)


ANALYSIS = Analysis(
    name="profile_scales",
    function=profile_scales,
    version="1",
    description="split a profile into wavelength bands (macro/micro or octaves) and export one as an FE substrate",
    inputs=("surface.profile",),
    parameters=(
        Parameter("edges", None, "m", "band edges (wavelengths), comma separated", type="floats"),
        Parameter("octaves", False, "", "octave bands from 4 dx up to the profile length", type="bool"),
        Parameter("names", None, "", "band names, shortest wavelengths first, comma separated", type="str"),
        Parameter("detrend", "linear", "", "trend removed first", type="str", choices=DETREND_MODES),
        Parameter("export_band", None, "", "band (name or 1-based number) to write as a substrate profile",
                  type="str"),
        Parameter("export", None, "", "CSV path for the exported band (columns x_m, z_m)", type="path"),
    ),
    plot=plot,
    report=report,
    headline=(Headline("bands[].rms_height_m", "rms height per band", "µm", 1e6, over="name"),),
    captions={'bands': 'The profile split into its wavelength bands'},
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
