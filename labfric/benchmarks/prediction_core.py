"""The prediction once hysteresis results exist (adhesion fit, alpha, friction_prediction; target
< 50 ms together), and the demo scene's run time with and without the prediction steps (target:
within 1.5x).

The core runs on the sample generator's truth (``labfric.samplegen.tribometer``): the multi-indenter's
hysteresis, dry friction with 1 % noise at seven speeds and the three lubricated conditions, so
the table also gives the fitted parameters against the truth. The demo part runs
``sample_data/scene.toml`` twice from an empty results store (30-80 s each; skipped with --quick):
once as it is, once without the steps and inputs after its "the prediction" marker.
"""

from __future__ import annotations

import re
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from labfric.bench import Table, timed

MARKER = "# --- the prediction (issue 12)"


def _core_inputs(seed: int = 7, heated: bool = True):
    """The truth's runs with 1 % noise. ``heated=False``: the dry run without its frictional heating,
    the truth an isothermal fit (no thermal data here) can recover; the modulus step is the truth's
    own (Table 18's g_inf), as a fit of the adhesion law is judged on its law, not on the Prony fit."""
    from labfric.analysis import Result
    from labfric.samplegen import tribometer as truth

    t = truth.HYSTERESIS_TRUTH["multi_indenter"]
    hys = Result(data={"speeds_m_s": list(t["speeds_m_s"]), "mu_hys": list(t["mu_hys"]),
                       "contact_area_fraction": list(t["contact_area_fraction"]),
                       "error_estimate_per_speed": [0.005] * 4, "pressure_Pa": truth.NOMINAL_PRESSURE_PA,
                       "temperature": {"temperature_C": 20.0}}, info={"step": "hysteresis"})
    rng = np.random.default_rng(seed)
    v = np.array(truth.PREDICTION_SPEEDS_M_S)
    runs = {}
    for cond in truth.PREDICTION_CONDITIONS:
        mu = truth.mu_condition_truth("multi_indenter", cond, v, thermal=heated) * (1 + 0.01 * rng.standard_normal(len(v)))
        runs[cond] = Result(data={"summary": [{"speed_m_s": float(a), "mu": float(b), "mu_std": 0.01 * float(b)}
                                              for a, b in zip(v, mu)], "temperature_C": 20.0},
                            info={"step": f"friction_{cond}", "condition": cond})
    prony = Result(data={"g_inf": truth.PRONY_G_INF if heated else truth.THESIS_G_INF})
    return hys, runs, prony


def _predict(hys, runs, prony):
    from labfric.analysis import Inputs, Result
    from labfric.plugins.adhesion import ANALYSIS as ADH
    from labfric.plugins.friction_prediction import ANALYSIS as PRED
    from labfric.plugins.wet_adhesion import ANALYSIS as WET

    adh = ADH.function(Inputs(results={"hysteresis": hys, "friction_curve": runs["dry"], "prony": prony}),
                       ADH.resolve_parameters({}))
    adh.info = {"step": "adhesion", "upstream": {"hysteresis": "hysteresis"}}
    results = {"hysteresis": hys, "adhesion@adhesion": adh}
    for cond in ("water", "water+soap", "soap"):
        w = WET.function(Inputs(results={"adhesion": adh, "friction_curve": runs[cond]}), WET.resolve_parameters({}))
        w.info = {"step": f"wet_{cond}", "upstream": {"adhesion": "adhesion"}}
        results[f"wet_adhesion@wet_{cond}"] = w
    pred = PRED.function(Inputs(results=results), PRED.resolve_parameters({}))
    assert isinstance(pred, Result)
    return adh, pred


def _core(quick: bool) -> Table:
    from labfric.samplegen import tribometer as truth

    hys, runs, prony = _core_inputs(heated=False)  # no thermal data: the isothermal truth
    _predict(hys, runs, prony)  # imports (scipy.optimize, stats) outside the timing
    (adh, pred), seconds = timed(lambda: _predict(hys, runs, prony), repeat=3 if quick else 10)
    table = Table("Prediction once hysteresis exists: adhesion fit + 3 x wet_adhesion + friction_prediction "
                  f"(best of {3 if quick else 10}; target < 50 ms)",
                  ["quantity", "truth", "fitted", "ci95_low", "ci95_high", "time_ms"])
    d = adh.data
    for name, key, value in (("tau_s0 (Pa)", "tau_s0_Pa", truth.TAU_S0_PA), ("v_c (m/s)", "v_c_m_s", truth.V_C_M_S),
                             ("n", "n", truth.N_EXPONENT)):
        lo, hi = d["ci95"][key]
        table.add(name, value, d[key], lo, hi, "")
    table.add("all together", "", "", "", "", 1e3 * seconds)
    table.target("prediction under 50 ms (best wall time)", seconds < 0.050, f"{1e3 * seconds:.0f} ms")
    inside = all(d["ci95"][key][0] <= value <= d["ci95"][key][1]
                 for key, value in (("tau_s0_Pa", truth.TAU_S0_PA), ("v_c_m_s", truth.V_C_M_S), ("n", truth.N_EXPONENT)))
    table.target("every true parameter inside its fitted 95 % interval", inside)
    errors = {c["name"]: c["rms_relative_error"] for c in pred.data["conditions"]}
    table.notes.append("RMS relative error per condition (alpha measured fallback, no wetting analyses here): "
                       + ", ".join(f"{k} {100 * v:.2f} %" for k, v in errors.items()))
    return table


def _scene_without_prediction(scene: Path, folder: Path) -> Path:
    text = scene.read_text(encoding="utf-8")
    head = text.split(MARKER, 1)[0]
    base = scene.parent

    def absolute(match):
        return f'{match.group(1)}file = "{(base / match.group(2)).as_posix()}"'

    out = folder / "scene_without_prediction.toml"
    # only the inputs' own `file` keys (not e.g. `profile = "..."`)
    out.write_text(re.sub(r'(?m)^(\s*)file = "([^"]+)"', absolute, head), encoding="utf-8")
    return out


def _demo() -> Table:
    from labfric.registry import build_registry
    from labfric.runner import run_scene
    from labfric.sample import sample_dir

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = build_registry()
    scene = Path(sample_dir()) / "scene.toml"
    table = Table("Demo scene from an empty results store, with and without the prediction (target: <= 1.5x)",
                  ["scene", "steps_executed", "failed", "run_s"])
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        without = _scene_without_prediction(scene, tmp)
        times = {}
        for label, path, out in (("without prediction", without, tmp / "a"), ("with prediction", scene, tmp / "b")):
            t0 = time.perf_counter()
            outcome = run_scene(reg, path, out=str(out), progress=False)
            times[label] = time.perf_counter() - t0
            if outcome.failed:
                table.notes.append(f"{label}: failed steps {', '.join(outcome.failed)}")
            table.add(label, len(outcome.executed), len(outcome.failed), times[label])
    ratio = times["with prediction"] / times["without prediction"]
    table.add("ratio", "", "", ratio)
    table.target("the prediction adds at most half the scene's run time (ratio <= 1.5)", ratio <= 1.5, f"{ratio:.2f}x")
    return table


def run(quick: bool = False) -> list[Table]:
    tables = [_core(quick)]
    if quick:
        t = Table("Demo scene with and without the prediction", ["scene", "run_s"])
        t.notes.append("skipped with --quick (two demo runs of 30-80 s each)")
        t.target("the prediction adds at most half the scene's run time (ratio <= 1.5)", None, "not run with --quick")
        tables.append(t)
    else:
        tables.append(_demo())
    return tables
