"""heat_buildup: Eq. 117 against an independent method-of-lines solution of Eq. 115 (scipy
solve_ivp, second-order finite differences), the insulated case likewise, the steady state, the
plugin's defaults (thesis Table 17) and the IR frames of the sample data."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.sparse import diags

from labfric.analysis import Inputs, Result
from labfric.errors import InputError
from labfric.models.heat_buildup import steady_rise_K, temperature_rise_duhamel, temperature_rise_fixed

Q0, A, K, KAPPA = 8.5e6, 4726.0, 0.23, 1.16e-7   # the multi-indenter's source, the thesis' k
TIMES = [0.2, 1.0, 5.0, 20.0]
DEPTHS = [1e-4, 3e-4, 6e-4, 1.2e-3]


def _finite_differences(boundary: str):
    """dT on a uniform grid to a depth where nothing arrives by t = 20 s (12 mm), BDF in time."""
    n, depth = 4000, 12e-3
    h = depth / n
    if boundary == "fixed":
        y = h * np.arange(1, n + 1)          # unknowns y_1..y_n; dT(0) = 0
        lap = diags([1.0, -2.0, 1.0], [-1, 0, 1], shape=(n, n)).tolil()
    else:
        y = h * np.arange(0, n + 1)          # y_0 included, ghost node: dT_-1 = dT_1
        lap = diags([1.0, -2.0, 1.0], [-1, 0, 1], shape=(n + 1, n + 1)).tolil()
        lap[0, 1] = 2.0
    lap = (lap.tocsr() * (KAPPA / h**2))
    source = KAPPA / K * Q0 * np.exp(-A * y)
    sol = solve_ivp(lambda t, u: lap @ u + source, (0.0, max(TIMES)), np.zeros(len(y)), method="BDF",
                    t_eval=TIMES, jac=lap, rtol=1e-9, atol=1e-12)
    assert sol.success
    return y, sol.y


def test_closed_form_matches_finite_differences_within_1_percent():
    y, u = _finite_differences("fixed")
    for j, t in enumerate(TIMES):
        fd = np.interp(DEPTHS, y, u[:, j])
        exact = temperature_rise_fixed(np.array(DEPTHS), t, Q0, A, K, KAPPA)
        assert exact == pytest.approx(fd, rel=0.01), t
    # and the Duhamel integral of the same case, a third route, agrees with the closed form
    assert temperature_rise_duhamel(np.array(DEPTHS), 5.0, Q0, A, K, KAPPA, "fixed") == pytest.approx(
        temperature_rise_fixed(np.array(DEPTHS), 5.0, Q0, A, K, KAPPA), rel=1e-8)


def test_insulated_surface_matches_finite_differences_within_1_percent():
    y, u = _finite_differences("insulated")
    for j, t in enumerate(TIMES):
        for depth in [0.0] + DEPTHS:
            fd = float(np.interp(depth, y, u[:, j]))
            assert float(temperature_rise_duhamel(depth, t, Q0, A, K, KAPPA, "insulated")) == pytest.approx(fd, rel=0.01)


def test_steady_state_and_surface():
    assert temperature_rise_fixed(0.0, 10.0, Q0, A, K, KAPPA) == 0.0
    # the erf term decays like y / sqrt(k t): at 1e10 s it is 3e-5 of the rest
    deep_late = temperature_rise_fixed(np.array([2e-3]), 1e10, Q0, A, K, KAPPA)[0]
    assert deep_late == pytest.approx(Q0 / (K * A**2) * (1 - np.exp(-A * 2e-3)), rel=1e-3)
    assert steady_rise_K(Q0, A, K) == pytest.approx(Q0 / (K * A * A))
    with pytest.raises(InputError):
        temperature_rise_fixed(1e-3, 1.0, Q0, -1.0, K, KAPPA)


def _run(results, measurements=(), **params):
    from labfric.plugins.heat_buildup import ANALYSIS

    return ANALYSIS.function(Inputs(results=results, measurements=list(measurements)), ANALYSIS.resolve_parameters(params))


def test_plugin_defaults_from_table17_and_the_hysteresis_profile():
    hys = Result(data={"dissipation_profile": [{"speed_m_s": 0.01, "Q0_W_m3": 1e5, "a_1_m": 4000.0},
                                                {"speed_m_s": 0.1, "Q0_W_m3": Q0, "a_1_m": A}]}, info={"step": "hysteresis"})
    r = _run({"hysteresis": hys}, time=[1.0, 10.0])
    d = r.data
    assert d["conductivity_W_mK"] == 0.23 and d["diffusivity_m2_s"] == pytest.approx(0.23 / (1880 * 1200))
    assert d["Q0_W_m3"] == Q0 and d["a_1_m"] == A
    # the largest rise over depth at t = 10 s, by brute force on the closed form
    y = np.linspace(0, 3e-3, 30001)
    brute = temperature_rise_fixed(y, 10.0, Q0, A, 0.23, 0.23 / (1880 * 1200)).max()
    at10 = next(m for m in d["max_rise_K"] if m["time_s"] == 10.0)
    assert at10["delta_T_K"] == pytest.approx(brute, rel=1e-3)
    with pytest.raises(InputError, match="both Q0"):
        _run({}, Q0=1e6)


def test_plugin_reads_the_lubricated_ir_sequence(registry, samples):
    from labfric.samplegen import ir_camera as truth

    (m,) = registry.read(samples / "ir_camera_lubricated", reader="ir_camera")
    r = _run({}, [m], Q0=truth.LUBRICATED_Q0_W_M3, decay_length=1 / truth.LUBRICATED_A_1_M,
             conductivity=truth.RUBBER_CONDUCTIVITY_W_MK, diffusivity=truth.RUBBER_DIFFUSIVITY_M2_S,
             time=list(truth.LUBRICATED_TIMES_S[1:]))
    ir = r.data["ir"]
    last = truth.lubricated_field(truth.LUBRICATED_TIMES_S[-1]).max() - truth.T_WATER_C
    # hottest pixel: the truth's row maximum plus the largest of 768 noise draws (about 3 NETD)
    assert ir["max_rise_K"][-1]["delta_T_K"] == pytest.approx(last, abs=5 * truth.NETD_K)
    # the hottest row's median has no noise maximum in it: the truth within a NETD
    assert ir["max_rise_K"][-1]["row_median_K"] == pytest.approx(last, abs=truth.NETD_K)
    # lubricated: no leading/trailing difference (the field is the same along the block)
    assert abs(ir["leading_edge_K"] - ir["trailing_edge_K"]) < 4 * truth.NETD_K
    # the prediction on the pixel rows is the truth the frames were made from
    pred = {m_["time_s"]: m_["delta_T_K"] for m_ in r.data["max_rise_K"]}
    assert pred[80.0] >= last - 1e-9
    # the comparison on the camera's rows: the same source, so measured = predicted within the noise
    cmp = ir["comparison"]
    assert [c["time_s"] for c in cmp] == list(truth.LUBRICATED_TIMES_S[1:])
    assert all(abs(c["difference_K"]) < truth.NETD_K for c in cmp)
    assert ir["last_frame"]["predicted_K"] == pytest.approx(last, rel=1e-9)
    assert not any("factor 1.5" in w for w in r.warnings)


def test_lubricated_ir_truth_is_the_thesis_reported_7_K():
    """The lubricated frames' truth from the thesis' figures alone: power mu sigma0 v with its FE
    friction (Eq. 107: 0.3717, 0.26 MPa, 0.1 m/s), steady rise 7 K (section 4.6.2), K = 0.230 W/(m K),
    k = 1.16e-7 m^2/s; late in time the frames' truth approaches 7 K deep in the block."""
    from labfric.samplegen import ir_camera as truth

    power = 0.3717 * 0.26e6 * 0.1
    assert truth.LUBRICATED_Q0_W_M3 / truth.LUBRICATED_A_1_M == pytest.approx(power)
    assert steady_rise_K(truth.LUBRICATED_Q0_W_M3, truth.LUBRICATED_A_1_M, 0.230) == pytest.approx(7.0)
    assert truth.RUBBER_DIFFUSIVITY_M2_S == 1.16e-7
    # the truth's own Eq. 117 against labfric's: two codings of one closed form
    depth = (truth.HEIGHT - 1 - np.arange(truth.HEIGHT)) * truth.PIXEL_PITCH_M
    for t in (1.0, 80.0):
        mine = temperature_rise_fixed(depth, t, truth.LUBRICATED_Q0_W_M3, truth.LUBRICATED_A_1_M, 0.230, 1.16e-7)
        assert truth.lubricated_field(t)[:, 0] - truth.T_WATER_C == pytest.approx(mine, rel=1e-9, abs=1e-12)
    # deep and late (erf(y / 2 sqrt(k t)) ~ 1e-4): the steady 7 K
    assert float(truth._eq117(np.array([1e-2]), 1e10)[0]) == pytest.approx(7.0, rel=1e-3)


