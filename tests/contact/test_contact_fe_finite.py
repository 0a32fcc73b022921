"""Verification of the finite-strain (Yeoh, Simo-type Prony) time-domain FE solver
(labfric.contact.fe_finite).

Independent truths, each derived here:
1. the Yeoh stress and tangent against finite differences of the energy W(I1b) written out
   directly (det C, tr C), and the plane-strain pure-shear nominal stress
   P = 2 (l - l^-3) W'(I1), I1 = l^2 + 1 + l^-2 (incompressible, stretches l, 1, 1/l; derived
   from W by P = dW/dl along the path; physics.md section 3, thesis Table 3);
2. stress relaxation of a homogeneous pure shear held after a ramp over one step (closed form of
   the recursive update) and after a ramp over many steps (the hereditary integral evaluated by
   scipy quadrature);
3. the small-strain limit: full contact on a small-amplitude sinusoid, mu = k h^2 Im K / (2 p0),
   K = 2 G* k / S(kH, 1/2) (Carbone & Mangialardi 2008; as tests/contact/test_contact_fe.py);
4. the energy balance of a steady period (work on the Maxwell arms = work of the contact forces
   and of the tangential force);
5. the relaxed static indentation of the multi-indenter against the linear solver at small
   pressure (where finite strain must not matter), and the direction of the finite-strain
   correction at the thesis' 0.26 MPa.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from labfric.contact.fe import FEResolution, solve_fe_sliding, solve_fe_static
from labfric.contact.fe_finite import (ProblemState, SimoArms, Yeoh, _cofactor, _voigt, assemble,
                                       build_finite_mesh, deformation_gradient, green_lagrange,
                                       pure_shear_nominal_stress, solve_fe_finite_sliding,
                                       solve_fe_finite_static, solve_prescribed, yeoh_plane_strain)
from labfric.contact.spectral import ViscoelasticBlock
from labfric.contact.substrates import SineProfile, parse_substrate
from labfric.models.viscoelastic import PronySeries
from sls_truth import G_0, G_INF, SLS, TAU, layer_S, sls_complex  # the shared SLS and closed forms

H_CB40 = Yeoh(0.580e6, 0.0525e6, 0.174e6)   # thesis Table 10, Pa


def yeoh_energy(C, y: Yeoh):
    """W of plane-strain C (..., 2, 2), C33 = 1, written out independently of the module."""
    det = C[..., 0, 0] * C[..., 1, 1] - C[..., 0, 1] * C[..., 1, 0]
    x = det ** (-1.0 / 3.0) * (C[..., 0, 0] + C[..., 1, 1] + 1.0) - 3.0
    return y.C10 * x + y.C20 * x ** 2 + y.C30 * x ** 3


def test_yeoh_stress_and_tangent_against_finite_differences():
    """S = 2 dW/dC and dS/dE = 2 dS/dC by central differences of W and S (h = 1e-6)."""
    rng = np.random.default_rng(1)
    F = np.eye(2) + 0.3 * rng.standard_normal((6, 2, 2))
    assert (np.linalg.det(F) > 0.3).all()
    S, CC, _ = yeoh_plane_strain(F, H_CB40)
    C = np.einsum("...ki,...kj->...ij", F, F)

    def S_of(Cm):
        w, v = np.linalg.eigh(Cm)
        return yeoh_plane_strain(np.einsum("...ij,...j,...kj->...ik", v, np.sqrt(w), v), H_CB40, tangent=False)[0]

    h = 1e-6
    for k in range(2):
        for l in range(2):
            dC = np.zeros((2, 2))
            dC[k, l] += h
            dC[l, k] += h
            dW = (yeoh_energy(C + dC, H_CB40) - yeoh_energy(C - dC, H_CB40)) / 2.0
            assert np.allclose(dW, np.einsum("...ij,ij->...", S, dC) / 2.0, rtol=1e-7, atol=1e-9 * H_CB40.C10 * h)
            dS = (S_of(C + dC) - S_of(C - dC)) / 2.0
            assert np.allclose(dS, np.einsum("...ijkl,kl->...ij", CC, dC / 2.0), rtol=1e-6,
                               atol=1e-8 * H_CB40.C10 * h)


def _pure_shear_patch():
    """A square block: y = 0 rollers (u_y = 0), x = 0 rollers (u_x = 0), top u_y prescribed,
    right face and top u_x free: homogeneous pure shear with the traction-free lateral face."""
    L = H = 1e-3

    def fixed(x, y, c):
        return ((np.abs(y) < 1e-12) & (c == 1)) | ((np.abs(x) < 1e-12) & (c == 0)) | ((np.abs(y - H) < 1e-12) & (c == 1))

    m = build_finite_mesh(L, H, 2, periodic=False, growth=1.0, coarsen=1e9, fixed=fixed)
    top = (np.abs(m.doflocs[1] - H) < 1e-12) & (m.dof_comp == 1)
    return m, H, top


def _nominal_stress(m, U, st, S_total):
    F = deformation_gradient(m, U, st.prescribed)
    p = np.einsum("eqb,eb->eq", m.psi, U[m.n_u + m.edofs_p])
    return np.einsum("eqiM,eqMJ->eqiJ", F, S_total) + p[..., None, None] * _cofactor(F), F


@pytest.mark.parametrize("stretch", [0.7, 1.5])
def test_homogeneous_pure_shear_reproduces_the_yeoh_stress(stretch):
    """Exactly incompressible mixed P2/P1 patch at large stretch: F = diag(1/l, l) everywhere and
    P_yy = 2 (l - l^-3) W'(l^2 + 1 + l^-2), P_xx = 0 (to 1e-9 relative)."""
    m, H, top = _pure_shear_patch()
    st = ProblemState(H_CB40, math.inf, prescribed=np.where(top, (stretch - 1.0) * H, 0.0))
    U, _ = solve_prescribed(m, st, increments=4)
    _, _, F, S = assemble(m, U, st, matrix=False)
    P, F = _nominal_stress(m, U, st, S)
    expected = pure_shear_nominal_stress(H_CB40, stretch)
    assert np.allclose(F[..., 0, 0], 1.0 / stretch, rtol=1e-10) and np.allclose(F[..., 1, 1], stretch, rtol=1e-10)
    assert np.allclose(P[..., 1, 1], expected, rtol=1e-9)
    assert np.abs(P[..., 0, 0]).max() < 1e-9 * abs(expected)


