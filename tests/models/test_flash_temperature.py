"""Frictional heating (labfric.models.flash_temperature, issue 19) against closed forms: Jaeger's
moving band source on a half-space in its low- and high-Peclet limits, the periodic array of
contacts against the isolated band, the isothermal limit at v -> 0, the divergence error and the
master curve's shift; the heat build-up's energy balance against the solver's dissipated power."""

from __future__ import annotations

import math

import numpy as np
import pytest

from labfric.models import flash_temperature as ft

K, KAPPA = 0.23, 0.23 / (1880 * 1200)   # thesis Table 17, rubber


@pytest.mark.parametrize("S", [1e-6, 1e-4, 2e-3, 0.3, 3.0, 40.0, 2e3, 1e5])
def test_band_integral_closed_form_against_quadrature(S):
    assert ft.band_integral(S) == pytest.approx(ft.band_integral_quadrature(S), rel=1e-8)


@pytest.mark.parametrize("pe", [1e3, 1e4, 1e5])
def test_jaeger_band_high_peclet_limit(pe):
    """Each surface point under the band heated for 2 l / v as a 1-D half-space:
    dT_mean = (4 q / (3 K)) sqrt(2 k l / (pi v)); the next term is O(Pe^-1/2) smaller."""
    q, l = 2e5, 1e-4
    v = 2 * KAPPA * pe / l
    exact = ft.band_mean_rise(q, l, v, K, KAPPA)
    limit = 4 * q / (3 * K) * math.sqrt(2 * KAPPA * l / (math.pi * v))
    assert exact == pytest.approx(limit, rel=2.0 / math.sqrt(pe))
    assert exact == pytest.approx(float(ft.band_mean_rise_high_peclet(q, l, v, K, KAPPA)), rel=2.0 / math.sqrt(pe))


@pytest.mark.parametrize("pe", [1e-5, 1e-4, 1e-3])
def test_jaeger_band_low_peclet_limit(pe):
    """The quasi-stationary band: dT_mean = (2 q l / (pi K)) [ln(1/Pe) + 3/2 - gamma]."""
    q, l = 50.0, 1e-4
    v = 2 * KAPPA * pe / l
    exact = ft.band_mean_rise(q, l, v, K, KAPPA)
    limit = 2 * q * l / (math.pi * K) * (math.log(1 / pe) + 1.5 - 0.5772156649015329)
    assert exact == pytest.approx(limit, rel=20 * pe)


def test_periodic_contacts_tend_to_the_isolated_band_at_high_peclet():
    """Sparse contacts (A_c/A0 = 1e-3) at Pe = 250: the periodic array's contact mean above the
    period mean is the isolated band's, less the period mean of the band's own wake
    (about 1.5 sqrt(A_c/A0) of it)."""
    phi, period, v, P = 1e-3, 0.2, 1.0, 1e4
    l = phi * period / 2
    isolated = ft.band_mean_rise(P / phi, l, v, K, KAPPA)
    periodic = float(ft.periodic_band_flash(P, phi, period, v, K, KAPPA, harmonics=200000))
    assert periodic == pytest.approx(isolated, rel=2.0 * math.sqrt(phi))
    assert periodic < isolated


def test_background_is_the_one_dimensional_flux_solution():
    """No substrate path: the time mean over t = d/v of 2 P sqrt(k t / pi) / K."""
    data = ft.ThermalData(K, KAPPA, sliding_distance=0.02)
    v = np.array([1e-3, 0.1])
    t = 0.02 / v
    assert ft.background_resistance(v, data) == pytest.approx(4 / 3 * np.sqrt(KAPPA * t / math.pi) / K, rel=1e-12)
    # a perfect substrate path in parallel takes heat away; lubricated: none at the surface
    cooled = ft.ThermalData(K, KAPPA, 205.0, 8.3e-5, None, 15.2e-3, 0.02)
    assert np.all(ft.background_resistance(v, cooled) < ft.background_resistance(v, data))
    assert np.all(ft.background_resistance(v, data, lubricated=True) == 0.0)
    # time-limited, never the steady state: below the rise the run reaches by its end, the
    # constant-flux half-space's 2 q sqrt(t / (pi K rho c)) (Carslaw & Jaeger 1959, section 2.9),
    # by the time mean's 2/3 without a substrate path
    end_of_run = 2.0 * np.sqrt(t / (math.pi * K * (K / KAPPA)))
    assert ft.background_resistance(v, data) == pytest.approx(2.0 / 3.0 * end_of_run, rel=1e-12)
    assert np.all(ft.background_resistance(v, cooled) < 2.0 / 3.0 * end_of_run)


