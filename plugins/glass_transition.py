"""Glass transition from DMA temperature sweeps: the temperature of the tan(delta) peak and of the
loss-modulus peak at the sweep's frequency (thesis section 2.5: the tan(delta) maximum is the
usual dynamic Tg of the compound).

Each peak is located to a fraction of the temperature step by a least-squares parabola through the
``window`` points on either side of the highest sample, so a 2 K sweep gives Tg to about 0.1 K.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from labfric import hookimpl
from labfric.analysis import Analysis, Inputs, Parameter, ReportSection, Result
from labfric.errors import InputError
from labfric.headline import Headline


def peak(x: np.ndarray, y: np.ndarray, window: int) -> tuple[float, float, bool]:
    """Abscissa and height of the maximum of y(x) refined by a parabola; the flag says whether the
    maximum lies inside the data (an edge maximum is returned unrefined)."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    order = np.argsort(x)
    x, y = x[order], y[order]
    if x.size < 3:
        raise ValueError("fewer than 3 points")
    k = int(np.argmax(y))
    if k < 1 or k > x.size - 2:
        return float(x[k]), float(y[k]), False
    lo, hi = max(0, k - window), min(x.size, k + window + 1)
    xs, ys = x[lo:hi], y[lo:hi]
    x0 = x[k]
    a, b, c = np.polyfit(xs - x0, ys, 2)
    if a >= 0:  # not a maximum in this window: keep the sample
        return float(x[k]), float(y[k]), True
    xv = -b / (2 * a)
    xv = float(np.clip(xv, xs[0] - x0, xs[-1] - x0))
    return float(x0 + xv), float(c - b * b / (4 * a)), True


def glass_transition(inputs: Inputs, params: dict) -> Result:
    sweeps = inputs.of_kind("dma.temperature_sweep")
    if not sweeps:
        raise InputError("glass_transition needs a dma.temperature_sweep measurement")
    window = int(params["window"])
    if window < 1:
        raise InputError("parameter window must be at least 1")
    rows, warnings = [], []
    for m in sweeps:
        d = m.data
        T = d["temperature_C"].to_numpy(float)
        f = d["frequency_Hz"].to_numpy(float)
        try:
            t_tan, tan_max, inside_tan = peak(T, d["tan_delta"].to_numpy(float), window)
            t_loss, loss_max, inside_loss = peak(T, d["loss_modulus_Pa"].to_numpy(float), window)
        except ValueError as exc:
            raise InputError(f"temperature sweep {m.label}: {exc}") from None
        if not inside_tan:
            warnings.append(f"{m.label}: the tan(delta) maximum is at the edge of the sweep "
                            f"({t_tan:.1f} degC); Tg lies outside the measured range")
        if not inside_loss:
            warnings.append(f"{m.label}: the loss-modulus maximum is at the edge of the sweep ({t_loss:.1f} degC)")
        rows.append({"measurement": m.label, "frequency_Hz": float(np.nanmedian(f)) if np.isfinite(f).any() else None,
                     "tg_tan_delta_C": t_tan, "tan_delta_max": tan_max, "tg_loss_modulus_C": t_loss,
                     "loss_modulus_max_Pa": loss_max, "peak_inside_range": bool(inside_tan and inside_loss),
                     "temperature_range_C": [float(np.nanmin(T)), float(np.nanmax(T))]})
    first = rows[0]
    table = pd.DataFrame([{k: v for k, v in r.items() if k != "temperature_range_C"} for r in rows])
    curves = pd.concat([m.data.assign(measurement=m.label) for m in sweeps], ignore_index=True)
    return Result(
        data={"tg_tan_delta_C": first["tg_tan_delta_C"], "tan_delta_max": first["tan_delta_max"],
              "tg_loss_modulus_C": first["tg_loss_modulus_C"], "frequency_Hz": first["frequency_Hz"],
              "sweeps": rows},
        tables={"peaks": table, "curves": curves[["measurement", "temperature_C", "frequency_Hz",
                                                  "storage_modulus_Pa", "loss_modulus_Pa", "tan_delta"]]},
        warnings=warnings)


def plot(result: Result) -> dict:
    from labfric.figures import new_figure

    curves = result.tables.get("curves")
    if curves is None:
        return {}
    fig, ax = new_figure(6.0, 3.8)
    for (name, group), row in zip(curves.groupby("measurement", sort=False), result.data["sweeps"]):
        ax.plot(group["temperature_C"], group["tan_delta"], "o-", ms=2.5, lw=0.8, label=name)
        ax.axvline(row["tg_tan_delta_C"], color="0.4", lw=0.8, ls="--")
        ax.annotate(f"Tg = {row['tg_tan_delta_C']:.1f} °C", (row["tg_tan_delta_C"], row["tan_delta_max"]),
                    textcoords="offset points", xytext=(6, -12), fontsize=8)
    ax.set_xlabel("temperature (°C)")
    ax.set_ylabel("tan δ")
    ax.legend(fontsize=7)
    return {"tan_delta_peak": fig}


def report(result: Result) -> ReportSection:
    d = result.data
    html = (f"<p>Dynamic glass transition (tan δ maximum) <b>{d['tg_tan_delta_C']:.2f} °C</b> at "
            f"{d['frequency_Hz']:.3g} Hz (tan δ = {d['tan_delta_max']:.3f}); loss-modulus maximum at "
            f"{d['tg_loss_modulus_C']:.2f} °C.</p>")
    return ReportSection(title="Glass transition (DMA temperature sweep)", html=html,
                         figures=list(plot(result).items()), tables=[("Peaks", result.tables["peaks"])], order=10)


ANALYSIS = Analysis(
    name="glass_transition",
    function=glass_transition,
    version="1",
    description="Tg from the tan(delta) and loss-modulus peaks of DMA temperature sweeps",
    inputs=("dma.temperature_sweep",),
    parameters=(Parameter("window", 3, "", "points on each side of the maximum in the parabola fit", type="int"),),
    plot=plot,
    report=report,
    headline=(Headline("tg_tan_delta_C", "Tg (tan δ peak)"), Headline("tg_loss_modulus_C", "Tg (G'' peak)"),
              Headline("tan_delta_max", "tan δ at its peak")),
    captions={'tan_delta_peak': 'tan δ against temperature with the fitted peak (Tg)'},
)


@hookimpl
def register_analyses():
    return [ANALYSIS]
