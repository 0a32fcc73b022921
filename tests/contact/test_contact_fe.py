"""Verification of the time-domain finite-element hysteresis-friction solver (labfric.contact.fe).

Independent truths: the closed-form compliance of an elastic layer bonded to a rigid back
(Carbone & Mangialardi 2008, J. Mech. Phys. Solids 56:684, written out here), the full-contact
friction of a sinusoid mu = k h^2 Im K(kv) / (2 p0) with K = 1/C the harmonic's stiffness (for a
half-space (k h)^2 E''(kv) / (4 (1 - nu^2) p0), see labfric.contact.spectral), numerical quadrature
of a Maxwell arm's dissipation, the Karush-Kuhn-Tucker conditions of the contact problem, the
energy balance (work of the tangential force = energy dissipated in the Prony arms over a steady
period), and the steady-state spectral method (a different discretisation of the same physics,
verified in tests/contact/test_contact_spectral.py) on partial-contact cases. Coarse meshes only; the
convergence studies are in labfric/benchmarks/fe_time.py (labfric bench fe).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from labfric.contact.fe import (FEResolution, _Factorised, arm_dissipation_coefficients, build_block_mesh,
                                constrained_cg, prony_for_time_domain, solve_fe_sliding)
from labfric.contact.spectral import ShiftedModulus, ViscoelasticBlock, solve_steady_contact
from labfric.contact.substrates import SineProfile, parse_substrate
from labfric.models.viscoelastic import PronySeries
from sls_truth import G_0, G_1, G_INF, SLS, TAU, layer_S, sls_complex  # the shared SLS and closed forms


# ---------------------------------------------------------------------------------------------
# building blocks
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("nu", [0.5, 0.45])
def test_elastic_layer_compliance_of_the_mixed_elements(nu):
    """The periodic P2/P1 block (incompressible: no locking; nu = 0.45 through the bulk term) under
    the nodal loads of p = cos(kx) has the surface displacement (1 - nu)/(G k) S(kH, nu) cos(kx)."""
    wavelength, H, G = 2e-3, 0.5e-3, 1e6
    k = 2 * math.pi / wavelength
    bulk = math.inf if nu == 0.5 else 2 * G * (1 + nu) / (3 * (1 - 2 * nu))
    mesh = build_block_mesh(wavelength, H, 32, periodic=True)
    system = _Factorised(mesh, G, bulk)
    load = mesh.contact_w * np.cos(k * mesh.contact_x)
    u = system.C @ load
    amplitude = 2 * np.mean(u * np.cos(k * mesh.contact_x) * mesh.contact_w) / np.mean(mesh.contact_w)
    expected = (1 - nu) / (G * k) * layer_S(k * H, nu)
    assert amplitude == pytest.approx(expected, rel=2e-3)
    assert np.ptp(u - amplitude * np.cos(k * mesh.contact_x)) < 1e-2 * expected


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("x", [1e-7, 1e-4, 2e-3, 0.5, 5.0, 60.0])
def test_arm_dissipation_coefficients_against_quadrature(x):
    """I1 = int e^(-2t/tau), I2 = (tau/dt) int (e^(-t/tau) - e^(-2t/tau)),
    I3 = (tau/dt)^2 int (1 - e^(-t/tau))^2 over [0, dt], divided by dt, by numerical quadrature."""
    tau, dt = 1.0, x
    i1, i2, i3 = (float(v[0]) for v in arm_dissipation_coefficients(dt, np.array([tau])))
    q1 = quad(lambda t: math.exp(-2 * t / tau), 0, dt, epsabs=0, epsrel=1e-13)[0] / dt
    q2 = quad(lambda t: (tau / dt) * (math.exp(-t / tau) - math.exp(-2 * t / tau)), 0, dt,
              epsabs=0, epsrel=1e-13)[0] / dt
    q3 = quad(lambda t: ((tau / dt) * -math.expm1(-t / tau)) ** 2, 0, dt, epsabs=0, epsrel=1e-13)[0] / dt
    assert (i1, i2, i3) == pytest.approx((q1, q2, q3), rel=1e-7)


def test_constrained_cg_satisfies_the_contact_conditions():
    """KKT of min 1/2 f.C f - f.z, f >= 0, sum f = F: f >= 0, gap = C f - z - d >= 0, gap = 0 where
    f > 0 (d the Lagrange multiplier), on a compliance matrix of an elastic block."""
    mesh = build_block_mesh(2e-3, 1e-3, 16, periodic=True)
    C = _Factorised(mesh, 1e6, math.inf).C
    x = mesh.contact_x
    z = 5e-6 * np.cos(2 * math.pi * x / 2e-3) + 1e-6 * np.cos(6 * math.pi * x / 2e-3)
    total = 2.0  # N per metre: partial contact
    f, _ = constrained_cg(C, z, total, tol=1e-14)
    assert f.sum() == pytest.approx(total, rel=1e-12) and f.min() >= 0.0
    on = f > 0.0
    assert 0 < on.sum() < f.size
    gap = C @ f - z
    d = gap[on].mean()
    gap -= d
    assert np.abs(gap[on]).max() < 1e-8 * np.ptp(z)
    assert gap[~on].min() > -1e-8 * np.ptp(z)


def test_prony_for_time_domain_shift():
    """G_T(w) = G_ref(a_T w)/b_T is the Prony series with tau_i a_T and G0/b_T."""
    shifted = ShiftedModulus(SLS, log10_aT=-2.0, bT_storage=1.25, bT_loss=1.25)
    G0, g, tau, g_inf = prony_for_time_domain(shifted)
    series = PronySeries.from_arrays(G0, g, tau, g_inf)
    omega = np.logspace(0, 5, 7)
    assert np.allclose(series.complex(omega), shifted.complex(omega), rtol=1e-12)
    with pytest.raises(ValueError, match="b_T"):
        prony_for_time_domain(ShiftedModulus(SLS, 0.0, 1.0, 1.2))


# ---------------------------------------------------------------------------------------------
# full contact: the closed form
# ---------------------------------------------------------------------------------------------

def test_full_contact_sls_layer_closed_form():
    """Periodic block of height H = 1/k on z = h cos kx, SLS at speeds around the tan(delta) peak:
    mu = k h^2 Im K / (2 p0), K = 1/C, C = (1/2)/(G* k) S(kH, 1/2) (incompressible layer). The
    amplitude keeps the pressure swing h |K| at half of p0 (full contact). 16 P2 elements and 64
    steps per period: within 1 % (measured 0.2-0.3 %)."""
    wavelength, p0 = 2e-3, 0.3e6
    k = 2 * math.pi / wavelength
    H = 1.0 / k
    S = layer_S(k * H, 0.5)
    h = 0.5 * p0 / abs(1.0 / (0.5 / (G_0 * k) * S))
    block = ViscoelasticBlock(SLS, 0.5, H)
    peak = math.sqrt(G_0 / G_INF) / TAU
    for factor in (0.3, 1.0, 3.0):
        v = peak * factor / k
        K = 1.0 / (0.5 / (sls_complex(k * v) * k) * S)
        expected = k * h * h * K.imag / (2 * p0)
        state = solve_fe_sliding(SineProfile(wavelength, h), block, p0, v, FEResolution(16, 64))
        assert state.steady and state.contact_fraction == 1.0
        assert state.mu == pytest.approx(expected, rel=1e-2)
        assert state.mu_energy == pytest.approx(expected, rel=1e-2)


# ---------------------------------------------------------------------------------------------
# partial contact: energy balance and the spectral method
# ---------------------------------------------------------------------------------------------

def test_partial_contact_energy_balance_and_spectral_agreement():
    """SLS (tau = 1 s) on a sinusoid in partial contact at the speed of the largest loss: the
    dissipation summed from the Prony arm over the last steady period equals the work of the
    tangential force (0.5 %), and mu, contact area and indentation agree with the spectral
    method's steady state (2 %; measured 0.2 %)."""
    g_inf, g_1, tau = 1e6, 2e6, 1.0
    material = PronySeries.from_arrays(g_inf + g_1, [g_1 / (g_inf + g_1)], [tau], g_inf / (g_inf + g_1))
    wavelength, h = 2e-3, 1e-4
    profile = SineProfile(wavelength, h)
    p0 = 0.3 * math.pi * 4 * g_inf * h / wavelength
    v = wavelength / (2 * math.pi * tau)
    block = ViscoelasticBlock(material, 0.5, 1e-3)
    fe = solve_fe_sliding(profile, block, p0, v, FEResolution(32, 128))
    spectral = solve_steady_contact(profile, block, p0, v, 4096, tol=1e-9)
    assert fe.steady and 0.1 < fe.contact_fraction < 0.5
    assert fe.mu_energy == pytest.approx(fe.mu, rel=5e-3)
    assert fe.mu == pytest.approx(spectral.mu, rel=2e-2)
    assert fe.contact_fraction == pytest.approx(spectral.contact_fraction, rel=2e-2)
    assert fe.indentation_mean_m == pytest.approx(spectral.indentation_mean_m, rel=2e-2)


