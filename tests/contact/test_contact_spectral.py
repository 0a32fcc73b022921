"""Verification of the steady-state periodic (spectral) hysteresis-friction solver.

Every test compares with a truth that does not come from the solver: closed-form solutions
(full-contact sinusoid, Westergaard, Hertz), a numerical transfer matrix and a finite-element model
of the layer, a time-domain simulation built on the thesis' recursive hereditary integral, a 1-D
time integration of the standard linear solid, and the thesis' own arithmetic.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import fft
from scipy.linalg import expm

from labfric.contact.spectral import (ViscoelasticBlock, layer_factor, mu_from_energy, polonsky_keer,
                                      solve_curve, solve_steady_contact)
from labfric.contact.substrates import Profile, SineProfile, parse_substrate
from labfric.models.viscoelastic import PronySeries
from sls_truth import G_0, G_1, G_INF, SLS, TAU, sls_complex, sls_loss  # the SLS, its moduli written out


class Elastic:
    """A purely elastic material: G* = G at every frequency."""

    def __init__(self, G):
        self.G = G

    def complex(self, omega):
        return np.full(np.shape(omega), self.G + 0j)


# ---------------------------------------------------------------------------------------------
# layer compliance (finite block height)
# ---------------------------------------------------------------------------------------------

def transfer_matrix_compliance(k, h, G, nu):
    """V(0)/p of a layer 0 <= y <= h loaded at y = 0 (frictionless), bonded at y = h, by
    integrating Navier's equations for exp(ikx) fields as a first-order system d/dy [U, V, sxy,
    syy] = M [...] with the matrix exponential: no closed form involved. Works with complex G, nu."""
    a = nu / (1 - nu)
    b = (1 - 2 * nu) / (2 * G * (1 - nu))
    c = 2 * G / (1 - nu)
    M = np.array([[0, -1j * k, 1 / G, 0],
                  [-1j * k * a, 0, 0, b],
                  [c * k * k, 0, 0, -1j * k * a],
                  [0, 0, -1j * k, 0]], dtype=complex)
    P = expm(M * h)
    # state(0) = [U0, V0, 0, -1] (sxy = 0, syy = -p with p = 1); U(h) = V(h) = 0
    U0, V0 = np.linalg.solve(P[:2, :2], P[:2, 3])
    return V0


@pytest.mark.parametrize("s", [5e-4, 0.05, 0.3, 1.0, 2.5, 6.0])
@pytest.mark.parametrize("nu", [0.0, 0.3, 0.45, 0.4999])
def test_layer_factor_matches_transfer_matrix(s, nu):
    k, G = 3.0, 2.0
    closed = (1 - nu) / (G * k) * layer_factor(s, nu)
    numeric = transfer_matrix_compliance(k, s / k, G, nu)
    assert closed == pytest.approx(numeric.real, rel=1e-5 if s < 1e-3 else 1e-9)


def test_layer_factor_complex_moduli_match_transfer_matrix():
    # viscoelastic (complex G*) with an elastic bulk modulus: complex nu(omega)
    K = 50e6
    for omega in (10.0, 100.0, 1e3):
        G = sls_complex(omega)
        nu = (3 * K - 2 * G) / (2 * (3 * K + G))
        k, h = 2 * math.pi / 2e-3, 0.4e-3
        closed = (1 - nu) / (G * k) * layer_factor(k * h, nu)
        assert closed == pytest.approx(transfer_matrix_compliance(k, h, G, nu), rel=1e-9)


def test_layer_factor_limits():
    # half-space: S -> 1; thin compressible layer: constrained (oedometric) compression
    # u = p h (1+nu)(1-2nu)/(E(1-nu)); thin incompressible layer: squeeze flow u = p k^2 h^3/(3G)
    # (lubrication theory with one no-slip and one shear-free face).
    assert layer_factor(40.0, 0.3) == pytest.approx(1.0, rel=1e-12)
    G, nu, k, h = 1.0, 0.3, 1.0, 1e-4
    E = 2 * G * (1 + nu)
    C = (1 - nu) / (G * k) * layer_factor(k * h, nu)
    assert C == pytest.approx(h * (1 + nu) * (1 - 2 * nu) / (E * (1 - nu)), rel=1e-6)
    C_inc = 0.5 / (G * k) * layer_factor(k * 1e-2, 0.5)
    assert C_inc == pytest.approx(k ** 2 * 1e-6 / (3 * G), rel=1e-3)


def test_layer_factor_against_finite_elements():
    """Plane-strain P2 finite elements (scikit-fem) of half a wavelength of the layer: symmetry
    planes at x = 0 and x = pi/k (u_x = 0), bonded top, load cos(kx) on the bottom."""
    from skfem import (Basis, ElementTriP2, ElementVector, FacetBasis, LinearForm, MeshTri, asm,
                       condense, solve)
    from skfem.models.elasticity import linear_elasticity

    for kH, nu in ((0.5, 0.3), (2.0, 0.45)):
        k, G = 1.0, 1.0
        H, L = kH / k, math.pi / k
        lam = 2 * G * nu / (1 - 2 * nu)
        mesh = MeshTri.init_tensor(np.linspace(0, L, 25), np.linspace(0, H, 25))
        element = ElementVector(ElementTriP2())
        basis = Basis(mesh, element, intorder=4)
        A = asm(linear_elasticity(lam, G), basis)
        bottom = FacetBasis(mesh, element, facets=mesh.facets_satisfying(lambda x: np.isclose(x[1], 0.0)),
                            intorder=6)

        @LinearForm
        def load(v, w):
            return v[1] * np.cos(k * w.x[0])

        b = asm(load, bottom)
        fixed = np.unique(np.concatenate([
            basis.get_dofs(lambda x: np.isclose(x[1], H)).all(),
            basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all("u^1"),
            basis.get_dofs(lambda x: np.isclose(x[0], L)).all("u^1")]))
        u = solve(*condense(A, b, D=fixed))
        corner = np.nonzero(np.isclose(mesh.p[0], 0.0) & np.isclose(mesh.p[1], 0.0))[0][0]
        fe = u[basis.nodal_dofs[1][corner]]
        assert (1 - nu) / (G * k) * layer_factor(kH, nu) == pytest.approx(fe, rel=2e-3)


# ---------------------------------------------------------------------------------------------
# full contact over a small-amplitude sinusoid
# ---------------------------------------------------------------------------------------------

def full_contact_speeds(wavelength):
    """Speeds whose fundamental frequency k v sweeps through the SLS's tan(delta) peak."""
    k = 2 * math.pi / wavelength
    peak = math.sqrt(G_0 / G_INF) / TAU
    return [peak * f / k for f in (0.01, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0)]


