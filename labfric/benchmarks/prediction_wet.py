"""The wet prediction (issue 18): the squeeze-out model's run time per alpha(v) curve and its error
against the synthetic truth of the demo's wet runs (``labfric.samplegen.tribometer.alpha_truth``,
written from the thesis' reported behaviour, independent of the model), per substrate.

It runs the sample scene's wet chain (hysteresis of both substrates, spreading, dewetting, wet
adhesion, friction_prediction; 30-60 s from an empty store) once; with --quick only the
multi-indenter's. Targets: an alpha curve (13 speeds, 3 lubricants) in < 50 ms; the issue's
done-when figures: water RMS relative error of the predicted friction < 15 % per substrate,
alpha(0.1 m/s) < alpha(0.1 mm/s) / 2 on the multi-indenter, a flatter fall on granite (its ratio
alpha(0.1 m/s) / alpha(0.1 mm/s) above the multi-indenter's) that still falls (alpha(0.1 m/s) <
alpha(0.1 mm/s), the thesis' "flatter trend"), water + soap within 10 %. A note per substrate gives
the texture's drained share and the real contact in sealed patches at the ends of the speed range, and
alpha there with the micro crests fixed in the substrate frame (the default) and travelling with the
rubber (``micro_frame = rubber``; squeeze_out point 10).
"""

from __future__ import annotations

import math
import tempfile
import warnings
from pathlib import Path

import numpy as np

from labfric.bench import Table, timed

SUBSTRATES = {"multi_indenter": ("hysteresis", "dewetting", "prediction_mi"),
              "granite": ("hysteresis_granite", "dewetting_granite", "prediction_granite")}


def _curve_time(result_hys, result_dew, quick: bool, step_params: dict | None = None) -> tuple[float, float]:
    """Best wall time (s) of one dewetting step's alpha curves on an existing hysteresis result, with
    the scene step's own parameters (e.g. its texture drainage), and the time of a first call with the
    texture's tables emptied (``squeeze_rough``'s drain tables and band tables, kept per process)."""
    from labfric.analysis import Inputs
    from labfric.models import squeeze_rough
    from labfric.plugins.dewetting import ANALYSIS

    params = ANALYSIS.resolve_parameters({**(step_params or {}), "speeds": [1e-4, 1e-3, 1e-2, 1e-1]})
    inputs = Inputs(results={"hysteresis": result_hys, **result_dew})
    squeeze_rough.clear_tables()
    _, first = timed(lambda: ANALYSIS.function(inputs, params), repeat=1)
    _, seconds = timed(lambda: ANALYSIS.function(inputs, params), repeat=3 if quick else 10)
    return seconds, first


def _held_modulus_note(result_hys, result_dew, step_params: dict | None, rows: list) -> str:
    """Granite's drained share with the band's E* held at its value at the slowest and at the fastest
    speed (``storage_modulus`` = E* (1 - nu^2): then E' is the same at every frequency), the same
    patches: what separates the band's stiffening from contact time against drain time (issue 18,
    point 2; squeeze_out docstring point 7)."""
    from labfric.analysis import Inputs
    from labfric.plugins.dewetting import ANALYSIS

    speeds = [1e-4, 1e-3, 1e-2, 1e-1]
    parts = []
    for row in (rows[0], rows[-1]):
        E = row.get("band_modulus_Pa")
        if not E:
            return "granite: no self-affine band (band_modulus_Pa), no held-modulus comparison"
        params = ANALYSIS.resolve_parameters({**(step_params or {}), "speeds": speeds, "liquid": "water",
                                              "storage_modulus": E * (1.0 - 0.5 ** 2), "poisson": 0.5})
        held = ANALYSIS.function(Inputs(results={"hysteresis": result_hys, **result_dew}), params)
        points = held.data["points"]
        nearest = [min(points, key=lambda r: abs(math.log(r["speed_m_s"] / v))) for v in speeds]
        parts.append(f"E* held at {E / 1e6:.3g} MPa (its value at {row['speed_m_s']:.3g} m/s): "
                     + ", ".join(f"{r['drained_share']:.3f}" for r in nearest))
    return ("granite, water: drained share at 0.1, 1, 10, 100 mm/s with the band's E* held, the same patches: "
            + "; ".join(parts))


def _frame_note(name: str, result_hys, result_dew, step_params: dict | None, water) -> str:
    """alpha at the ends of the speed range with the finer scale's crests fixed in the substrate frame
    (the default) and travelling with the rubber (``micro_frame = rubber``, the model before dewetting
    v13): what the frame of the micro contacts does (issue 18 question 1; squeeze_out point 10)."""
    from labfric.analysis import Inputs
    from labfric.plugins.dewetting import ANALYSIS

    params = ANALYSIS.resolve_parameters({**(step_params or {}), "speeds": [1e-4, 1e-1], "liquid": "water",
                                          "points_per_decade": 0, "micro_frame": "rubber"})
    moving = ANALYSIS.function(Inputs(results={"hysteresis": result_hys, **result_dew}), params)
    a = moving.data["alpha_predicted"]["water"]
    return (f"{name}, water: alpha at 0.1 mm/s -> 0.1 m/s {water[0]:.3f} -> {water[-1]:.3f} with the micro crests "
            f"fixed in the substrate frame (default), {a[0]:.3f} -> {a[-1]:.3f} with them travelling with the "
            "rubber through the macro patch (micro_frame = rubber)")