def test_multi_indenter_h_cb40_against_spectral():
    """Thesis case: H-CB40 (Table 18, 25 arms with tau from 7e-8 to 1e5 s), multi-indenter, 0.26 MPa,
    10 mm block, v = 1 cm/s. 48 elements, 192 steps per period: mu within 2 % of the spectral
    method (measured 0.9 %), energy balance within 1 %."""
    profile = parse_substrate("multi-indenter")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), 0.5, 10e-3)
    fe = solve_fe_sliding(profile, block, 0.26e6, 1e-2, FEResolution(48, 192))
    spectral = solve_steady_contact(profile, block, 0.26e6, 1e-2, 8192, tol=1e-8)
    assert fe.steady
    assert fe.mu == pytest.approx(spectral.mu, rel=2e-2)
    assert fe.mu_energy == pytest.approx(fe.mu, rel=1e-2)
    assert fe.indentation_mean_m == pytest.approx(spectral.indentation_mean_m, rel=2e-2)


def test_finite_block_split_and_energy_balance():
    """A block three periods long with free ends: the dissipation split into trailing, middle and
    leading thirds sums to the whole; the energy balance holds as for the periodic block."""
    g_inf, g_1, tau = 1e6, 2e6, 1.0
    material = PronySeries.from_arrays(g_inf + g_1, [g_1 / (g_inf + g_1)], [tau], g_inf / (g_inf + g_1))
    wavelength, h = 2e-3, 1e-4
    p0 = 0.3 * math.pi * 4 * g_inf * h / wavelength
    v = wavelength / (2 * math.pi * tau)
    block = ViscoelasticBlock(material, 0.5, 1e-3)
    state = solve_fe_sliding(SineProfile(wavelength, h), block, p0, v, FEResolution(16, 64),
                             block_length_m=3 * wavelength)
    split = state.dissipation_split
    assert split["leading"] + split["middle"] + split["trailing"] == pytest.approx(1.0, rel=1e-12)
    assert min(split["leading"], split["middle"], split["trailing"]) > 0.1
    assert split["energy_per_period_J_per_m"] == pytest.approx(state.mu_energy_per_period[-1] * p0 * 3 * wavelength
                                                                * wavelength, rel=1e-12)
    assert state.mu > 0.0 and state.mu_energy == pytest.approx(state.mu, rel=1e-2)