def test_full_contact_half_space_sls():
    """mu = (k h)^2 E''(kv) / (4 (1 - nu^2) p0) (derived in the module docstring of
    contact_spectral: p = p0 + (k h/2)(E*' cos kx - E*'' sin kx) on z = h cos kx); incompressible:
    E = 3G, 1 - nu^2 = 3/4, so mu = (k h)^2 G''/p0."""
    wavelength, h, p0 = 2e-3, 2e-6, 0.3e6
    k = 2 * math.pi / wavelength
    block = ViscoelasticBlock(SLS, poisson=0.5)
    profile = SineProfile(wavelength, h)
    for v in full_contact_speeds(wavelength):
        state = solve_steady_contact(profile, block, p0, v, 64)
        assert state.full_contact and state.contact_fraction == 1.0
        E_loss = 3.0 * sls_loss(k * v)
        expected = (k * h) ** 2 * E_loss / (4 * (1 - 0.25) * p0)
        assert state.mu == pytest.approx(expected, rel=1e-2)
        assert state.mu > 0.0


def test_full_contact_constant_poisson_factor():
    # compressible, nu fixed: E'' = 2 (1 + nu) G'', 1 - nu^2 in the denominator
    wavelength, h, p0, nu = 2e-3, 2e-6, 0.3e6, 0.3
    k = 2 * math.pi / wavelength
    block = ViscoelasticBlock(SLS, poisson=nu, bulk="constant_poisson")
    v = full_contact_speeds(wavelength)[3]
    state = solve_steady_contact(SineProfile(wavelength, h), block, p0, v, 64)
    expected = (k * h) ** 2 * 2 * (1 + nu) * sls_loss(k * v) / (4 * (1 - nu ** 2) * p0)
    assert state.mu == pytest.approx(expected, rel=1e-2)


@pytest.mark.parametrize("kH", [0.5, 1.0, 2.0])
def test_full_contact_finite_layer(kH):
    """A layer of height H bonded to a rigid back (Carbone & Mangialardi 2008): the harmonic's
    stiffness is K = 1/C with C = (1 - nu)/(G* k) S(kH, nu); full contact on z = h cos kx gives
    mu = k h^2 Im(K)/(2 p0). S is written out here from the paper's formula, incompressible."""
    wavelength, p0 = 2e-3, 0.3e6
    k = 2 * math.pi / wavelength
    H = kH / k
    block = ViscoelasticBlock(SLS, poisson=0.5, height_m=H)
    s = k * H
    S = (math.sinh(2 * s) - 2 * s) / (math.cosh(2 * s) + 2 * s * s + 1.0)  # nu = 1/2: 5-12/2+8/4 = 1
    speeds = full_contact_speeds(wavelength)[1:6]
    stiffness = [1.0 / (0.5 / (sls_complex(k * v) * k) * S) for v in speeds]
    h = 0.5 * p0 / max(abs(K) for K in stiffness)   # pressure swing h|K| stays below p0: full contact
    for v, K in zip(speeds, stiffness):
        expected = k * h * h * K.imag / (2 * p0)
        state = solve_steady_contact(SineProfile(wavelength, h), block, p0, v, 64)
        assert state.full_contact
        assert state.mu == pytest.approx(expected, rel=1e-2)
    # a thick block is a half-space
    thick = ViscoelasticBlock(SLS, poisson=0.5, height_m=20 * wavelength)
    v = full_contact_speeds(wavelength)[3]
    half = (k * h) ** 2 * sls_loss(k * v) / p0
    assert solve_steady_contact(SineProfile(wavelength, h), thick, p0, v, 64).mu == pytest.approx(half, rel=1e-6)