def test_contacts_heat_divides_between_rubber_and_substrate_at_one_contact_temperature():
    """The contact is one temperature for both bodies: with the rubber path R_r = R_flash + r_rubber
    (the constriction into the contacts in series with the block's background) and the substrate
    path R_s (1/h, the substrate's static constriction into its own asperities, its band under the
    block), the contact rises by P R_r R_s / (R_r + R_s) (two resistors in parallel), the heat into
    the rubber and into the substrate add up to P; no substrate: all of P into the rubber
    (Persson 2006); a perfect sink (a huge conductivity, no interface barrier): the contact tends to
    the substrate's own rise, nearly 0."""
    v, phi, lam, P_mu = np.array([1e-4, 1e-1]), 0.1, 2e-3, 0.5
    at = lambda dTi, dTb: (np.full(v.shape, P_mu), np.full(v.shape, phi))   # noqa: E731  constant friction
    P = P_mu * 0.26e6 * v
    r_flash = ft.periodic_band_flash(1.0, phi, lam, v, K, KAPPA)
    r_rub = ft.rubber_background_resistance(v, 0.02, K, KAPPA)
    alone = ft.solve_heating(v, 0.26e6, at, lam, 1.6e-4, ft.ThermalData(K, KAPPA, sliding_distance=0.02))
    assert alone.interface_K == pytest.approx(P * (r_flash + r_rub), rel=1e-9)
    al = ft.ThermalData(K, KAPPA, 205.0, 205 / (910 * 2700), 150.0, 15.2e-3, 0.02)
    h = ft.solve_heating(v, 0.26e6, at, lam, 1.6e-4, al)
    r_s = (1 / 150.0 + np.array([ft.band_mean_rise(1.0, 15.2e-3 / 2, x, 205.0, 205 / (910 * 2700)) for x in v])
           + ft.periodic_band_flash(1.0, phi, lam, 0.0 * v, 205.0, 205 / (910 * 2700)))
    r_r = r_flash + r_rub
    assert h.interface_K == pytest.approx(P * r_r * r_s / (r_r + r_s), rel=1e-9)
    into_rubber = h.interface_K / r_r
    assert into_rubber + h.interface_K / r_s == pytest.approx(P, rel=1e-9)
    assert h.flash_K == pytest.approx(into_rubber * r_flash, rel=1e-9)
    sink = ft.solve_heating(v, 0.26e6, at, lam, 1.6e-4, ft.ThermalData(K, KAPPA, 1e6, 1e-2, None, 15.2e-3, 0.02))
    assert np.all(sink.interface_K < 1e-3 * alone.interface_K)
    # lubricated: the liquid holds the surface; the contacts' heat into the rubber, no background
    wet = ft.solve_heating(v, 0.26e6, at, lam, 1.6e-4, al, lubricated=True)
    assert wet.interface_K == pytest.approx(P * r_flash, rel=1e-9) and np.all(wet.background_K == 0)


def _shift():
    return ft.TemperatureShift(4.87, 70.25, 20.0, 2.34e3, 5.39e3, (-20.0, 60.0))


def _friction(v, shift):
    """A dry rubber whose friction rises with speed: mu = 0.5 (1 + 0.3 log10(a_T v / 1e-4))."""
    def at(dTi, dTb):
        a = 10.0 ** shift.log10_aT(20.0, dTi)
        return 0.5 * (1 + 0.3 * np.log10(a * v / 1e-4)), np.full(np.shape(v), 0.1)
    return at