# ---------------------------------------------------------------------------------------------
# the analysis: method=fe and method=auto
# ---------------------------------------------------------------------------------------------

def _run(**given):
    from labfric.analysis import Inputs
    from labfric.plugins import hysteresis as plugin

    params = plugin.ANALYSIS.resolve_parameters(given, None)
    return plugin.ANALYSIS.function(Inputs(), params)


def test_analysis_method_fe_and_auto(tmp_path):
    import json

    from labfric.errors import InputError
    from labfric.measurement import jsonable
    from labfric.plugins import hysteresis as plugin

    path = tmp_path / "prony.json"
    path.write_text(json.dumps({"G0_Pa": G_0, "g_inf": G_INF / G_0, "terms": [{"g": G_1 / G_0, "tau_s": TAU}]}),
                    encoding="utf-8")
    wavelength, p0 = 2e-3, 0.3e6
    k = 2 * math.pi / wavelength
    H = 1.0 / k
    S = layer_S(k * H, 0.5)
    h = 0.5 * p0 / abs(1.0 / (0.5 / (G_0 * k) * S))
    v = math.sqrt(G_0 / G_INF) / TAU / k
    common = dict(material=str(path), substrate=f"sine:wavelength={wavelength},amplitude={h}", pressure=str(p0),
                  speeds=repr(v), block_height=repr(H), resolution="16")
    d = _run(method="fe", **common).data
    K = 1.0 / (0.5 / (sls_complex(k * v) * k) * S)
    assert d["mu_hys"][0] == pytest.approx(k * h * h * K.imag / (2 * p0), rel=1e-2)
    for key in ("speeds_m_s", "mu_hys", "contact_area_fraction", "indentation_m", "method", "wall_time_s",
                "resolution", "error_estimate", "mu_hys_energy", "energy_balance_error"):
        assert key in d
    assert d["method"] == "fe" and d["resolution"]["elements_per_period"] == 16
    assert d["error_estimate"] < 0.02 and d["energy_balance_error"] < 1e-2
    json.dumps(jsonable(_run(method="fe", **common).to_json()))

    finite = _run(block_length=repr(3 * wavelength), **common)
    assert finite.data["method"] == "fe" and "finite length" in finite.data["method_reason"]
    assert len(finite.data["dissipation_split"]) == 1
    section = plugin.report_hysteresis(finite)
    assert "fe" in section.html and "time steps" in section.html
    with pytest.raises(InputError, match="does not apply"):
        _run(block_length="0.006", method="spectral", **{k: v for k, v in common.items()})