def test_full_contact_pressure_phase_from_time_integration():
    """The moving-frame sign convention, checked in the time domain: a rubber point X passing
    under the full-contact sinusoid has the prescribed displacement u(t) = h cos(k (X + v t));
    integrating the SLS law (sigma = M_inf eps + s1, ds1/dt = M1 deps/dt - s1/tau) for one
    harmonic gives its pressure history p0 + (k/2) sigma, which must equal the solver's p(X + v t)."""
    from scipy.integrate import solve_ivp

    wavelength, h, p0 = 2e-3, 2e-6, 0.3e6
    k = 2 * math.pi / wavelength
    v = full_contact_speeds(wavelength)[3]
    state = solve_steady_contact(SineProfile(wavelength, h), ViscoelasticBlock(SLS, 0.5), p0, v, 128)
    M_inf, M_1 = 4 * G_INF, 4 * G_1  # plane-strain moduli, incompressible
    period = wavelength / v
    t_end = 12 * TAU + period        # transients die out with tau

    def rhs(t, s1):
        du = -h * k * v * math.sin(k * v * t)
        return [M_1 * du - s1[0] / TAU]

    t_eval = t_end - period + np.arange(128) * (period / 128)
    sol = solve_ivp(rhs, (0.0, t_end), [0.0], t_eval=t_eval, rtol=1e-10, atol=1e-6, max_step=TAU / 20)
    sigma = M_inf * h * np.cos(k * v * t_eval) + sol.y[0]
    p_time = p0 + 0.5 * k * sigma
    # the material point X = 0 sits at x = v t: map the times onto the grid
    x = np.mod(v * t_eval, wavelength)
    p_solver = np.interp(x, state.x_m, state.pressure_Pa, period=wavelength)
    assert np.abs(p_time - p_solver).max() < 1e-3 * (p_time.max() - p_time.min())


# ---------------------------------------------------------------------------------------------
# partial contact: elastic limits and an independent time-domain solution
# ---------------------------------------------------------------------------------------------

def westergaard(x, wavelength, h, E_star, p0):
    """Westergaard (Johnson, Contact Mechanics, 13.2): p0 = p* sin^2(pi a/lambda),
    p* = pi E* h / lambda; p(x) = 2 p0 cos(pi x/lambda)/sin^2(pi a/lambda) sqrt(sin^2(pi a/lambda)
    - sin^2(pi x/lambda)) for |x| < a."""
    pstar = math.pi * E_star * h / wavelength
    a = wavelength / math.pi * math.asin(math.sqrt(p0 / pstar))
    s = np.mod(x + 0.5 * wavelength, wavelength) - 0.5 * wavelength
    sa = math.sin(math.pi * a / wavelength)
    inside = np.abs(s) < a
    p = np.zeros_like(s)
    p[inside] = (2 * p0 * np.cos(math.pi * s[inside] / wavelength) / sa ** 2
                 * np.sqrt(sa ** 2 - np.sin(math.pi * s[inside] / wavelength) ** 2))
    return 2 * a / wavelength, p


@pytest.mark.parametrize("limit", ["relaxed", "glassy"])
def test_partial_contact_elastic_limits_westergaard(limit):
    """At very low speed every harmonic sees the relaxed modulus G_inf, at very high speed the
    glassy G_0: the viscoelastic solution becomes Westergaard's elastic one."""
    wavelength, h, N = 2e-3, 20e-6, 2048
    G = G_INF if limit == "relaxed" else G_0
    E_star = 4 * G
    p0 = 0.2 * math.pi * E_star * h / wavelength
    k_max = math.pi * N / wavelength
    v = 1e-4 / (k_max * TAU) if limit == "relaxed" else 1e4 / (2 * math.pi / wavelength * TAU)
    state = solve_steady_contact(SineProfile(wavelength, h), ViscoelasticBlock(SLS, 0.5), p0, v, N)
    fraction, p_exact = westergaard(state.x_m, wavelength, h, E_star, p0)
    assert state.contact_fraction == pytest.approx(fraction, rel=5e-3)
    assert np.abs(state.pressure_Pa - p_exact).max() < 0.02 * p_exact.max()
    assert abs(state.mu) < 1e-3  # nothing is lost in either limit