def test_plugin_reports_the_difference_to_the_ir_camera(registry, samples):
    """A quarter of the truth's power (the solver's friction on the macro wave alone is about a quarter
    of the thesis' FE one): the prediction on the camera's rows a quarter of the measured rise, and
    a warning that names it."""
    from labfric.samplegen import ir_camera as truth

    (m,) = registry.read(samples / "ir_camera_lubricated", reader="ir_camera")
    r = _run({}, [m], Q0=truth.LUBRICATED_Q0_W_M3 / 4, decay_length=1 / truth.LUBRICATED_A_1_M,
             conductivity=truth.RUBBER_CONDUCTIVITY_W_MK, diffusivity=truth.RUBBER_DIFFUSIVITY_M2_S, time=[80.0])
    last = r.data["ir"]["last_frame"]
    assert last["ratio"] == pytest.approx(0.25, abs=0.01)
    assert last["difference_K"] == pytest.approx(0.75 * last["measured_K"], abs=truth.NETD_K)
    assert any("25 % of the IR camera" in w for w in r.warnings)


def test_plugin_leading_and_trailing_edge_of_the_dry_sequence(registry, samples):
    from labfric.samplegen import ir_camera as truth

    (m,) = registry.read(samples / "ir_camera_sequence", reader="ir_camera")
    r = _run({}, [m], Q0=1e6, decay_length=1e-3)
    ir = r.data["ir"]
    field = truth.true_field(truth.FRAME_TIMES_S[-1]) - truth.T_AIR_C
    # the trailing edge is the image's left column, the interface its bottom row (the generator's truth)
    assert ir["trailing_edge_K"] == pytest.approx(field[-1, :2].mean(), abs=3 * truth.NETD_K)
    assert ir["leading_edge_K"] == pytest.approx(field[-1, -2:].mean(), abs=3 * truth.NETD_K)
    assert ir["trailing_edge_K"] > ir["leading_edge_K"] + 1.0
    rises = [p["delta_T_K"] for p in ir["max_rise_K"]]
    assert rises[-1] == pytest.approx(truth.max_temperature_rise_K(truth.FRAME_TIMES_S[-1]), abs=5 * truth.NETD_K)