def test_isothermal_limit_at_low_speed():
    shift = _shift()
    data = ft.ThermalData(K, KAPPA, 205.0, 205 / (910 * 2700), 150.0)
    v = np.array([1e-8, 1e-7, 1e-6, 1e-2])
    h = ft.solve_heating(v, 0.26e6, _friction(v, shift), 2e-3, 1.6e-4, data)
    iso = _friction(v, shift)(0.0 * v, 0.0 * v)[0]
    # the rise vanishes with the power (about v ln(1/v)); so does the friction's change
    assert h.interface_K[0] < 1e-5 and np.all(np.diff(h.interface_K) > 0)
    assert abs(h.mu[0] / iso[0] - 1) < 1e-6
    assert h.mu[-1] < iso[-1]     # heated: the rising friction is taken at a slower equivalent speed
    # the fixed point: the temperatures belong to the friction they produce
    again = ft.solve_heating(v, 0.26e6, _friction(v, shift), 2e-3, 1.6e-4, data, tolerance=1e-9)
    assert h.interface_K == pytest.approx(again.interface_K, abs=1e-3)


@pytest.mark.parametrize("beta", [0.2, -0.2])
def test_heating_changes_friction_by_its_slope_in_speed(beta):
    """mu = mu0 (a_T v / v0)^beta, taken at the contact temperature: at the fixed point the heated
    friction is exactly mu_iso a_T(dT)^beta, so it falls where friction rises with speed (beta > 0)
    and rises where it falls (beta < 0: an adhesion carried by a contact area that shrinks with
    speed, as on granite above v_c); for a small rise the share is beta ln(10) (C1/C2) dT (the WLF
    slope at the test temperature, which is T_ref here)."""
    shift = _shift()
    data = ft.ThermalData(K, KAPPA, 205.0, 205 / (910 * 2700), 150.0)
    v = np.array([1e-4, 1e-2, 0.1])

    def at(dTi, dTb):
        return 0.8 * (10.0 ** shift.log10_aT(20.0, dTi) * v / 1e-4) ** beta, np.full(v.shape, 0.1)

    h = ft.solve_heating(v, 0.26e6, at, 2e-3, 1.6e-4, data, tolerance=1e-10)
    iso = 0.8 * (v / 1e-4) ** beta
    aT = 10.0 ** shift.log10_aT(20.0, h.interface_K)
    assert h.mu == pytest.approx(iso * aT ** beta, rel=1e-8)
    assert np.all(np.sign(iso - h.mu) == np.sign(beta))
    share = 1.0 - h.mu[0] / iso[0]
    assert share == pytest.approx(beta * math.log(10.0) * 4.87 / 70.25 * h.interface_K[0], rel=0.01)


def test_divergent_heating_names_the_speed_and_last_two_temperatures():
    """A friction that grows with temperature faster than the heat leaves runs away."""
    data = ft.ThermalData(K, KAPPA)
    v = np.array([1e-3, 1.0])

    def at(dTi, dTb):
        return 0.5 * np.exp(dTi / 5.0), np.full(2, 0.1)
    with pytest.raises(ft.HeatingDiverged, match=r"v = 1 m/s .*contact temperature rise [0-9.e+]+ K, then [0-9.e+]+ K"):
        ft.solve_heating(v, 0.26e6, at, 2e-3, 1.6e-4, data)


def test_shift_law_is_the_wlf_and_arrhenius_of_the_master_curve():
    s = _shift()
    assert s.log10_aT(20.0, 0.0) == 0.0
    assert s.log10_aT(20.0, 10.0) == pytest.approx(-4.87 * 10 / 80.25)
    b_storage, b_loss = s.bT(20.0, 10.0)
    assert b_loss == pytest.approx(math.exp(5.39e3 / 8.314462618 * (1 / 293.15 - 1 / 303.15)))
    assert 1.0 < b_storage < b_loss


def test_heat_buildup_source_keeps_the_dissipated_power_and_the_steady_state():
    """The moment source (Q0/a = P, 1/a = mean depth) against the steady solution of Eq. 115 for
    the profile itself: dT(inf) = (1/K) int y q dy, by double integration of q."""
    from labfric.models.heat_buildup import source_from_profile

    y = np.linspace(0.0, 5e-3, 20001)
    q = 3e6 * (np.exp(-y / 1e-4) + 0.2 * np.exp(-y / 8e-4))   # two layers: no single exponential
    P = float(np.trapezoid(q, y))
    src = source_from_profile(y, q, P)
    assert src["Q0_W_m3"] / src["a_1_m"] == pytest.approx(P, rel=1e-12)
    flux = P - np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(y))])  # heat still to come
    dT = np.concatenate([[0.0], np.cumsum(0.5 * (flux[1:] + flux[:-1]) * np.diff(y))]) / K
    assert src["Q0_W_m3"] / (K * src["a_1_m"] ** 2) == pytest.approx(dT[-1], rel=1e-3)
    # the least-squares exponential keeps neither
    fit = source_from_profile(y[::100], q[::100], P, method="fit")
    assert abs(fit["energy_balance_error"]) > 0.1