class ParabolicBumps(Profile):
    """z = -x^2 / (2R) around each tip, period lambda: the Hertz line-contact geometry."""

    def __init__(self, wavelength, R):
        self.period_m, self.R = wavelength, R

    def _s(self, x):
        return np.mod(np.asarray(x, float) + 0.5 * self.period_m, self.period_m) - 0.5 * self.period_m

    def height(self, x):
        return -self._s(x) ** 2 / (2 * self.R)

    def slope(self, x):
        return -self._s(x) / self.R

    def describe(self):
        return "parabolic bumps"


def test_hertz_line_contact_on_well_separated_bumps():
    """Hertz line contact (Johnson 4.3): a = sqrt(4 P R/(pi E*)), p_max = 2 P/(pi a), P the load
    per unit length (p0 lambda); bumps 50 contact half-widths apart behave as isolated cylinders."""
    wavelength, R, N = 2e-3, 1e-3, 4096
    E_star = 4 * G_INF
    a_target = 0.02 * wavelength
    P = a_target ** 2 * math.pi * E_star / (4 * R)
    p0 = P / wavelength
    state = solve_steady_contact(ParabolicBumps(wavelength, R), ViscoelasticBlock(Elastic(G_INF), 0.5), p0, 0.0, N)
    a = 0.5 * state.contact_fraction * wavelength
    assert a == pytest.approx(a_target, rel=1e-2)
    assert state.pressure_Pa.max() == pytest.approx(2 * P / (math.pi * a_target), rel=1e-2)


def time_domain_friction(profile, G_inf, G_1, tau, p0, v, N, periods):
    """An independent solution of the same problem, marching in time in the rubber's frame: the
    substrate moves by one grid cell per step (dt = dx/v), the hereditary integral is advanced with
    the thesis' recursive update (Eq. 84) p = M_inf q + h, h <- e h + M_1 beta (q_new - q)
    (q the surface field divided by the unit-modulus compliance 2/|k|), and each step is an elastic
    contact with the effective modulus M_inf + M_1 beta. Starts from the relaxed static contact.
    Returns mu averaged over each period and the last pressure (substrate frame)."""
    x, z, slope = profile.sample(N)
    L = profile.period_m
    k = 2 * np.pi * np.arange(N // 2 + 1) / L
    unit = np.zeros(k.size)
    unit[1:] = 2.0 / k[1:]
    M_inf, M_1 = 4 * G_inf, 4 * G_1
    dt = (L / N) / v
    decay = math.exp(-dt / tau)
    beta = (1 - decay) / (dt / tau)
    M_eff = M_inf + M_1 * beta
    p, _, _ = polonsky_keer(unit / M_inf, z, p0, tol=1e-11)
    q = (p - p0) / M_inf
    hist = np.zeros(N)
    mus = []
    for m in range(1, periods * N + 1):
        rest = decay * hist - M_1 * beta * q          # p - p0 = M_eff q_new + rest
        z_eff = np.roll(z, -m) + fft.irfft(unit / M_eff * fft.rfft(rest), n=N)
        p, _, _ = polonsky_keer(unit / M_eff, z_eff, p0, p_start=p, tol=1e-9)
        q_new = (p - p0 - rest) / M_eff
        hist = decay * hist + M_1 * beta * (q_new - q)
        q = q_new
        mus.append(np.mean(p * np.roll(slope, -m)) / p0)
    return np.array(mus).reshape(periods, N).mean(axis=1), p


def test_partial_contact_matches_time_domain_simulation():
    """Viscoelastic partial contact at a speed near the loss peak: the steady periodic solution is
    the long-time limit of the transient started from rest (independent method)."""
    g_inf, g_1, tau = 1e6, 2e6, 1.0
    material = PronySeries.from_arrays(g_inf + g_1, [g_1 / (g_inf + g_1)], [tau], g_inf / (g_inf + g_1))
    wavelength, h, N = 2e-3, 1e-4, 64
    profile = SineProfile(wavelength, h)
    p0 = 0.3 * math.pi * 4 * g_inf * h / wavelength
    v = wavelength / (2 * math.pi * tau)
    mus, p_time = time_domain_friction(profile, g_inf, g_1, tau, p0, v, N, periods=5)
    state = solve_steady_contact(profile, ViscoelasticBlock(material, 0.5), p0, v, N, tol=1e-9)
    assert 0.0 < state.contact_fraction < 1.0
    assert abs(mus[-1] - mus[-2]) < 1e-3 * mus[-1]       # the transient has died out
    assert state.mu == pytest.approx(mus[-1], rel=5e-3)
    assert np.abs(state.pressure_Pa - p_time).max() < 0.01 * state.pressure_Pa.max()


# ---------------------------------------------------------------------------------------------
# direction of the friction force, energy balance, convergence
# ---------------------------------------------------------------------------------------------

def test_friction_opposes_sliding_and_pressure_sits_on_the_leading_flank():
    wavelength, h = 2e-3, 1e-4
    p0 = 0.3 * math.pi * 4 * G_INF * h / wavelength
    profile = SineProfile(wavelength, h)
    block = ViscoelasticBlock(SLS, 0.5)
    v = wavelength / (2 * math.pi) * math.sqrt(G_0 / G_INF) / TAU
    forward = solve_steady_contact(profile, block, p0, v, 512)
    backward = solve_steady_contact(profile, block, p0, -v, 512)
    s = np.mod(forward.x_m + 0.5 * wavelength, wavelength) - 0.5 * wavelength  # tip at s = 0
    centre_forward = np.sum(s * forward.pressure_Pa) / np.sum(forward.pressure_Pa)
    centre_backward = np.sum(s * backward.pressure_Pa) / np.sum(backward.pressure_Pa)
    assert forward.mu > 0.01 and backward.mu > 0.01
    # rubber moving +x meets the flank with z' > 0 (s < 0) first: the pressure leans there
    assert centre_forward < 0.0 < centre_backward
    assert backward.mu == pytest.approx(forward.mu, rel=1e-6)  # a symmetric profile


def test_energy_balance_multi_indenter():
    """Dissipation of the harmonics (sum 2 k_n (-Im C_n)|p_n|^2) against the work of the
    tangential force (mu p0 v), thesis H-CB40 on the multi-indenter: within 0.5 %."""
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), 0.5, 10e-3)
    profile = parse_substrate("multi-indenter")
    for v in (1e-4, 1e-2, 1.0):
        state = solve_steady_contact(profile, block, 0.26e6, v, 4096, tol=1e-7)
        assert state.mu > 0.0
        assert state.mu_energy == pytest.approx(state.mu, rel=5e-3)


