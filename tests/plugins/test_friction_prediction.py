"""friction_prediction on the sample data: a scene with the multi-indenter runs of the four
conditions, whose predicted friction must match the generator's documented truth
(``labfric.samplegen.tribometer``, its hysteresis from the independent reference
``labfric.samplegen.hysteresis_truth``) within the prediction's interval;
conditions in scenes, reuse of stored results, and bad input."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from labfric.samplegen import tribometer as truth

CONDITIONS = {"dry": "dry", "water": "water", "water_soap": "water+soap", "soap": "soap"}

SCENE = """
[scene]
name = "prediction test"
[material]
name = "H-CB40"
[substrate]
name = "aluminium multi-indenter"
profile = "multi-indenter"
[conditions]
temperature_C = 20.0
pressure_Pa = 0.26e6
speeds_m_s = [1e-4, 1e-3, 1e-2, 1e-1]
[conditions."water+soap"]
liquid = "water+soap5%"
[[inputs]]
id = "dma"
file = "ares_lims_frequency_sweeps.txt"
{inputs}
[steps.mastering]
inputs = ["dma"]
params = {{ reference_temperature = 20.0, shift_model = "wlf+arrhenius" }}
[steps.prony]
[steps.hysteresis]
inputs = []
{steps}
[steps.adhesion_mi]
analysis = "adhesion"
results = {{ friction_curve = "friction_dry" }}
[steps.spreading]
params = {{ interfacial = "thesis" }}
[steps.dewetting]
[steps.prediction]
analysis = "friction_prediction"
"""


def _run(registry, scene, out):
    """The scene without report.html / results.xlsx (figures cost seconds; tested elsewhere)."""
    from labfric.runner import run_scene

    outcome = run_scene(registry, scene, out=str(out), report=False, progress=False)
    _OUTCOMES[str(Path(scene).parent)] = outcome
    return outcome.results_json


_OUTCOMES: dict = {}


@pytest.fixture(scope="module")
def scene_run(tmp_path_factory, registry):
    """The scene run once (mastering, prony, the spectral hysteresis: a few seconds)."""
    base = tmp_path_factory.mktemp("prediction")
    samples = Path(__file__).resolve().parents[2] / "sample_data"
    shutil.copyfile(samples / "ares_lims_frequency_sweeps.txt", base / "ares_lims_frequency_sweeps.txt")
    inputs, steps = [], []
    for key, cond in CONDITIONS.items():
        name = truth.prediction_file_name("multi_indenter", cond)
        shutil.copyfile(samples / name, base / name)
        inputs.append(f'[[inputs]]\nid = "run_{key}"\nfile = "{name}"\ncondition = "{cond}"')
        steps.append(f'[steps.friction_{key}]\nanalysis = "friction_curve"\ninputs = ["run_{key}"]')
        if key != "dry":
            # every lubricant's alpha predicted by the dewetting step's squeeze-out model
            steps.append(f'[steps.wet_{key}]\nanalysis = "wet_adhesion"\n'
                         f'results = {{ adhesion = "adhesion_mi", friction_curve = "friction_{key}" }}')
    (base / "scene.toml").write_text(SCENE.format(inputs="\n".join(inputs), steps="\n".join(steps)))
    return base, _run(registry, base / "scene.toml", base / "out")


def test_the_scenes_hysteresis_matches_the_independent_reference(scene_run):
    """The scene's spectral hysteresis (on the Prony series fitted to the DMA export) against the
    generator's truth, which is now the independent time-march reference on the thesis' Table 18
    series (``samplegen.hysteresis_truth``): within the solver's and the reference's error
    estimates plus 0.5 % for the Prony fit to noisy DMA data (measured: 0.13 % at most in mu)."""
    _, res = scene_run
    h = res["results"]["hysteresis"]
    t = truth.HYSTERESIS_TRUTH["multi_indenter"]
    assert t["method"].startswith("labfric.samplegen.hysteresis_truth")
    assert h["speeds_m_s"] == list(t["speeds_m_s"])
    for got, want, err, ref_err in zip(h["mu_hys"], t["mu_hys"], h["error_estimate_per_speed"], t["mu_error_estimate"]):
        assert got == pytest.approx(want, rel=err + ref_err + 0.005)
    # the contact fraction: the solver's estimate for it, the reference's (it counts grid points)
    for got, want, ref_err in zip(h["contact_area_fraction"], t["contact_area_fraction"], t["area_error_estimate"]):
        assert got == pytest.approx(want, rel=h["contact_area_error_estimate"] + ref_err + 1 / t["points"] / want)
    # the adhesion truth's modulus step is the thesis' 1/g_inf; the scene fits g_inf from the DMA
    # export (the model's step): within 3 % of Table 18's, and PRONY_G_INF records that fit
    assert res["results"]["prony"]["g_inf"] == pytest.approx(truth.THESIS_G_INF, rel=0.03)
    assert res["results"]["prony"]["g_inf"] == pytest.approx(truth.PRONY_G_INF, rel=1e-6)


def test_adhesion_fit_recovers_the_generators_parameters(scene_run):
    """The dry run is heated by its own friction (the generator's documented heating): the adhesion
    step fits the isothermal law and carries the heating; the prediction's thermal refit recovers
    the generator's parameters."""
    _, res = scene_run
    a = res["results"]["adhesion_mi"]
    assert a["condition"] == "dry" and not a["undetermined"]
    refit = res["results"]["prediction"]["adhesion_thermal"]
    for key, value in (("tau_s0_Pa", truth.TAU_S0_PA), ("v_c_m_s", truth.V_C_M_S), ("n", truth.N_EXPONENT)):
        lo, hi = refit["ci95"][key]
        assert lo <= value <= hi, key


def test_prediction_matches_the_truth_within_solver_error_plus_fit_interval(scene_run):
    _, res = scene_run
    p = res["results"]["prediction"]
    by_name = {c["name"]: c for c in p["conditions"]}
    assert list(by_name) == ["dry", "water", "water+soap", "soap"]
    for name in ("dry", "water+soap"):
        for pt in by_name[name]["points"]:
            want = float(truth.mu_condition_truth("multi_indenter", name, pt["speed_m_s"]))
            half = (pt["mu_predicted_hi"] - pt["mu_predicted_lo"]) / 2
            assert abs(pt["mu_predicted"] - want) <= half, (name, pt["speed_m_s"])
    # soap: the truth has 5 % less hysteresis than the model's alpha = 0 says (documented)
    soap = by_name["soap"]
    assert soap["max_relative_error"] == pytest.approx(1 / truth.SOAP_HYSTERESIS_FACTOR - 1, abs=0.03)
    # water: the measured alpha (Eq. 114) is the truth's; the curve itself uses the predicted one
    water = {r["speed_m_s"]: r for r in res["results"]["wet_water"]["alpha"]}
    for v, row in water.items():
        assert row["alpha_measured"] == pytest.approx(float(truth.alpha_truth("water", v)), abs=0.04)
    assert by_name["water"]["alpha_source"].startswith("predicted")
    # shares: hysteresis alone in water + soap
    assert all(pt["hysteresis_share"] == pytest.approx(1.0) for pt in by_name["water+soap"]["points"])


def test_conditions_reach_measurements_and_results(scene_run):
    _, res = scene_run
    assert res["results"]["friction_water"]["_info"]["condition"] == "water"
    assert res["results"]["wet_water_soap"]["liquid"] == "water+soap5%"   # from [conditions."water+soap"]
    assert res["results"]["prediction"]["_info"]["upstream"]["adhesion@adhesion_mi"] == "adhesion_mi"


def test_unchanged_rerun_and_a_changed_wet_run_recompute_only_the_wet_steps(scene_run, tmp_path, registry):
    base, _ = scene_run
    work = tmp_path / "scene"
    shutil.copytree(base, work)
    again = _run(registry, work / "scene.toml", work / "out")
    assert again["executed_steps"] == []
    # the water run replaced by another (content changes): only what depends on it runs
    water = work / truth.prediction_file_name("multi_indenter", "water")
    shutil.copyfile(work / truth.prediction_file_name("multi_indenter", "water+soap"), water)
    changed = _run(registry, work / "scene.toml", work / "out")
    assert changed["executed_steps"] == ["friction_water", "wet_water", "prediction"]
    assert changed["executed_reads"] == ["read:run_water"]


def test_only_friction_curve_runs_no_solver_step(cli, tmp_path, samples):
    out = tmp_path / "out"
    r = cli("run", samples / "scene.toml", "--out", out, "--only", "friction_curve", "--json")
    assert r.code == 0
    res = json.loads((out / "results.json").read_text())
    assert res["executed_steps"] == ["friction_curve"]
    assert res["plan"] == ["read:friction", "friction_curve"]


def test_prediction_without_a_dry_measurement_exits_2(cli, tmp_path):
    hys = {"speeds_m_s": [1e-3, 1e-2], "mu_hys": [0.03, 0.05], "contact_area_fraction": [0.1, 0.09],
           "pressure_Pa": 0.26e6, "_info": {"provides": "hysteresis", "step": "hysteresis"}}
    (tmp_path / "hys.json").write_text(json.dumps(hys))
    out = tmp_path / "out"
    r = cli("analyze", "friction_prediction", tmp_path / "hys.json", "--out", out)
    assert r.code == 2
    assert "no dry adhesion result" in r.err and len(r.err.strip().splitlines()) == 1
    assert not out.exists()


def test_scene_condition_must_be_a_name(tmp_path, samples):
    from labfric.errors import InputError
    from labfric.scene import load_scene

    path = tmp_path / "scene.toml"
    path.write_text('[[inputs]]\nid = "a"\nfile = "x.csv"\ncondition = 3\n')
    with pytest.raises(InputError, match="condition must be a name"):
        load_scene(path)



def test_report_sections_lead_with_the_prediction(scene_run, registry):
    base, _ = scene_run
    outcome = _OUTCOMES[str(base)]
    orders = {}
    for step in ("prediction", "adhesion_mi", "wet_water", "friction_dry"):
        r = outcome.results[step]
        sec = registry.analysis(r.info["analysis"]).report(r)
        assert sec.figures and sec.tables
        orders[step] = sec.order
    assert orders["prediction"] < min(o for s, o in orders.items() if s != "prediction")
    errors = outcome.results["prediction"].tables["errors"]
    assert list(errors.columns[:4]) == ["condition", "points", "RMS relative error (%)", "max relative error (%)"]
    assert errors["RMS relative error (%)"].dtype.kind == "f"   # numbers, not text, in results.xlsx


def test_a_miss_beyond_both_uncertainties_is_counted_per_speed():
    """|pred - meas| > half + 1.96 sd: hand numbers on either side of the bound."""
    from labfric.plugins.friction_prediction import Z95, _miss_warning, outside_uncertainty

    pred = np.array([1.00, 1.00, 1.00, 1.00])
    half = np.array([0.05, 0.05, 0.05, 0.05])
    sd = np.array([0.01, 0.01, 0.0, np.nan])  # a missing scatter counts as none
    meas = np.array([1.0 - 0.05 - Z95 * 0.01 + 1e-6, 1.0 + 0.05 + Z95 * 0.01 + 1e-3, 1.06, 0.949])
    assert outside_uncertainty(pred, half, meas, sd).tolist() == [False, True, True, True]
    v = np.array([1e-4, 1e-3, 1e-2, 1e-1])
    rel = (pred - meas) / meas
    rms = float(np.sqrt(np.mean(rel ** 2)))
    text = _miss_warning("water", v, np.array([False, True, True, True]), rel, rms, np.ones(4), np.full(4, 0.35))
    assert text.startswith("water: the prediction misses the measurement beyond both uncertainties at 3 of 4 speeds")
    assert "alpha predicted 1.00 against 0.35" in text
    assert _miss_warning("dry", v, np.array([False, True, True, False]), rel, rms, np.ones(4), None) is None  # half: quiet


def test_each_condition_that_misses_its_measurement_says_so(scene_run):
    """The warning is there exactly for the conditions whose points lie outside both uncertainties at
    more than half of the speeds, recomputed here from the points themselves."""
    _, res = scene_run
    p = res["results"]["prediction"]
    for c in p["conditions"]:
        pts = c["points"]
        outside = sum(abs(q["mu_predicted"] - q["mu_measured"])
                      > (q["mu_predicted_hi"] - q["mu_predicted"]) + 1.959963984540054 * (q["mu_measured_std"] or 0.0)
                      for q in pts)
        assert c["speeds_outside_uncertainty"] == outside
        warned = any(w.startswith(f"{c['name']}: the prediction misses the measurement") for w in p["warnings"])
        assert warned == (2 * outside > len(pts)), c["name"]
    assert c["name"] == "soap"