def run(quick: bool = False) -> list[Table]:
    from labfric.registry import build_registry
    from labfric.runner import run_scene
    from labfric.sample import sample_dir
    from labfric.samplegen import tribometer as truth

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = build_registry()
    scene = Path(sample_dir()) / "scene.toml"
    names = ["multi_indenter"] if quick else list(SUBSTRATES)
    table = Table("Wet prediction: squeeze-out alpha(v) per substrate against the synthetic truth "
                  f"({'multi-indenter only, --quick' if quick else 'both substrates'})",
                  ["substrate", "condition", "alpha_0.1mm_s", "alpha_100mm_s", "alpha_truth_0.1mm_s",
                   "alpha_truth_100mm_s", "rms_alpha_error", "rms_mu_rel_error_%", "curve_ms", "first_curve_ms"])
    with tempfile.TemporaryDirectory() as tmp:
        outcome = run_scene(reg, scene, out=tmp, only=[SUBSTRATES[n][2] for n in names], report=False,
                            progress=False, jobs=1)
        res = outcome.results
        falls = {}
        for name in names:
            hys_step, dew_step, pred_step = SUBSTRATES[name]
            dew = res[dew_step]
            # the results the scene's dewetting step used (granite: its roughness, the self-affine band)
            extras = {k: res[k] for k in ("spreading", "prony") if k in res}
            if name == "granite" and "roughness" in res:
                extras["roughness"] = res["roughness"]
            import tomllib

            step_params = (tomllib.loads(scene.read_text()).get("steps", {}).get(dew_step, {}) or {}).get("params")
            seconds, first = _curve_time(res[hys_step], extras, quick, step_params)
            ms, first_ms = 1e3 * seconds, 1e3 * first
            pred = {c["name"]: c for c in res[pred_step].data["conditions"]}
            v = np.asarray(dew.data["speeds_m_s"], float)
            for cond, liquid in (("water", "water"), ("water+soap", "water+soap5%"), ("soap", "soap")):
                a = np.asarray(dew.data["alpha_predicted"][liquid], float)
                want = truth.alpha_truth(cond, v, name)
                rms = float(math.sqrt(np.mean((a - want) ** 2)))
                err = pred[cond]["rms_relative_error"]
                table.add(name, cond, a[0], a[-1], float(want[0]), float(want[-1]), rms, 100 * err, ms, first_ms)
                if cond == "water":
                    table.target(f"{name}: water RMS error < 15 %", err < 0.15, f"{100 * err:.1f} %")
                    if name == "multi_indenter":
                        table.target("multi-indenter: alpha(0.1 m/s) < alpha(0.1 mm/s) / 2", a[-1] < a[0] / 2,
                                     f"{a[-1]:.3f} vs {a[0]:.3f}")
                if cond == "water+soap":
                    table.target(f"{name}: water + soap RMS error < 10 %", err < 0.10, f"{100 * err:.1f} %")
            table.target(f"{name}: alpha curves of 3 lubricants < 50 ms", ms < 50, f"{ms:.1f} ms")
            water = np.asarray(dew.data["alpha_predicted"]["water"], float)
            falls[name] = (float(water[0]), float(water[-1]))
            rows = [r for r in dew.data["points"] if r["liquid"] == "water"]
            table.notes.append(_frame_note(name, res[hys_step], extras, step_params, water))
            if name == "granite":
                table.notes.append(_held_modulus_note(res[hys_step], extras, step_params, rows))
            # what the texture's drainage does at the ends (issue 18, point 2: granite's rise with speed)
            table.notes.append(f"{name}, water: drained share {rows[0]['drained_share']:.3f} -> "
                               f"{rows[-1]['drained_share']:.3f}, real contact in sealed patches "
                               f"{rows[0].get('sealed_share', 0.0):.3f} -> {rows[-1].get('sealed_share', 0.0):.3f} "
                               f"from {rows[0]['speed_m_s']:.3g} to {rows[-1]['speed_m_s']:.3g} m/s")
        if len(falls) == 2:
            (m0, m1), (g0, g1) = falls["multi_indenter"], falls["granite"]
            flatter = g1 / g0 > m1 / m0 if g0 > 0 and m0 > 0 else False
            table.target("granite flatter: alpha(0.1 m/s) / alpha(0.1 mm/s) above the multi-indenter's", flatter,
                         f"{g1 / g0 if g0 else float('nan'):.2f} vs {m1 / m0 if m0 else float('nan'):.2f} "
                         f"(falls by {g0 - g1:.3f} vs {m0 - m1:.3f})")
            # the thesis' granite is flatter AND falls ("a flatter trend"; the squeeze-out time shortens)
            table.target("granite falls: alpha(0.1 m/s) < alpha(0.1 mm/s)", g1 < g0, f"{g1:.3f} vs {g0:.3f}")
    table.notes.append("alpha_* from the dewetting step (13 speeds); rms_mu_rel_error from friction_prediction "
                       "(alpha_source = predicted) against the generated wet runs; curve_ms the best of 3 (10 in "
                       "full) calls of the step, first_curve_ms one call after emptying squeeze_rough's drain and "
                       "band tables (what a new process pays once per substrate)")
    return [table]