def test_step_then_hold_relaxation_closed_form():
    """Pure shear to l = 1.5 in one step of length t1, then held. The update is exact for S0
    linear in time over a step, so Q_i(t1) = g_i beta_i(t1) S0(l) and Q_i decays as
    exp(-(t - t1)/tau_i) while held: S_iso = a(t) S_W(l) with a = 1 + sum (g_i/g_inf) beta_i
    exp(-(t - t1)/tau_i), and the traction-free face makes P_yy = a(t) P_pure_shear(l)."""
    g = np.array([0.3, 0.25, 0.2])
    tau = np.array([0.05, 0.5, 5.0])
    g_inf = 1.0 - g.sum()
    m, H, top = _pure_shear_patch()
    stretch, t1 = 1.5, 0.1
    n_q = m.n_q
    arms = SimoArms(g, tau, g_inf, t1, np.zeros((n_q, 3)))
    E_old = np.zeros((n_q, 3))
    U = None
    times = [t1, t1 + 0.02, t1 + 0.2, t1 + 1.0, t1 + 6.0]
    t = 0.0
    for t_next in times:
        arms.set_step(t_next - t)
        st = ProblemState(H_CB40, math.inf, arms.factor, arms.history(), np.where(top, (stretch - 1.0) * H, 0.0))
        U, _ = solve_prescribed(m, st, U0=U, increments=4 if U is None else 1)
        _, _, F, S_W = assemble(m, U, ProblemState(H_CB40, math.inf, prescribed=st.prescribed), matrix=False)
        E = green_lagrange(F).reshape(n_q, 3)
        arms.advance(_voigt(S_W).reshape(n_q, 3), E - E_old)
        E_old = E
        t = t_next
        S_total = arms.total_stress(_voigt(S_W).reshape(n_q, 3))
        P, _ = _nominal_stress(m, U, st, np.stack([np.stack([S_total[:, 0], S_total[:, 2]], -1),
                                                   np.stack([S_total[:, 2], S_total[:, 1]], -1)], -2).reshape(S_W.shape))
        beta1 = -np.expm1(-t1 / tau) / (t1 / tau)
        a = 1.0 + float(np.sum(g / g_inf * beta1 * np.exp(-(t - t1) / tau)))
        assert np.allclose(P[..., 1, 1], a * pure_shear_nominal_stress(H_CB40, stretch), rtol=1e-9)


