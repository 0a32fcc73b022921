"""Dewetting speed v_d = S^2 / (h_min eta E') with Hamrock & Dowson's soft-EHL h_min
(plugins/dewetting.py, labfric.models.surface_physics.hamrock_dowson_soft_min_film).

Truths: the formulas evaluated by hand here, the Prony series sum written out, a power-law master
curve (exact under log-log interpolation), the WLF shift.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from labfric.analysis import Inputs, Result
from labfric.errors import InputError
from labfric.plugins.dewetting import ANALYSIS
from labfric.models.surface_physics import effective_modulus, hamrock_dowson_soft_min_film
from labfric.models.viscoelastic import PronySeries

SCENE = {"material": {"name": "H-CB40"},
         "substrate": {"profile": "sine:wavelength=2e-3,amplitude=1e-3,tip_radius=210e-6"},
         "conditions": {"speeds_m_s": [1e-4, 1e-3, 1e-2, 1e-1], "pressure_Pa": 0.26e6, "temperature_C": 20.0,
                        "lubricant": "water"}}


def run(scene=SCENE, results=None, **params):
    return ANALYSIS.function(Inputs(scene=scene, results=results or {}),
                             ANALYSIS.resolve_parameters(params, scene))


def test_hamrock_dowson_soft_ehl_formula_by_hand():
    eta, u, E, R, w, k = 1e-3, 0.05, 2e7, 5e-3, 0.5, 1.0
    U = eta * u / (E * R)
    W = w / (E * R * R)
    expected = R * 7.43 * (1 - 0.85 * math.exp(-0.31 * k)) * U ** 0.65 * W ** -0.21
    film = hamrock_dowson_soft_min_film(eta, u, E, R, w, k)
    assert film.h_min_m == pytest.approx(expected, rel=1e-12)
    assert film.contact_radius_m == pytest.approx((3 * w * R / (2 * E)) ** (1 / 3), rel=1e-12)
    # the exponents: h ~ u^0.65, h ~ w^-0.21
    assert hamrock_dowson_soft_min_film(eta, 2 * u, E, R, w).h_min_m / film.h_min_m == pytest.approx(2 ** 0.65)
    assert hamrock_dowson_soft_min_film(eta, u, E, R, 2 * w).h_min_m / film.h_min_m == pytest.approx(2 ** -0.21)
    assert effective_modulus(3e6, 0.5) == pytest.approx(2 * 3e6 / 0.75)


def test_dewetting_speed_by_hand_with_a_constant_modulus():
    E, S, eta = 5e6, -41.88, 1e-3
    r = run(storage_modulus=E, spreading_coefficient=S, viscosity=eta, asperity_load=0.01, asperity_radius=2e-3)
    for p in r.data["points"]:
        film = hamrock_dowson_soft_min_film(eta, p["speed_m_s"] / 2, 2 * E / (1 - 0.25), 2e-3, 0.01)
        assert p["h_min_m"] == pytest.approx(film.h_min_m, rel=1e-12)
        assert p["dewetting_speed_m_s"] == pytest.approx((S * 1e-3) ** 2 / (film.h_min_m * eta * E), rel=1e-12)
    assert r.data["speeds_m_s"] == SCENE["conditions"]["speeds_m_s"]
    assert r.data["wavelength_m"] == 2e-3
    # v_d falls with speed as h_min ~ v^0.65 grows
    vd = r.data["dewetting_speed_m_s"]["water"]
    assert all(a > b for a, b in zip(vd, vd[1:]))


def test_modulus_from_the_prony_result_at_f_equal_v_over_lambda():
    series = PronySeries.from_table18("H-CB40")
    r = run(results={"prony": Result(data=series.to_dict())}, spreading_coefficient=-40.0, viscosity=1e-3)
    for p in r.data["points"]:
        omega = 2 * math.pi * p["speed_m_s"] / 2e-3
        g_storage = series.G0 * (series.g_inf + sum(g * (omega * t) ** 2 / (1 + (omega * t) ** 2)
                                                    for g, t in zip(series.g, series.tau)))
        assert p["storage_modulus_Pa"] == pytest.approx(3.0 * g_storage, rel=1e-9)  # E = 2 (1 + 0.5) G


def test_modulus_from_a_master_curve_with_wlf_shift():
    # G'(f) = 1e6 (f / 1 Hz)^0.2, exact under log-log interpolation
    f = np.logspace(-3, 6, 40)
    curve = [{"frequency_Hz": x, "storage_modulus_Pa": 1e6 * x ** 0.2} for x in f]
    mastering = Result(data={"master_curve": curve, "reference_temperature_C": 20.0, "wlf": {"C1": 8.0, "C2": 120.0}})
    r = run(results={"mastering": mastering}, spreading_coefficient=-40.0, viscosity=1e-3, temperature=20.0)
    for p in r.data["points"]:
        assert p["storage_modulus_Pa"] == pytest.approx(3e6 * (p["frequency_Hz"]) ** 0.2, rel=1e-9)
    warm = run(results={"mastering": mastering}, spreading_coefficient=-40.0, viscosity=1e-3, temperature=40.0)
    aT = 10 ** (-8.0 * 20.0 / (120.0 + 20.0))
    for p in warm.data["points"]:
        assert p["storage_modulus_Pa"] == pytest.approx(3e6 * (aT * p["frequency_Hz"]) ** 0.2, rel=1e-9)
    young = run(results={"mastering": mastering}, spreading_coefficient=-40.0, viscosity=1e-3, modulus="young")
    assert young.data["storage_modulus_Pa"][0] == pytest.approx(r.data["storage_modulus_Pa"][0] / 3.0)


def test_spreading_result_gives_one_curve_per_liquid(tmp_path):
    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88},
                                         {"liquid": "water+soap5%", "spreading_coefficient_mN_m": -19.0}]})
    oil = Result(data={"systems": [{"liquid": "oil", "spreading_coefficient_mN_m": -5.0}]})
    with pytest.raises(InputError, match="viscosity of 'oil'"):
        run(results={"spreading": oil}, storage_modulus=5e6)
    table = tmp_path / "lubricants.csv"
    table.write_text("liquid,gamma_total_mN_m,gamma_dispersive_mN_m,gamma_polar_mN_m,viscosity_Pa_s\n"
                     "water+soap5%,30,20,10,1.1e-3\n")
    r = run(results={"spreading": spreading}, storage_modulus=5e6, liquid_table=str(table))
    vd = r.data["dewetting_speed_m_s"]
    assert set(vd) == {"water", "water+soap5%"}
    # same h_min apart from viscosity; v_d ~ S^2 / eta^1.65
    ratio = (41.88 / 19.0) ** 2 * (1.1e-3 / 1.002e-3) ** 1.65
    assert vd["water"][0] / vd["water+soap5%"][0] == pytest.approx(ratio, rel=1e-9)


def test_validity_warnings():
    # the multi-indenter: 1 N on a 210 um tip is far beyond a small-strain Hertz contact
    r = run(storage_modulus=7e6, spreading_coefficient=-41.88, viscosity=1e-3)
    assert any("Hertz contact radius" in w for w in r.warnings)
    assert not any(p["within_validity"] for p in r.data["points"])
    # a large smooth ball under a light load in water is inside all three checks
    r = run(storage_modulus=7e6, spreading_coefficient=-10.0, viscosity=1e-3, asperity_radius=10e-3,
            asperity_load=0.05)
    assert not r.warnings
    assert all(p["within_validity"] for p in r.data["points"])
    section = ANALYSIS.report(r)
    assert section.figures and section.tables


def test_missing_inputs():
    with pytest.raises(InputError, match="storage modulus"):
        run(spreading_coefficient=-40.0, viscosity=1e-3)
    with pytest.raises(InputError, match="spreading coefficient"):
        run(storage_modulus=5e6)
    with pytest.raises(InputError, match="speeds"):
        run(scene={"substrate": SCENE["substrate"]}, storage_modulus=5e6, spreading_coefficient=-40.0)


def _hysteresis_with_one_patch(width=20e-6, pressure=8e6, period=2e-3, speeds=(1e-4, 1e-1)):
    import pandas as pd

    x = np.arange(2000) * (period / 2000)
    p = np.where(x < width - 1e-12, pressure, 0.0)
    table = pd.DataFrame({"x_m": x, **{f"pressure_Pa_v={v:.4g}": p for v in speeds}})
    return Result(data={"speeds_m_s": list(speeds)}, tables={"contact_pressure": table}, info={"step": "hysteresis"})


def test_squeeze_out_alpha_on_a_hysteresis_result_by_hand():
    from labfric.models import squeeze_out as so

    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88}]})
    r = run(results={"spreading": spreading, "hysteresis": _hysteresis_with_one_patch()}, storage_modulus=8e6,
            points_per_decade=0)
    assert r.data["model"] == "squeeze_out"
    a_m = (18.015e-3 / (998.2 * 6.02214076e23)) ** (1 / 3)
    h_r = (2 * 41.88e-3 * a_m ** 2 / 8e6) ** (1 / 3)
    t_s = 1.5 * 1.002e-3 * (10e-6) ** 2 / (2 * 8e6 * h_r ** 2)  # disc of radius 10 um, flooded start
    v_d = 41.88e-3 ** 2 / (h_r * 1.002e-3 * 8e6)
    for v, alpha in zip(r.data["speeds_m_s"], r.data["alpha_predicted"]["water"]):
        t_c = 20e-6 / v
        assert alpha == pytest.approx(float(so.patch_dry_fraction(t_c, t_s, 10e-6 / v_d)), rel=1e-6)
    assert r.data["alpha_predicted"]["water"][0] > 0.9  # 0.1 mm/s: t_c = 0.2 s >> t_s
    assert r.data["summary"] and ANALYSIS.report(r).tables


def test_squeeze_out_validity_warnings_and_missing_liquid_properties(tmp_path):
    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88},
                                         {"liquid": "oil", "spreading_coefficient_mN_m": -5.0}]})
    hys = _hysteresis_with_one_patch(pressure=2e9)  # GPa local pressure: rupture film below a molecule
    table = tmp_path / "lubricants.csv"
    table.write_text("liquid,viscosity_Pa_s\noil,0.1\n")
    with pytest.raises(InputError, match="molecular size of 'oil'"):
        run(results={"spreading": spreading, "hysteresis": hys}, storage_modulus=1e4, liquid_table=str(table))
    table.write_text("liquid,viscosity_Pa_s,density_kg_m3,molar_mass_kg_mol\noil,0.1,850,0.3\n")
    r = run(results={"spreading": spreading, "hysteresis": hys}, storage_modulus=1e4, liquid_table=str(table),
            speeds=[1e-5, 1e-3])
    text = " | ".join(r.warnings)
    assert "below one molecule" in text and "speed of sound in the liquid (1482 m/s)" in text
    assert "outside the hysteresis step's solved speeds" in text and "oil: speed of sound unknown" in text


def test_squeeze_out_micro_scale_sets_the_drained_fraction():
    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88}]})
    E = 7.5e6  # E* = 10 MPa, p* = pi E* A / lambda = 6.28 MPa for the 20 um / 4 um wave
    p_star = math.pi * E / 0.75 * 4e-6 / 20e-6
    hys = _hysteresis_with_one_patch(width=200e-6, pressure=0.5 * p_star)
    r = run(results={"spreading": spreading, "hysteresis": hys}, storage_modulus=E, speeds=[1e-7, 1e-4],
            points_per_decade=0, micro_scale="sine:wavelength=20e-6,amplitude=4e-6")
    rows = {p["speed_m_s"]: p for p in r.data["points"]}
    assert rows[1e-7]["micro_contact_share"] == pytest.approx(0.5, rel=1e-3)  # the 1000-point grid's width
    # long contact: every micro contact is dry, all of the real contact (alpha = 1), half the patch
    assert rows[1e-7]["alpha_predicted"] == pytest.approx(1.0, rel=1e-5)
    assert rows[1e-7]["dry_share_of_patch_area"] == pytest.approx(0.5, rel=1e-3)
    assert "micro scale" in r.data["scales"]
    with pytest.raises(InputError, match="micro_scale must be a sine"):
        run(results={"spreading": spreading, "hysteresis": hys}, storage_modulus=E, micro_scale="multi-indenter:micro=1")


def _roughness_power_law(hurst=0.8, prefactor=2e-3, dx=25e-6):
    """A roughness result whose PSD is exactly C1D = prefactor q^-(1+2H) over its fitted band."""
    import pandas as pd

    q = np.geomspace(2 * math.pi / 2e-3, 2 * math.pi / (4 * dx), 20)
    psd = pd.DataFrame({"profile": "p", "q_rad_m": q, "psd_m3": prefactor * q ** -(1 + 2 * hurst), "n_modes": 1})
    prof = {"profile": "p", "dx_m": dx, "psd_fit_lambda_min_m": 4 * dx, "psd_fit_lambda_max_m": 2e-3}
    return Result(data={"hurst": hurst, "profiles": [prof]}, tables={"psd": psd})


def test_squeeze_out_on_the_measured_spectrum_extended_below_the_sampling():
    from scipy.special import erf

    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88}]})
    hys = _hysteresis_with_one_patch(width=200e-6, pressure=1e6)
    # a roughness result on an analytic substrate is not its texture: one scale
    r = run(results={"spreading": spreading, "hysteresis": hys, "roughness": _roughness_power_law()},
            storage_modulus=7.5e6, speeds=[1e-7], points_per_decade=0)
    assert "one scale" in r.data["scales"]
    hys.data["substrate_scales"] = ["profile:q.txt"]  # a measured profile, not the roughness' one: warns
    r = run(results={"spreading": spreading, "hysteresis": hys, "roughness": _roughness_power_law()},
            storage_modulus=7.5e6, speeds=[1e-7], points_per_decade=0)
    assert any("comes from another profile" in w for w in r.warnings)
    hys.data["substrate_scales"] = ["profile:p"]
    r = run(results={"spreading": spreading, "hysteresis": hys, "roughness": _roughness_power_law()},
            storage_modulus=7.5e6, speeds=[1e-7, 1e-4], points_per_decade=0)
    assert not any("another profile" in w for w in r.warnings)
    # truth by hand: the band 50 um (2 dx) .. 0.5 um, slope variance (1/pi) int q^2 B q^-(1+2H) dq,
    # Persson's P = erf(sqrt(2) p / (E* s)) (plane strain), E* = 10 MPa; a long contact dries every micro contact
    qs, q1 = 2 * math.pi / 50e-6, 2 * math.pi / 0.5e-6
    s2 = 2e-3 / (math.pi * 0.4) * (q1 ** 0.4 - qs ** 0.4)
    rows = {p["speed_m_s"]: p for p in r.data["points"]}
    assert rows[1e-7]["micro_contact_share"] == pytest.approx(erf(math.sqrt(2) * 1e6 / (10e6 * math.sqrt(s2))), rel=1e-3)
    assert rows[1e-7]["alpha_predicted"] == pytest.approx(1.0, rel=1e-5)
    assert rows[1e-7]["dry_share_of_patch_area"] == pytest.approx(rows[1e-7]["micro_contact_share"], rel=1e-3)
    assert "self-affine band" in r.data["scales"] and "0.5 um" in r.data["scales"]
    with pytest.raises(InputError, match="micro_cutoff"):
        run(results={"spreading": spreading, "hysteresis": hys, "roughness": _roughness_power_law()},
            storage_modulus=7.5e6, micro_cutoff=1e-3)
    with pytest.raises(InputError, match="Hurst exponent"):
        run(results={"spreading": spreading, "hysteresis": hys, "roughness": _roughness_power_law(hurst=1.2)},
            storage_modulus=7.5e6)


def test_squeeze_out_on_the_multi_indenter_takes_its_stated_micro_wave():
    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88}]})
    E = 7.5e6
    p_star = math.pi * E / 0.75 * 4e-6 / 20e-6  # the thesis' 20 um / 8 um wave (amplitude 4 um)
    hys = _hysteresis_with_one_patch(width=200e-6, pressure=0.5 * p_star)
    hys.data.update(substrate="multi-indenter", substrate_scales=["sine:wavelength=0.002,amplitude=0.001"])
    r = run(results={"spreading": spreading, "hysteresis": hys}, storage_modulus=E, speeds=[1e-7], points_per_decade=0)
    assert r.data["points"][0]["micro_contact_share"] == pytest.approx(0.5, rel=1e-3)  # Westergaard at p*/2
    assert "stated micro wave" in r.data["scales"]


def test_squeeze_out_resolves_the_micro_contacts_along_the_hysteresis_field():
    # the step hands the hysteresis field's pressure samples to the model: a patch whose leading half
    # carries 0.1 p* and trailing half 0.6 p* gives the alpha of that profile resolved along the
    # patch, not of its mean pressure (truth: the model's hand-checked resolved evaluation,
    # tests/models/test_squeeze_out.py)
    import pandas as pd
    from labfric.models import squeeze_out as so

    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88}]})
    E = 7.5e6
    p_star = math.pi * E / 0.75 * 4e-6 / 20e-6
    k = np.arange(2000)
    x = k * 1e-6  # 2 mm period, a 400 um patch of 400 samples
    p = np.where(k < 200, 0.1 * p_star, np.where(k < 400, 0.6 * p_star, 0.0))
    hys = Result(data={"speeds_m_s": [0.07]}, tables={"contact_pressure": pd.DataFrame({"x_m": x, "pressure_Pa_v=0.07": p})},
                 info={"step": "hysteresis"})
    r = run(results={"spreading": spreading, "hysteresis": hys}, storage_modulus=E, speeds=[0.07], points_per_decade=0,
            micro_scale="sine:wavelength=20e-6,amplitude=4e-6", liquid="water", micro_frame="rubber")
    water = so.Liquid("water", r.data["points"][0]["viscosity_Pa_s"], r.data["points"][0]["molecule_m"], 1482.0, -41.88e-3)
    modulus = lambda f: np.full(np.shape(f), E)  # noqa: E731
    prof = p[p > 0]
    resolved = so.PatchSet(0.07, np.array([400e-6]), np.array([prof.mean()]), [prof])
    mean = so.PatchSet(0.07, np.array([400e-6]), np.array([prof.mean()]))
    micro = so.MicroScale(20e-6, 4e-6)
    want = so.evaluate(0.07, resolved, water, modulus, micro=micro, frame="rubber")["alpha"]
    assert r.data["alpha_predicted"]["water"][0] == pytest.approx(want, rel=1e-9)
    assert abs(want - so.evaluate(0.07, mean, water, modulus, micro=micro, frame="rubber")["alpha"]) > 5e-3  # not the mean


def test_squeeze_out_alpha_takes_the_work_ratio_of_the_spreading_result():
    """alpha = W_wet / W_dry x the dry share (squeeze_out point 8): the ratio travels from the
    spreading result; without a dry work of adhesion the step says that alpha is the dry share alone."""
    plain = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88}]})
    known = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88, "work_ratio": 0.4786,
                                      "work_of_adhesion_dry_mN_m": 87.5}]})
    hys = _hysteresis_with_one_patch()
    a = run(results={"spreading": plain, "hysteresis": hys}, storage_modulus=8e6, points_per_decade=0)
    b = run(results={"spreading": known, "hysteresis": hys}, storage_modulus=8e6, points_per_decade=0)
    assert any("dry work of adhesion is unknown" in w for w in a.warnings)
    assert not any("dry work of adhesion" in w for w in b.warnings)
    assert b.data["work_of_separation"]["water"] == {"ratio": 0.4786, "known": True, "W_dry_mN_m": 87.5,
                                                     "W_wet_mN_m": 41.88}
    for x, y in zip(a.data["alpha_predicted"]["water"], b.data["alpha_predicted"]["water"]):
        assert y == pytest.approx(0.4786 * x, rel=1e-12)
    assert b.data["alpha_predicted"]["water"][0] > 0.9 * 0.4786


def test_squeeze_out_rough_drainage_takes_the_drained_share_under_the_block():
    from labfric.models import squeeze_rough as sr

    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88}]})
    E = 7.5e6  # E* = 10 MPa: p* = 6.28 MPa for the 20 um / 4 um wave
    p_star = math.pi * E / 0.75 * 4e-6 / 20e-6
    hys = _hysteresis_with_one_patch(width=200e-6, pressure=0.5 * p_star, speeds=(1e-3, 1e-1))
    common = dict(results={"spreading": spreading, "hysteresis": hys}, storage_modulus=E, speeds=[1e-3, 1e-1],
                  points_per_decade=0, micro_scale="sine:wavelength=20e-6,amplitude=4e-6")
    with pytest.raises(InputError, match="block_length"):
        run(drainage="rough", **common)
    plain = {p["speed_m_s"]: p for p in run(**common).data["points"]}
    r = run(drainage="rough", block_length=15.2e-3, block_width=15.2e-3, **common)
    rough = {p["speed_m_s"]: p for p in r.data["points"]}
    for v in (1e-3, 1e-1):
        # the grooves drain along the crests to the block's sides (l = 7.6 mm) for 15.2 mm / v
        face = sr.sine_grooves(20e-6, 4e-6, E / 0.75)
        share = sr.drain(face, 0.5 * p_star, rough[v]["viscosity_Pa_s"], 7.6e-3).residence_mean(15.2e-3 / v)
        # the step reads it from the grooves' dimensionless drain table (squeeze_rough.DrainTable):
        # within 1e-3 of the direct integration (its own 240-point quadrature moves by up to 7e-3 at 960)
        assert rough[v]["drained_share"] == pytest.approx(share, abs=1e-3)
        # one patch: only the drained share of its dry contact can dry
        assert rough[v]["alpha_predicted"] == pytest.approx(plain[v]["alpha_predicted"] * rough[v]["drained_share"],
                                                            rel=1e-9)
        assert rough[v]["alpha_predicted"] == pytest.approx(plain[v]["alpha_predicted"] * share, abs=1e-3)
    assert rough[1e-1]["drained_share"] < rough[1e-3]["drained_share"] < 1.0
    assert plain[1e-3]["drained_share"] == 1.0
    assert "block_width / 2" in r.data["drainage"]
    # the model named in the prediction's alpha_source says the drainage is in it (and only then)
    assert "Lorenz & Persson" in r.data["model_name"] and "Lorenz & Persson" not in run(**common).data["model_name"]


def test_squeeze_out_rough_drainage_says_the_sealed_share_of_the_real_contact():
    import pandas as pd
    from scipy.special import erf, erfinv

    # two patches on the measured band of the test above (E* = 10 MPa): 100 um at 5 MPa and 200 um at 1 MPa
    x = np.arange(2000) * 1e-6
    p = np.where(x < 100e-6 - 1e-12, 5e6, np.where((x > 500e-6) & (x < 700e-6 - 1e-12), 1e6, 0.0))
    hys = Result(data={"speeds_m_s": [1e-7], "substrate_scales": ["profile:p"]},
                 tables={"contact_pressure": pd.DataFrame({"x_m": x, "pressure_Pa_v=1e-07": p})},
                 info={"step": "hysteresis"})
    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88}]})
    common = dict(results={"spreading": spreading, "hysteresis": hys, "roughness": _roughness_power_law()},
                  storage_modulus=7.5e6, speeds=[1e-7], points_per_decade=0)
    row = run(drainage="rough", block_length=15.2e-3, block_width=15.2e-3, **common).data["points"][0]
    assert row["band_modulus_Pa"] == pytest.approx(7.5e6 / (1 - 0.5 ** 2), rel=1e-12)  # E* = E' / (1 - nu^2)
    # truth by hand: Persson's contact share P = erf(sqrt(2) p / (E* s)) of each patch; the texture percolates
    # where P reaches 0.42 (Persson et al. 2012), i.e. above p_seal = erfinv(0.42) E* s / sqrt(2) = 2.7 MPa:
    # the 5 MPa patch keeps sealed pools, the 1 MPa patch is open
    qs, q1 = 2 * math.pi / 50e-6, 2 * math.pi / 0.5e-6
    s = math.sqrt(2e-3 / (math.pi * 0.4) * (q1 ** 0.4 - qs ** 0.4))
    P_hi, P_lo = erf(math.sqrt(2) * 5e6 / (10e6 * s)), erf(math.sqrt(2) * 1e6 / (10e6 * s))
    assert erfinv(0.42) * 10e6 * s / math.sqrt(2) == pytest.approx(2.7e6, rel=0.02)
    real_hi, real_lo = 100e-6 * P_hi, 200e-6 * P_lo
    assert row["sealed_share"] == pytest.approx(real_hi / (real_hi + real_lo), rel=3e-3)
    # 1.5e5 s under the block: the open patch drains to its dry contact, the sealed one at most to the share
    # where its contact percolates, 0.42 / P (the pools carry the rest of its load; the last of it forms ever
    # more slowly as the critical constriction closes, so after a finite time it is below that bound)
    from labfric.models import squeeze_rough as sr

    face = sr.self_affine_band(0.8, 2e-3, 50e-6, 0.5e-6, 10e6)
    # (the drainage's 3-D band, its 2-D spectrum made from the line spectrum, touches 3 % more than the line
    # scan's erf at P = 0.7; they agree at light load)
    assert sr.drain(face, math.sqrt(2) * 5e6, 1e-3, 50e-6).final_share == pytest.approx(0.42 / P_hi, rel=0.04)
    bound = (real_lo + real_hi * 0.42 / P_hi) / (real_hi + real_lo)
    assert real_lo / (real_hi + real_lo) < row["drained_share"] < bound
    # without drainage nothing is sealed; without a band there is no band modulus
    assert run(**common).data["points"][0]["sealed_share"] == 0.0
    assert run(results=common["results"] | {"hysteresis": _hysteresis_with_one_patch()}, storage_modulus=8e6,
               points_per_decade=0).data["points"][0]["band_modulus_Pa"] is None


def test_squeeze_out_micro_crests_are_fixed_on_the_substrate_by_default():
    # truth by hand (squeeze_out point 10): one patch at p* / 2 on the 20 um / 4 um wave has crests of
    # half-width b = 5 um at p* whose passage film sqrt(eta v 2 b / (4 p*)) reaches the rupture film
    # h_r = (2 |S| a_m^2 / p*)^(1/3) below v_c = 2 p* h_r^2 / (eta b): dry below (v_d >> v), wet above;
    # the moving frame (micro_frame = rubber) still dries part of the patch above v_c
    spreading = Result(data={"systems": [{"liquid": "water", "spreading_coefficient_mN_m": -41.88}]})
    E = 7.5e6
    p_star = math.pi * E / 0.75 * 4e-6 / 20e-6
    probe = run(results={"spreading": spreading, "hysteresis": _hysteresis_with_one_patch(200e-6, 0.5 * p_star)},
                storage_modulus=E, speeds=[1e-3], points_per_decade=0, micro_scale="sine:wavelength=20e-6,amplitude=4e-6")
    eta, a_m = probe.data["points"][0]["viscosity_Pa_s"], probe.data["points"][0]["molecule_m"]
    h_r = (2 * 41.88e-3 * a_m ** 2 / p_star) ** (1 / 3)
    v_c = 2 * p_star * h_r ** 2 / (eta * 5e-6)
    speeds = (0.8 * v_c, 1.25 * v_c)
    common = dict(results={"spreading": spreading,
                           "hysteresis": _hysteresis_with_one_patch(200e-6, 0.5 * p_star, speeds=speeds)},
                  storage_modulus=E, speeds=list(speeds), points_per_decade=0,
                  micro_scale="sine:wavelength=20e-6,amplitude=4e-6")
    fixed = run(**common)
    assert fixed.data["alpha_predicted"]["water"] == pytest.approx([1.0, 0.0], abs=1e-9)
    assert "substrate frame" in fixed.data["model_name"]
    assert fixed.data["points"][0]["crest_time_max_s"] == pytest.approx(4 * 5e-6 / speeds[0], rel=1e-9)
    moving = run(micro_frame="rubber", **common)
    assert moving.data["alpha_predicted"]["water"][1] > 0.1
    assert "travelling with the rubber" in moving.data["model_name"]