def test_the_solvers_dissipation_profile_carries_its_dissipated_power():
    """Energy balance of the spectral solver's profile: int q dy = mu_hys sigma0 v."""
    from labfric.contact import HysteresisProblem, SineProfile, solve_hysteresis
    from labfric.models.materials import table18_series

    series = table18_series("H-CB40")
    p = HysteresisProblem(material=series, series=series, terms=[SineProfile(2e-3, 5e-5)], pressure_Pa=0.05e6,
                          speeds_m_s=[0.1], method="spectral", method_reason="test", depth_points=200)
    d = solve_hysteresis(p).data
    prof = d["dissipation_profile"][0]
    power = d["mu_hys"][0] * 0.05e6 * 0.1
    assert float(np.trapezoid(prof["q_W_m3"], prof["depth_m"])) == pytest.approx(power, rel=0.02)


# --- friction_prediction with thermal = flash: bad input and the isothermal option ----------------

def _prediction_inputs(substrate_name="aluminium multi-indenter", with_mastering=True, substrate="multi_indenter"):
    """The generator's multi-indenter (or granite) truth as results (no solver run): hysteresis,
    adhesion fit on the heated dry truth, a mastering result with the thesis' WLF (Table 8) and
    energies (Table 9)."""
    from labfric.analysis import Inputs, Result
    from labfric.plugins.adhesion import ANALYSIS as ADH
    from labfric.samplegen import tribometer as truth

    t = truth.HYSTERESIS_TRUTH[substrate]
    hys = Result(data={"speeds_m_s": list(t["speeds_m_s"]), "mu_hys": list(t["mu_hys"]),
                       "contact_area_fraction": list(t["contact_area_fraction"]),
                       "error_estimate_per_speed": [0.005] * 4, "pressure_Pa": truth.NOMINAL_PRESSURE_PA,
                       "period_m": truth.THERMAL_CONTACT_PERIOD_M[substrate], "substrate": substrate_name,
                       "temperature": {"temperature_C": 20.0}}, info={"step": "hysteresis"})
    if substrate != "multi_indenter":
        # the truth's dissipation depth as an exponential profile (its mean depth), every speed
        y = np.linspace(0.0, 20 * truth.THERMAL_DISSIPATION_DEPTH_M[substrate], 801)
        hys.data["dissipation_profile"] = [
            {"speed_m_s": float(sp), "depth_m": list(y), "q_W_m3": list(np.exp(-y / truth.THERMAL_DISSIPATION_DEPTH_M[substrate]))}
            for sp in t["speeds_m_s"]]
    v = np.array(truth.PREDICTION_SPEEDS_M_S)
    mu = truth.mu_condition_truth(substrate, "dry", v)
    dry = Result(data={"summary": [{"speed_m_s": float(a), "mu": float(b), "mu_std": 0.01 * float(b)}
                                   for a, b in zip(v, mu)], "temperature_C": 20.0},
                 info={"step": "friction_dry", "condition": "dry"})
    adh = ADH.function(Inputs(results={"hysteresis": hys, "friction_curve": dry,
                                       "prony": Result(data={"g_inf": truth.PRONY_G_INF})}), ADH.resolve_parameters({}))
    adh.info = {"step": "adhesion", "upstream": {"hysteresis": "hysteresis"}}
    results = {"hysteresis": hys, "adhesion@adhesion": adh}
    if with_mastering:
        results["mastering"] = Result(data={"wlf": {"C1": 4.87, "C2": 70.25}, "reference_temperature_C": 20.0,
                                            "activation_energy_kJ_mol": {"storage": 2.34, "loss": 5.39},
                                            "shifts": [{"temperature_C": -20.0}, {"temperature_C": 30.0}]})
    return results