def test_plugin_source_keeps_the_solvers_dissipated_power_and_mean_depth():
    """The moment source from a profile whose integral misses a shallow part (as on a long measured
    profile): Q0/a = mu_hys sigma0 v the solver reports; the steady rise = (1/K) int y q dy with the
    missing power at half the first depth; smooth depth profiles."""
    y = np.geomspace(1e-4, 1e-2, 60)
    q = 2e6 * np.exp(-y / 3e-4)
    mu, p0, v = 0.1, 0.26e6, 0.1
    hys = Result(data={"speeds_m_s": [v], "mu_hys": [mu], "pressure_Pa": p0,
                       "dissipation_profile": [{"speed_m_s": v, "depth_m": list(y), "q_W_m3": list(q),
                                                "Q0_W_m3": 1.0, "a_1_m": 1.0}]}, info={"step": "hysteresis"})
    d = _run({"hysteresis": hys}, time=[1.0, 100.0]).data
    power = mu * p0 * v
    assert d["power_W_m2"] == pytest.approx(power) and d["Q0_W_m3"] / d["a_1_m"] == pytest.approx(power)
    resolved = np.trapezoid(q, y)
    moment = np.trapezoid(q * y, y) + (power - resolved) * y[0] / 2
    assert d["unresolved_share"] == pytest.approx(1 - resolved / power)
    assert d["steady_rise_K"] == pytest.approx(moment / 0.23, rel=1e-9)
    assert sum(1 for p in d["profiles"] if p["time_s"] == 100.0) == 121