def test_ramp_relaxation_against_the_hereditary_integral():
    """Material point in pure shear, l(t) ramping linearly from 1 to 1.5 over 1 s, then held to
    3 s: the recursive update (the module's SimoArms with yeoh_plane_strain) against
    S_iso(t) = g_inf S0(t) + sum_i g_i [S0(t) - (1/tau_i) int_0^t exp(-(t-s)/tau_i) S0(s) ds]
    (the hereditary integral integrated by parts, S0(0) = 0), by scipy quadrature, to 1e-6."""
    g = np.array([0.4, 0.3, 0.2])
    tau = np.array([0.1, 1.0, 10.0])
    g_inf = 1.0 - g.sum()
    ramp = 1.0

    def F_at(t):
        l = 1.0 + 0.5 * min(t, ramp) / ramp
        return np.array([[1.0 / l, 0.0], [0.0, l]])

    def S0(t):
        return _voigt(yeoh_plane_strain(F_at(t)[None], H_CB40, tangent=False)[0])[0] / g_inf

    steps = 6000
    dt = 3.0 / steps
    arms = SimoArms(g, tau, g_inf, dt, np.zeros((1, 3)))
    for n in range(1, steps + 1):
        arms.advance(g_inf * S0(n * dt)[None], np.zeros((1, 3)))
        if n in (steps // 6, steps // 3, steps):
            t = n * dt
            numeric = (g_inf * S0(t) + arms.Q.sum(axis=0)[0])
            exact = g_inf * S0(t)
            for gi, ti in zip(g, tau):
                integral = np.array([quad(lambda s: math.exp(-(t - s) / ti) * S0(s)[c], 0.0, t, limit=200,
                                          points=[ramp] if t > ramp else None, epsabs=0, epsrel=1e-12)[0]
                                     for c in range(3)])
                exact = exact + gi * (S0(t) - integral / ti)
            assert np.allclose(numeric[:2], exact[:2], rtol=1e-6)


# ---------------------------------------------------------------------------------------------
# contact
# ---------------------------------------------------------------------------------------------


def full_contact_case():
    """(wavelength, p0, H, amplitude h, speed v, closed-form mu) of the small-strain full-contact
    case: a layer kH = 1 of the SLS at its loss peak (omega tau = sqrt(G_0/G_INF)) on a sinusoid
    whose pressure amplitude is half of p0, mu = k h^2 Im K/(2 p0) with K = 2 G* k / S(kH, 1/2)."""
    wavelength, p0 = 2e-3, 0.3e6
    k = 2 * math.pi / wavelength
    H = 1.0 / k
    S = layer_S(k * H, 0.5)
    h = 0.5 * p0 / abs(1.0 / (0.5 / (G_0 * k) * S))
    v = math.sqrt(G_0 / G_INF) / TAU / k
    G_star = sls_complex(k * v)
    return wavelength, p0, H, h, v, k * h * h * (1.0 / (0.5 / (G_star * k) * S)).imag / (2 * p0)


def test_small_strain_limit_full_contact_closed_form_and_energy_balance():
    """Full contact on a sinusoid of amplitude 0.57 um (strains ~1e-3), SLS at the loss peak,
    layer kH = 1, neo-Hooke: the finite-strain solver reproduces mu = k h^2 Im K/(2 p0) to 1 %
    (the linear theory's closed form) and its dissipation in the internal variables equals the
    work of the tangential force to 0.5 % (measured 0.04 % and 0.08 %)."""
    wavelength, p0, H, h, v, expected = full_contact_case()
    state = solve_fe_finite_sliding(SineProfile(wavelength, h), ViscoelasticBlock(SLS, 0.5, H), p0, v,
                                    FEResolution(16, 64))
    assert state.steady and state.contact_fraction == 1.0
    assert state.mu == pytest.approx(expected, rel=1e-2)
    assert state.mu_energy == pytest.approx(state.mu, rel=5e-3)
    assert state.mu_work == pytest.approx(state.mu, rel=5e-3)


def test_multi_indenter_static_small_pressure_matches_linear_and_finite_strain_stiffens():
    """Relaxed static indentation of the multi-indenter, 10 mm block, 32 elements per period.
    At 26 kPa (strains of a few per cent) the finite-strain neo-Hooke and Yeoh results equal the
    linear solver's (same relaxed modulus 2 C10) to 1 % (measured 0.5 %); at 0.26 MPa the Yeoh
    solid (C30 > 0 stiffens in compression and shear) indents less than the linear one, by less
    than 5 % (measured 2.4 %)."""
    profile = parse_substrate("multi-indenter")
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), 0.5, 10e-3)
    res = FEResolution(32, 128)
    pressures = [0.026e6, 0.26e6]
    linear = solve_fe_static(profile, block, pressures, res)
    yeoh = solve_fe_finite_static(profile, block, pressures, res, yeoh=Yeoh.from_table10("H-CB40"))
    assert yeoh[0]["indentation_m"] == pytest.approx(linear[0]["indentation_m"], rel=1e-2)
    ratio = yeoh[1]["indentation_m"] / linear[1]["indentation_m"]
    assert 0.95 < ratio < 1.0