# ---------------------------------------------------------------------------------------------
# dissipation against depth and the static indentation
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("amplitude, p0", [(2e-6, 1e6), (1e-4, 0.3e6)])
def test_dissipation_by_depth_matches_the_harmonic_field(amplitude, p0):
    """The FE's per-row x-mean dissipation density of a steady period against the spectral
    method's harmonic field (contact.spectral.dissipation_profile, itself checked against a closed
    form and its depth integral) averaged over the same rows: full and partial contact on a layer,
    2 % per row at 32 elements per period; the rows add up to the dissipated power per unit area."""
    from labfric.contact.spectral import dissipation_profile

    wavelength, H = 2e-3, 1e-3
    profile = parse_substrate(f"sine:wavelength={wavelength},amplitude={amplitude}")
    block = ViscoelasticBlock(SLS, poisson=0.5, height_m=H)
    v = wavelength / (2 * math.pi * TAU)
    fe = solve_fe_sliding(profile, block, p0, v, FEResolution(32, 128))
    spectral = solve_steady_contact(profile, block, p0, v, 1024, tol=1e-9)
    edges = np.asarray(fe.dissipation_profile["row_edges_m"])
    q = np.asarray(fe.dissipation_profile["q_W_m3"])
    assert edges[0] == 0.0 and edges[-1] == pytest.approx(H) and q.size == edges.size - 1 >= 5
    for j in range(q.size):
        y = np.linspace(edges[j], edges[j + 1], 41)
        row_mean = np.trapezoid(dissipation_profile(spectral, block, y), y) / (edges[j + 1] - edges[j])
        assert q[j] == pytest.approx(row_mean, rel=2e-2)
    assert float(q @ np.diff(edges)) == pytest.approx(fe.mu_energy * p0 * v, rel=1e-3)


def test_fe_static_indentation_matches_westergaard():
    """Load only, relaxed modulus: a layer two wavelengths high (S(4 pi) = 1 to 1e-9) follows
    Westergaard's half-space (tests/contact/test_contact_spectral.westergaard_static): indentation to 1 %,
    contact fraction to 2 % at 64 elements per period; a thin compressible layer agrees with the
    spectral static solution (the closed-form layer compliance) to the same tolerances."""
    from test_contact_spectral import westergaard_static  # tests/ is on sys.path (rootdir-less test modules)

    from labfric.contact.fe import solve_fe_static

    wavelength, h = 2e-3, 1e-4
    profile = parse_substrate(f"sine:wavelength={wavelength},amplitude={h}")
    E_star = 4 * G_INF
    p_star = westergaard_static(1.0, wavelength, h, E_star)[2]
    pressures = [r * p_star for r in (0.05, 0.2, 0.5, 0.9)]
    thick = solve_fe_static(profile, ViscoelasticBlock(SLS, poisson=0.5, height_m=2 * wavelength), pressures,
                            FEResolution(64, 256))
    for p, item in zip(pressures, thick):
        indentation, fraction, _ = westergaard_static(p, wavelength, h, E_star)
        assert item["indentation_m"] == pytest.approx(indentation, rel=1e-2)
        assert item["contact_area_fraction"] == pytest.approx(fraction, rel=2e-2)
    thin_block = ViscoelasticBlock(SLS, poisson=0.45, height_m=0.5e-3)
    thin = solve_fe_static(profile, thin_block, pressures, FEResolution(64, 256))
    for p, item in zip(pressures, thin):
        spectral = solve_steady_contact(profile, thin_block, p, 0.0, 2048, tol=1e-10)
        assert item["indentation_m"] == pytest.approx(spectral.indentation_mean_m, rel=1e-2)
        assert item["contact_area_fraction"] == pytest.approx(spectral.contact_fraction, rel=2e-2)


def test_analysis_fe_dissipation_profile_and_static(tmp_path):
    import json

    path = tmp_path / "prony.json"
    path.write_text(json.dumps({"G0_Pa": G_0, "g_inf": G_INF / G_0, "terms": [{"g": G_1 / G_0, "tau_s": TAU}]}),
                    encoding="utf-8")
    d = _run(method="fe", material=str(path), substrate="sine:wavelength=2e-3,amplitude=1e-4", pressure="0.3e6",
             speeds="0.03", block_height="1e-3", resolution="16", static="true", pressures="0.1e6,0.3e6").data
    item = d["dissipation_profile"][0]
    assert item["speed_m_s"] == 0.03 and len(item["depth_m"]) == len(item["q_W_m3"]) >= 3
    assert item["a_1_m"] > 0 and 0 < item["r_squared"] <= 1
    st = d["static_indentation"]
    assert st["pressures_Pa"] == [0.1e6, 0.3e6] and st["indentation_m"][1] > st["indentation_m"][0] > 0