def test_plugin_given_mu_hys_sets_the_power_and_keeps_the_profiles_depth():
    """mu_hys given (the thesis' FE friction): Q0/a = mu_hys sigma0 v, the mean depth of the profile
    unchanged, so the steady rise Q0/(K a^2) = mu_hys sigma0 v d / K in closed form."""
    d_mean, mu_solver, mu_given, p0, v = 2e-4, 0.089, 0.3717, 0.26e6, 0.1
    y = np.linspace(0.0, 3e-3, 301)
    q = mu_solver * p0 * v / d_mean * np.exp(-y / d_mean)   # the solver's profile, its power resolved
    hys = Result(data={"speeds_m_s": [v], "mu_hys": [mu_solver], "pressure_Pa": p0,
                       "dissipation_profile": [{"speed_m_s": v, "depth_m": list(y), "q_W_m3": list(q)}]},
                 info={"step": "hysteresis"})
    d = _run({"hysteresis": hys}, mu_hys=mu_given, time=[1.0]).data
    assert d["power_source"] == "parameter mu_hys" and d["mu_hys_solver"] == mu_solver
    assert d["Q0_W_m3"] / d["a_1_m"] == pytest.approx(mu_given * p0 * v)
    # the mean depth of the sampled exponential (trapezoid, 10 um steps over 15 decay lengths)
    assert d["mean_depth_m"] == pytest.approx(d_mean, rel=1e-3)
    assert d["steady_rise_K"] == pytest.approx(mu_given * p0 * v * d_mean / 0.23, rel=1e-3)
    solver = _run({"hysteresis": hys}, time=[1.0]).data
    assert d["steady_rise_K"] / solver["steady_rise_K"] == pytest.approx(mu_given / mu_solver)
    with pytest.raises(InputError, match="mu_hys"):
        _run({"hysteresis": hys}, mu_hys=-0.1)
    with pytest.raises(InputError, match="mu_hys"):
        _run({"hysteresis": hys}, mu_hys=0.3, source_model="fit")


def test_plugin_micro_wave_under_the_local_pressure_adds_power_at_a_shallow_depth():
    """``micro``: the 20 um / 8 um wave solved at the macro contact's local pressure sigma0 / f. Its
    power per nominal area is mu_local sigma0 v; a sine of wavelength L deforms a layer ~ L / 2 pi, so
    its mean depth lies within 1/(4 q) .. 1/q (q = 2 pi / L); the steady rise under the held surface
    is (1/K) sum P_i d_i (Eq. 115 at t -> inf), so the shallow power adds only P_micro d_micro / K."""
    from labfric.models.viscoelastic import PronySeries

    f, p0, v, d_macro, mu_macro = 0.1, 0.26e6, 0.1, 1.7e-4, 0.09
    y = np.linspace(0.0, 3e-3, 301)
    q = mu_macro * p0 * v / d_macro * np.exp(-y / d_macro)
    hys = Result(data={"speeds_m_s": [v], "mu_hys": [mu_macro], "pressure_Pa": p0, "contact_area_fraction": [f],
                       "dissipation_profile": [{"speed_m_s": v, "depth_m": list(y), "q_W_m3": list(q)}]},
                 info={"step": "hysteresis"})
    prony = Result(data=PronySeries.from_table18("H-CB40").to_dict(), info={"step": "prony"})
    r = _run({"hysteresis": hys, "prony": prony}, micro="sine:wavelength=20e-6,amplitude=4e-6", time=[1.0])
    d, m = r.data, r.data["micro"]
    assert m["local_pressure_Pa"] == pytest.approx(p0 / f)
    assert d["power_W_m2"] == pytest.approx(mu_macro * p0 * v + m["mu_hys_local"] * p0 * v, rel=1e-9)
    assert d["mu_hys"] == pytest.approx(mu_macro + m["mu_hys_local"], rel=1e-9)
    wave_q = 2 * np.pi / 20e-6
    assert 0.25 / wave_q < m["mean_depth_m"] < 1.0 / wave_q
    moment = mu_macro * p0 * v * d_macro + m["power_W_m2"] * m["mean_depth_m"]
    assert d["steady_rise_K"] == pytest.approx(moment / 0.23, rel=2e-3)
    assert d["steady_rise_K"] - mu_macro * p0 * v * d_macro / 0.23 < 0.1 * d["steady_rise_K"]
    assert d["single_exponential"]["Q0_W_m3"] / d["single_exponential"]["a_1_m"] == pytest.approx(d["power_W_m2"])
    with pytest.raises(InputError, match="prony"):
        _run({"hysteresis": hys}, micro="sine:wavelength=20e-6,amplitude=4e-6")
    with pytest.raises(InputError, match="micro"):
        _run({"hysteresis": hys, "prony": prony}, micro="sine:wavelength=20e-6,amplitude=4e-6", mu_hys=0.3)