def test_time_step_convergence_is_second_order():
    """The same full-contact case at 8, 16 and 32 steps per period (16 elements, spatial error
    0.09 %): the error against the closed form falls by about 4 per halving (the recursive update
    and the trapezoidal work are second order; measured 5.2 %, 1.3 %, 0.38 %)."""
    wavelength, p0, H, h, v, expected = full_contact_case()
    errors = [abs(solve_fe_finite_sliding(SineProfile(wavelength, h), ViscoelasticBlock(SLS, 0.5, H), p0, v,
                                          FEResolution(16, steps)).mu / expected - 1) for steps in (8, 16, 32)]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert errors[2] < 5e-3
    assert 1.5 < orders[0] < 2.6 and 1.5 < orders[1] < 2.6


def test_partial_contact_energy_balance_and_small_finite_strain_correction():
    """SLS (tau = 1 s) on a 2 mm sinusoid of 0.1 mm amplitude (slopes up to 0.31) in partial
    contact at the loss peak, 1 mm layer, neo-Hooke: over the last steady period the energy
    dissipated in the Prony internal variables (work on the arms, the Simo model's dissipation
    over a closed cycle) equals the work of the contact forces on the rubber and the work of the
    tangential force, to 0.5 % (measured 0.18 % and 0.25 %); the finite-strain mu stays within
    2 % of the linear solver's at this moderate slope (measured 0.1 %)."""
    g_inf, g_1, tau = 1e6, 2e6, 1.0
    material = PronySeries.from_arrays(g_inf + g_1, [g_1 / (g_inf + g_1)], [tau], g_inf / (g_inf + g_1))
    wavelength, h = 2e-3, 1e-4
    profile = SineProfile(wavelength, h)
    p0 = 0.3 * math.pi * 4 * g_inf * h / wavelength
    v = wavelength / (2 * math.pi * tau)
    block = ViscoelasticBlock(material, 0.5, 1e-3)
    finite = solve_fe_finite_sliding(profile, block, p0, v, FEResolution(32, 128))
    linear = solve_fe_sliding(profile, block, p0, v, FEResolution(32, 128))
    assert finite.steady and 0.1 < finite.contact_fraction < 0.5
    assert finite.mu_energy == pytest.approx(finite.mu, rel=5e-3)
    assert finite.mu_work == pytest.approx(finite.mu, rel=5e-3)
    assert finite.mu == pytest.approx(linear.mu, rel=2e-2)
    assert finite.contact_tensile_max < 0.05


def test_finite_block_split_and_energy_balance():
    """A block three periods long with free ends at finite strain: the dissipation split into
    trailing, middle and leading thirds sums to the whole energy of the period, every third
    dissipates, the energy balance holds to 1 % (measured 0.3 %), and mu is within 5 % of the
    linear solver's (measured -2.9 %: the free ends bulge more at finite strain)."""
    g_inf, g_1, tau = 1e6, 2e6, 1.0
    material = PronySeries.from_arrays(g_inf + g_1, [g_1 / (g_inf + g_1)], [tau], g_inf / (g_inf + g_1))
    wavelength, h = 2e-3, 1e-4
    p0 = 0.3 * math.pi * 4 * g_inf * h / wavelength
    v = wavelength / (2 * math.pi * tau)
    block = ViscoelasticBlock(material, 0.5, 1e-3)
    profile = SineProfile(wavelength, h)
    state = solve_fe_finite_sliding(profile, block, p0, v, FEResolution(16, 64), block_length_m=3 * wavelength)
    linear = solve_fe_sliding(profile, block, p0, v, FEResolution(16, 64), block_length_m=3 * wavelength)
    split = state.dissipation_split
    assert split["leading"] + split["middle"] + split["trailing"] == pytest.approx(1.0, rel=1e-12)
    assert min(split["leading"], split["middle"], split["trailing"]) > 0.1
    assert split["energy_per_period_J_per_m"] == pytest.approx(
        state.mu_energy_per_period[-1] * p0 * 3 * wavelength * wavelength, rel=1e-12)
    assert state.mu_energy == pytest.approx(state.mu, rel=1e-2)
    assert state.mu == pytest.approx(linear.mu, rel=5e-2)