def _predict(results, **params):
    from labfric.analysis import Inputs
    from labfric.plugins.friction_prediction import ANALYSIS as PRED

    return PRED.function(Inputs(results=results), PRED.resolve_parameters(params))


def test_prediction_heats_the_dry_curve_and_keeps_the_isothermal_one_beside_it():
    from labfric.samplegen import tribometer as truth

    r = _predict(_prediction_inputs())
    pts = {round(p["speed_m_s"], 6): p for p in r.data["conditions"][0]["points"]}
    assert r.data["thermal"]["model"] == "flash"
    fast, slow = pts[0.1], pts[0.0001]
    h = truth.dry_heating_truth("multi_indenter", [0.1, 1e-4])
    # the generator's heating (written from the same equations, independently) within 15 %
    assert fast["contact_temperature_rise_K"] == pytest.approx(h["interface_K"][0], rel=0.15)
    assert fast["mu_predicted"] < fast["mu_predicted_isothermal"]
    assert slow["heating_share"] < fast["heating_share"] < 0.1
    assert r.data["thermal"]["iterations_max"] >= 2
    # the measured (heated) curve is what the heated prediction reproduces
    assert fast["mu_predicted"] == pytest.approx(float(truth.mu_condition_truth("multi_indenter", "dry", 0.1)),
                                                 rel=0.02)


def test_thermal_none_and_missing_thermal_data_are_isothermal():
    iso = _predict(_prediction_inputs(), thermal="none")
    assert iso.data["thermal"]["model"] == "none"
    assert all(p["mu_predicted"] == p["mu_predicted_isothermal"] for p in iso.data["conditions"][0]["points"])
    # a substrate without thermal data: isothermal, said once
    r = _predict(_prediction_inputs(substrate_name="basalt"))
    said = [w for w in r.warnings if "thermal = flash" in w]
    assert len(said) == 1 and "substrate" in said[0] and "isothermal" in said[0]
    assert r.data["thermal"]["model"] == "none"
    # no shift law either
    r = _predict(_prediction_inputs(with_mastering=False) | {"hysteresis": _prediction_inputs()["hysteresis"]})
    assert any("no WLF shift" in w for w in r.warnings)


def test_a_contact_beyond_the_master_curves_range_is_named():
    results = _prediction_inputs()
    results["mastering"].data["shifts"] = [{"temperature_C": 10.0}, {"temperature_C": 25.0}]
    r = _predict(results)
    warned = [w for w in r.warnings if "outside the master curve's measured range" in w]
    assert warned and "10.0..25.0 degC" in warned[0]


def test_a_runaway_heating_is_an_input_error_naming_the_speed():
    from labfric.errors import InputError

    # a contact that cannot lose its heat: no substrate path, a barely conducting rubber
    with pytest.raises(InputError, match=r"dry.*v = .* m/s.*contact temperature rise .* K, then .* K"):
        _predict(_prediction_inputs(), rubber_conductivity=1e-4, sliding_distance=10.0)


def test_granite_heated_above_isothermal_by_the_contact_area_of_the_softer_rubber():
    """Granite at 0.1 m/s: the heated rubber's hysteresis falls (bulk temperature) while its contact
    area grows (A_c(a_T v), a softer rubber) and tau_s has saturated above v_c, so the dry friction
    rises above the isothermal one; prediction and generator (written independently) agree in
    both the heated and the isothermal friction."""
    from labfric.samplegen import tribometer as truth

    r = _predict(_prediction_inputs("fine granite", substrate="granite"), substrate_conductivity=2.79,
                 substrate_diffusivity=1.37e-6)
    p = {round(q["speed_m_s"], 6): q for q in r.data["conditions"][0]["points"]}[0.1]
    h = truth.dry_heating_truth("granite", [0.1])
    assert p["mu_predicted"] == pytest.approx(h["mu"][0], rel=0.02)
    assert p["mu_predicted_isothermal"] == pytest.approx(h["mu_isothermal"][0], rel=0.02)
    assert p["mu_predicted"] > 1.1 * p["mu_predicted_isothermal"]
    assert p["mu_hys"] < p["mu_hys_isothermal"] and p["mu_adh"] > p["mu_adh_isothermal"]
    assert p["contact_temperature_rise_K"] == pytest.approx(h["interface_K"][0], rel=0.1)