def test_iteration_error_bound_and_contraction():
    """q = max sin(delta_n) (the proven contraction factor) and the a-posteriori bound: a solution
    to tol = 1e-3 is within 1e-3 (W-norm, w_n = 1/Re(1/C_n) = 1/(2 G'(k_n v) k_n) for an
    incompressible half-space) of one to 1e-11."""
    material = PronySeries.from_table18("H-CB40")
    block = ViscoelasticBlock(material, 0.5)
    profile = SineProfile(2e-3, 1e-3)
    v, n = 1.0, 1024
    loose = solve_steady_contact(profile, block, 0.26e6, v, n, tol=1e-3)
    tight = solve_steady_contact(profile, block, 0.26e6, v, n, tol=1e-11)
    k = 2 * math.pi * np.arange(1, n // 2) / 2e-3
    G = material.complex(k * v)
    assert loose.contraction == pytest.approx(np.max(np.sin(np.angle(G))), rel=1e-6)
    w = 1.0 / (2.0 * G.real * k)
    d = fft.rfft(loose.pressure_Pa - tight.pressure_Pa)[1:n // 2]
    ref = fft.rfft(tight.pressure_Pa)[1:n // 2]
    error = math.sqrt(np.sum(w * np.abs(d) ** 2) / np.sum(w * np.abs(ref) ** 2))
    assert error < 1e-3
    assert tight.complementarity < 1e-8
    assert abs(tight.pressure_Pa.mean() - 0.26e6) < 1e-9 * 0.26e6 and tight.pressure_Pa.min() >= 0.0
    assert tight.outer_iterations > loose.outer_iterations


def test_resolution_ladder_estimate_is_conservative():
    """The three-rung estimate bounds the true error (against an 8192-point reference)."""
    block = ViscoelasticBlock(PronySeries.from_table18("H-CB40"), 0.5, 10e-3)
    profile = parse_substrate("multi-indenter")
    speeds = [1e-3, 0.1]
    curve = solve_curve(profile, block, 0.26e6, speeds, tolerance=0.01)
    assert curve.converged and max(curve.error_estimate) <= 0.01
    for v, state, estimate in zip(speeds, curve.states, curve.error_estimate):
        reference = solve_steady_contact(profile, block, 0.26e6, v, 8192, tol=1e-8).mu
        true_error = abs(state.mu - reference) / reference
        assert true_error <= max(estimate, 1e-4)


def test_mu_from_energy_thesis_example():
    """Thesis Eq. 107: 580 mJ over 13 indentations of 2 mm at 60 N gives mu = 0.3717."""
    assert mu_from_energy(0.580, 60.0, 13, 2e-3) == pytest.approx(0.3717, abs=1e-4)


def test_sliding_cylinders_match_time_domain_simulation():
    """Hunter's problem (J. Appl. Mech. 28 (1961) 611: a rigid cylinder sliding on a standard-linear-
    solid half-space), here as a periodic array of parabolic cylinders 10 contact widths apart, at
    v tau / a = 1 where the loss is large: the spectral steady state against the independent
    time-domain simulation started from rest. (Hunter's problem itself is checked in tests/contact/test_hunter_1961.py against two independent references.)"""
    g_inf, g_1, tau = 1e6, 2e6, 1.0
    material = PronySeries.from_arrays(g_inf + g_1, [g_1 / (g_inf + g_1)], [tau], g_inf / (g_inf + g_1))
    wavelength, R, N = 2e-3, 1e-3, 128
    a = 0.05 * wavelength
    p0 = a ** 2 * math.pi * 4 * g_inf / (4 * R) / wavelength    # Hertz half-width a when relaxed
    v = a / tau
    profile = ParabolicBumps(wavelength, R)
    mus, _ = time_domain_friction(profile, g_inf, g_1, tau, p0, v, N, periods=4)
    state = solve_steady_contact(profile, ViscoelasticBlock(material, 0.5), p0, v, N, tol=1e-9)
    assert abs(mus[-1] - mus[-2]) < 1e-3 * mus[-1]
    assert state.mu > 0.0
    assert state.mu == pytest.approx(mus[-1], rel=1e-2)


# ---------------------------------------------------------------------------------------------
# substrates
# ---------------------------------------------------------------------------------------------

def test_multi_indenter_geometry():
    """Thesis 4.3.2: lambda = 2 mm, height 2 mm, tip radius 210 um. The blunted crest is a circle
    of radius R (curvature from finite differences) joined to the sinusoid with matching height
    and slope; a plain sinusoid's crest radius is lambda^2/(4 pi^2 A)."""
    from labfric.errors import InputError

    profile = parse_substrate("multi-indenter")
    R, A, lam = 210e-6, 1e-3, 2e-3
    dx = 1e-7
    for x in (0.0, 50e-6, 150e-6):
        curvature = (profile.height(x + dx) - 2 * profile.height(x) + profile.height(x - dx)) / dx ** 2
        slope = profile.slope(x)
        assert -curvature / (1 + slope ** 2) ** 1.5 == pytest.approx(1 / R, rel=1e-4)
    xt = profile.tangent_point_m
    sine = SineProfile(lam, A)
    assert profile.height(xt) == pytest.approx(sine.height(xt), rel=1e-9)
    assert profile.slope(xt * (1 - 1e-9)) == pytest.approx(sine.slope(xt), rel=1e-6)
    assert profile.top_m == pytest.approx(profile.height(0.0)) and profile.top_m < A
    assert profile.height(0.5 * lam) == pytest.approx(-A)
    assert sine.natural_tip_radius == pytest.approx(lam ** 2 / (4 * math.pi ** 2 * A))
    with pytest.raises(InputError, match="sharpened"):
        SineProfile(lam, A, tip_radius=50e-6)
    micro = parse_substrate("multi-indenter:micro=1")
    assert micro.period_m == pytest.approx(lam) and sorted(micro.wavelengths_m) == [20e-6, 2e-3]


def test_substrate_specifications():
    from labfric.errors import InputError
    from labfric.contact.substrates import MeasuredProfile, SumProfile

    two = parse_substrate("sine:wavelength=2e-3,amplitude=1e-3+sine:wavelength=5e-4,height=2e+0")
    assert isinstance(two, SumProfile) and two.period_m == pytest.approx(2e-3)
    assert two.height(0.0) == pytest.approx(1e-3 + 1.0)  # '2e+0' is a number, not a '+' join
    with pytest.raises(InputError, match="incommensurate"):
        parse_substrate("sine:wavelength=1e-3,amplitude=1e-5+sine:wavelength=0.7071067811865e-3,amplitude=1e-6")
    with pytest.raises(InputError, match="unknown option"):
        parse_substrate("sine:wavelength=1e-3,amplitude=1e-5,radius=1")
    # a measured profile: the line through the end points goes, the period is the span
    x = np.linspace(0.0, 1e-3, 101)
    z = 2e-6 * np.sin(2 * math.pi * x / 1e-3) + 5e-6 * x / 1e-3 + 1e-6
    measured = MeasuredProfile(x, z)
    assert measured.period_m == pytest.approx(1e-3)
    assert np.allclose(measured.height(x[:-1]), 2e-6 * np.sin(2 * math.pi * x[:-1] / 1e-3), atol=1e-15)
    assert not measured.exactly_periodic and measured.notes


# ---------------------------------------------------------------------------------------------
# dissipation density against depth
# ---------------------------------------------------------------------------------------------

def test_dissipation_density_full_contact_closed_form():
    """Full contact of an incompressible half-space on z = a cos kx: the surface harmonic's Airy
    function is f = (P/k^2)(1 + k y) exp(-k y), so the deviatoric stresses are
    (sxx - syy)/2 = |sxy| = p1 k y exp(-k y) (p1 = 2 |G*| k a the pressure amplitude) and the mean
    loss per volume is q(y) = 4 omega G'' k^4 a^2 y^2 exp(-2 k y), derived by hand; its integral
    (omega G'' k a^2) is the work of the pressure on the slopes, (k a)^2 G'' v."""
    from labfric.contact.spectral import dissipation_profile

    wavelength, amplitude = 2e-3, 1e-6
    k = 2 * math.pi / wavelength
    block = ViscoelasticBlock(SLS, poisson=0.5, height_m=None)
    speed = 1.0 / (k * TAU)  # omega tau = 1
    state = solve_steady_contact(parse_substrate(f"sine:wavelength={wavelength},amplitude={amplitude}"),
                                 block, 1e6, speed, 64)
    assert state.full_contact
    depths = np.array([1e-5, 1e-4, 1 / k, 5e-4, 1e-3, 2e-3])
    omega = k * speed
    truth = 4 * omega * sls_loss(omega) * k ** 4 * amplitude ** 2 * depths ** 2 * np.exp(-2 * k * depths)
    q = dissipation_profile(state, block, depths)
    np.testing.assert_allclose(q, truth, rtol=1e-6)


@pytest.mark.parametrize("height, poisson, pressure", [(None, 0.5, 0.1e6), (None, 0.45, 2e6),
                                                      (1e-3, 0.5, 0.1e6), (0.3e-3, 0.45, 2e6)])
def test_dissipation_density_integrates_to_the_dissipated_power(height, poisson, pressure):
    """Energy balance of the depth profile in partial contact: int_0^H q dy = mu_energy p0 v (the
    power the pressure puts in at the surface, the solver's own sum over harmonics) to 1 %, for a
    half-space and bonded layers, incompressible and with an elastic bulk modulus."""
    from labfric.contact.spectral import dissipation_profile

    block = ViscoelasticBlock(SLS, poisson=poisson, height_m=height)
    speed = 3 * 2e-3 / (2 * math.pi * TAU)
    state = solve_steady_contact(parse_substrate("sine:wavelength=2e-3,amplitude=1e-4"), block, pressure,
                                 speed, 512, tol=1e-9)
    assert not state.full_contact
    deepest = height or 20e-3
    y = np.linspace(0.0, deepest, 8001)
    integral = np.trapezoid(dissipation_profile(state, block, y), y)
    power = state.mu_energy * pressure * speed
    assert integral == pytest.approx(power, rel=1e-2)
    assert integral == pytest.approx(state.mu * pressure * speed, rel=1e-2)


def test_exponential_fit_recovers_an_exponential():
    from labfric.contact.spectral import exponential_fit

    y = np.logspace(-6, -2, 50)
    Q0, a, r2 = exponential_fit(y, 3e5 * np.exp(-1234.0 * y), floor=0.0)
    assert Q0 == pytest.approx(3e5, rel=1e-9) and a == pytest.approx(1234.0, rel=1e-9) and r2 == pytest.approx(1.0)


# ---------------------------------------------------------------------------------------------
# static indentation (zero speed: the relaxed modulus)
# ---------------------------------------------------------------------------------------------

def westergaard_static(mean_pressure, wavelength, amplitude, E_star):
    """Westergaard's sinusoid z = h cos(2 pi x / lambda) on an elastic half-space (Johnson,
    Contact Mechanics 1985, 13.2): p* = pi E* h / lambda, p0 = p* sin^2(psi), psi = pi a / lambda,
    contact fraction 2a/lambda; mean gap g/h = cos^2 psi + 2 sin^2 psi ln(sin psi) (the closed form
    of the rough-contact literature, e.g. Johnson, Greenwood & Higginson 1985; its limits and its
    energy are checked in test_westergaard_indentation_formula_is_consistent), so the indentation
    below the tip plane, h - g, is h (p0/p*)(1 - ln(p0/p*)) up to full contact (and h beyond)."""
    p_star = math.pi * E_star * amplitude / wavelength
    r = min(mean_pressure / p_star, 1.0)
    return amplitude * r * (1.0 - math.log(r)), 2.0 / math.pi * math.asin(math.sqrt(r)), p_star


def test_westergaard_indentation_formula_is_consistent():
    """The truth itself: its limits and its energy. The work of the mean pressure over the
    indentation from first touch to full contact, int p0 d(delta), must equal the elastic energy
    of the fully pressed sinusoid per unit area, (1/2) <p u> = p* h / 4."""
    from scipy.integrate import quad

    h, lam, E = 1e-4, 2e-3, 4e6
    p_star = westergaard_static(1.0, lam, h, E)[2]
    d_delta = lambda p: h / p_star * (-math.log(p / p_star))  # d/dp of h (p/p*)(1 - ln(p/p*))
    work = quad(lambda p: p * d_delta(p), 0.0, p_star)[0]
    assert work == pytest.approx(p_star * h / 4, rel=1e-9)
    assert westergaard_static(p_star, lam, h, E)[:2] == pytest.approx((h, 1.0))


@pytest.mark.parametrize("fraction_of_full_contact", [0.02, 0.1, 0.3, 0.6, 0.9, 0.99])
def test_static_indentation_matches_westergaard(fraction_of_full_contact):
    """Speed 0: every harmonic sees the relaxed modulus G_inf; the static indentation and contact
    fraction of a half-space follow Westergaard to 1 %."""
    lam, h = 2e-3, 1e-4
    block = ViscoelasticBlock(SLS, poisson=0.5, height_m=None)
    E_star = 2 * G_INF / (1 - 0.5)
    p_star = westergaard_static(1.0, lam, h, E_star)[2]
    pressure = fraction_of_full_contact * p_star
    state = solve_steady_contact(parse_substrate(f"sine:wavelength={lam},amplitude={h}"), block, pressure,
                                 0.0, 2048, tol=1e-10)
    indentation, fraction, _ = westergaard_static(pressure, lam, h, E_star)
    assert state.mu == pytest.approx(0.0, abs=1e-12)
    assert state.indentation_mean_m == pytest.approx(indentation, rel=1e-2)
    assert state.contact_fraction == pytest.approx(fraction, rel=1e-2)


def test_static_layer_full_contact_threshold_and_thick_limit():
    """A bonded layer of height H: full contact sets in at p0 = h / C(k) with the static layer
    compliance C = (1 - nu) S(kH, nu) / (G_inf k) (the pressure amplitude of the full-contact
    solution, closed form); a thick layer (H = 5 lambda) is Westergaard's half-space."""
    lam, h = 2e-3, 1e-4
    k = 2 * math.pi / lam
    profile = parse_substrate(f"sine:wavelength={lam},amplitude={h}")
    for H, nu in ((0.5e-3, 0.5), (0.5e-3, 0.4), (2e-3, 0.45)):
        block = ViscoelasticBlock(SLS, poisson=nu, height_m=H)
        threshold = h * G_INF * k / ((1 - nu) * float(layer_factor(k * H, nu)))
        below = solve_steady_contact(profile, block, 0.98 * threshold, 0.0, 1024, tol=1e-10)
        above = solve_steady_contact(profile, block, 1.02 * threshold, 0.0, 1024, tol=1e-10)
        assert above.full_contact and above.contact_fraction == 1.0
        assert not below.full_contact and 0.8 < below.contact_fraction < 1.0
    thick = ViscoelasticBlock(SLS, poisson=0.5, height_m=5 * lam)
    E_star = 4 * G_INF
    for r in (0.1, 0.5):
        pressure = r * westergaard_static(1.0, lam, h, E_star)[2]
        state = solve_steady_contact(profile, thick, pressure, 0.0, 2048, tol=1e-10)
        indentation, fraction, _ = westergaard_static(pressure, lam, h, E_star)
        assert state.indentation_mean_m == pytest.approx(indentation, rel=1e-2)
        assert state.contact_fraction == pytest.approx(fraction, rel=1e-2)


def test_constrained_cg_carrying_a_x_solves_the_contact_conditions():
    """The CG with A x carried through its linear steps (the default) and recomputed every step
    (exact_every=1, the plain iteration) both meet the definition of the solution, the KKT
    conditions of min 1/2 p.W p - p.z, p >= 0, mean p = p0 (gap = W p - z - d zero where p > 0, >= 0
    elsewhere), on a random self-affine profile in partial contact, and agree with each other."""
    from labfric.contact.cg import constrained_cg
    from labfric.contact.spectral import _apply

    n, p0 = 4096, 1.0
    rng = np.random.default_rng(7)
    k = np.arange(n // 2 + 1, dtype=float)
    amplitude = np.zeros_like(k)
    amplitude[1:] = k[1:] ** -1.8
    z = np.fft.irfft(amplitude * np.exp(2j * np.pi * rng.random(k.size)), n=n)
    z *= 40.0 / np.ptp(z)
    w = np.zeros_like(k)
    w[1:] = 1.0 / k[1:]
    solutions = []
    for exact_every in (16, 1):
        p, its, _ = constrained_cg(lambda f: _apply(w, f, n), z, p0 * n, tol=1e-13, max_iter=5000,
                                   exact_every=exact_every)
        assert its < 5000
        gap = _apply(w, p, n) - z
        contact = p > 0.0
        gap -= gap[contact].mean()
        scale = np.ptp(z)
        assert 0.02 < contact.mean() < 0.5                  # partial contact: the constraint is active
        assert np.abs(gap[contact]).max() < 1e-8 * scale
        assert gap[~contact].min() > -1e-8 * scale
        assert p.mean() == pytest.approx(p0, rel=1e-12) and p.min() >= 0.0
        solutions.append(p)
    assert np.abs(solutions[0] - solutions[1]).max() < 1e-7 * solutions[1].max()
