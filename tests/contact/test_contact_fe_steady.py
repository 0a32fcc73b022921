"""The steady FE in the substrate's frame (labfric.contact.fe_steady) against independent truths:
Hunter's (1961) cylinder on a standard linear solid (labfric.contact.analytic.hunter_solution, the
semi-analytical solution checked in tests/contact/test_hunter_1961.py) posed as a 20 mm periodic array on
a 10 mm block (the spectral method agrees with the isolated cylinder to 0.1 % there), and full
contact on a sinusoid, whose mu is the closed form k h^2 Im K / (2 p0), K = 2 G* k / S(kH)
(Carbone & Mangialardi 2008); the refusal of a ladder that cannot reach its tolerance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from labfric.contact.analytic import StandardLinearSolid, hunter_solution
from labfric.contact.fe_steady import SteadyResolution, contact_intervals, solve_fe_steady, symmetric_positions
from labfric.contact.spectral import ViscoelasticBlock
from labfric.contact.substrates import SineProfile
from labfric.models.viscoelastic import PronySeries

G_INF, G_1, TAU = 1.0e6, 2.0e6, 1.0e-3
SLS = PronySeries.from_arrays(G_INF + G_1, [G_1 / (G_INF + G_1)], [TAU], G_INF / (G_INF + G_1))
RADIUS, LOAD, PERIOD = 2e-3, 20.0, 20e-3


def _hunter_case():
    return SineProfile(PERIOD, 6e-3, tip_radius=RADIUS), ViscoelasticBlock(SLS, 0.5, 10e-3)


def test_symmetric_mesh_is_graded_and_mirror_symmetric():
    x = symmetric_positions(1.0, 0.05, 0.01, 1.3, 0.2)
    assert x[0] == 0.0 and x[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(x + x[::-1], 1.0, atol=1e-12)        # mirror image about the centre
    sizes = np.diff(x[x.size // 2:])
    assert sizes[:5] == pytest.approx(np.full(5, sizes[0]))            # uniform over the contact
    assert (sizes[1:] / sizes[:-1] <= 1.3 + 1e-9).all() and sizes.max() <= 0.2 + 1e-12


def test_steady_fe_matches_hunter_near_the_loss_peak():
    """v tau / a0 = 0.9 (the loss peak): 12 Q2 elements across the contact, a 1/140 of the period
    (the time-domain FE on main was 47 % off at 64 elements per period here): mu within 1 % of
    Hunter's solution, the dissipation's mu within 1 % of the tangential force's."""
    profile, block = _hunter_case()
    v = 0.1
    truth = hunter_solution(StandardLinearSolid.from_shear(G_INF, G_1, TAU), RADIUS, LOAD, v).mu
    estimate = contact_intervals(profile, block, LOAD / PERIOD, v)[:3]
    state = solve_fe_steady(profile, block, LOAD / PERIOD, v, SteadyResolution.rung(12), estimate=estimate)
    assert state.mu == pytest.approx(truth, rel=1e-2)
    assert state.mu_energy == pytest.approx(state.mu, rel=1e-2)
    assert state.pressure_Pa.min() >= 0.0
    assert 0.005 < state.contact_fraction < 0.009      # about 2 a / L of the glassier contact


def test_steady_fe_full_contact_closed_form():
    """Full contact on a sinusoid, layer kH = 1, SLS at its loss peak: the whole period is the
    contact, so the mesh is uniform in x; mu within 1 % of the closed form."""
    g_inf, g_1, tau = 1.0e6, 9.0e6, 1.0e-2
    material = PronySeries.from_arrays(g_inf + g_1, [g_1 / (g_inf + g_1)], [tau], g_inf / (g_inf + g_1))
    wavelength, p0 = 2e-3, 0.3e6
    k = 2 * math.pi / wavelength
    H = 1.0 / k
    S = (math.sinh(2.0) - 2.0) / (math.cosh(2.0) + 2.0 + 1.0)
    h = 0.5 * p0 / abs(2.0 * (g_inf + g_1) * k / S)
    v = math.sqrt((g_inf + g_1) / g_inf) / tau / k
    wt = k * v * tau
    G = g_inf + g_1 * wt * wt / (1 + wt * wt) + 1j * g_1 * wt / (1 + wt * wt)
    expected = k * h * h * (2.0 * G * k / S).imag / (2 * p0)
    state = solve_fe_steady(SineProfile(wavelength, h), ViscoelasticBlock(material, 0.5, H), p0, v,
                            SteadyResolution.rung(16))
    assert state.contact_fraction == pytest.approx(1.0)
    assert state.mu == pytest.approx(expected, rel=1e-2)
    assert state.mu_energy == pytest.approx(expected, rel=1e-2)


def test_fe_ladder_that_misses_the_tolerance_refuses(monkeypatch):
    """A ladder that ends above the tolerance returns no number: InputError naming the estimate,
    the speed and the resolution it reached."""
    from labfric.contact import fe_curve, solve_hysteresis
    from labfric.contact.hysteresis import HysteresisProblem
    from labfric.errors import InputError

    monkeypatch.setattr(fe_curve, "STEADY_RUNGS", (4, 8))
    profile, block = _hunter_case()
    problem = HysteresisProblem(material=SLS, series=SLS, terms=[profile], pressure_Pa=LOAD / PERIOD,
                                speeds_m_s=[0.1], method="fe", method_reason="test", block_height_m=10e-3,
                                tolerance=1e-4)
    with pytest.raises(InputError, match=r"cannot reach the tolerance 0.0001.*v = 0.1 m/s.*8 elements across"):
        solve_hysteresis(problem)


def test_arm_integrator_exact_for_a_quadratic_strain_on_a_graded_line():
    """The arms' line recurrence (``quadratic_arm_weights`` + ``_line_solve``) against the closed
    form: a Maxwell arm dq/dx + q / ell = eps'(x) under the periodic continuous strain
    eps = (x - L/2)^2 (quadratic inside every element, a kink at the period's end) has the steady
    solution q = 2 ell (x - L/2) - 2 ell^2 + C e^(-x/ell), C = 2 ell L / (1 - e^(-L/ell)); exact at
    the Gauss points of an unevenly spaced line whether ell is much shorter or longer than h."""
    from types import SimpleNamespace

    from labfric.contact.fe_steady import _line_solve, quadratic_arm_weights

    L = 1.0
    edges = np.cumsum(np.r_[0.0, 1.0 + 0.5 * np.sin(np.arange(12))])
    edges *= L / edges[-1]
    gauss = np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
    xq = (0.5 * (edges[:-1] + edges[1:])[:, None] + 0.5 * np.diff(edges)[:, None] * gauss).ravel()
    n = xq.size
    upstream = np.roll(np.arange(n), 1)
    dx_up = xq - xq[upstream]
    dx_up[0] += L
    mesh = SimpleNamespace(lines=np.arange(n)[None, :], xq=xq, column_edges_x=edges, length_m=L, weights=np.ones(n))
    ell = np.array([0.003, 0.05, 30.0])                        # h / ell from 30 to 0.003
    stencil, weights = quadratic_arm_weights(mesh, ell)
    eps = (xq - 0.5 * L) ** 2
    r = np.einsum("ajq,jq->aq", weights, eps[stencil])[:, None, :, None]
    a = np.exp(-dx_up[None, :] / ell[:, None])
    q = _line_solve(a, r, mesh.lines)[:, 0, :, 0]
    C = 2.0 * ell * L / (-np.expm1(-L / ell))
    exact = 2.0 * ell[:, None] * (xq - 0.5 * L) - 2.0 * ell[:, None] ** 2 + C[:, None] * np.exp(-xq / ell[:, None])
    np.testing.assert_allclose(q, exact, rtol=1e-9, atol=1e-12 * L)


def test_relaxation_moments_match_quadrature():
    """The closed-form moments int e^(-t/ell) t^m dt (m = 0, 1) over [t1, t0], in the three regimes
    (interval much shorter than, like, and much longer than ell), against adaptive quadrature."""
    from scipy.integrate import quad

    from labfric.contact.fe_steady import _relaxation_moments

    for t1, t0, ell in ((0.2, 0.2 + 1e-7, 1.0), (0.1, 0.7, 0.4), (0.0, 3.0, 0.01), (1e-3, 2e-3, 1e6)):
        E0, E1 = _relaxation_moments(np.array(t0), np.array(t1), np.array(ell))
        assert float(E0) == pytest.approx(quad(lambda t: math.exp(-t / ell), t1, t0, epsabs=0, epsrel=1e-13)[0],
                                          rel=1e-10)
        assert float(E1) == pytest.approx(quad(lambda t: t * math.exp(-t / ell), t1, t0, epsabs=0,
                                               epsrel=1e-13)[0], rel=1e-10)


def test_steady_estimate_is_the_geometric_tail():
    """A ladder whose error falls geometrically, mu_k = mu* (1 - 0.1 / 3^k): the estimate of the
    last rung is its exact distance to mu* (the tail of the series); two rungs give the last
    difference; the force/dissipation gap wins when it is larger."""
    from labfric.contact.fe_curve import steady_estimate

    mu_star = 0.01
    mus = [mu_star * (1.0 - 0.1 / 3.0 ** k) for k in range(3)]
    assert steady_estimate(mus, mus[-1]) == pytest.approx(abs(mus[-1] - mu_star) / mus[-1], rel=1e-9)
    assert steady_estimate(mus[:2], mus[1]) == pytest.approx((mus[1] - mus[0]) / mus[1], rel=1e-12)
    assert steady_estimate(mus, 1.05 * mus[-1]) == pytest.approx(0.05, rel=1e-9)


def test_steady_fe_matches_hunter_at_low_speed_with_an_honest_estimate():
    """v tau / a0 = 0.009 (1 mm/s: the relaxation length v tau = 1 um, 1/14 of the element): on the
    mesh fitted to the contact (its edges on nodes) 16 elements across it are within 2 % of
    Hunter's solution (the time-domain FE on main: 47 % off), the force and the dissipation agree
    within 2 %, and the estimate from the rungs 8 and 16 is not below the true error."""
    from labfric.contact.fe_curve import steady_estimate

    profile, block = _hunter_case()
    v = 1e-3
    truth = hunter_solution(StandardLinearSolid.from_shear(G_INF, G_1, TAU), RADIUS, LOAD, v).mu
    estimate = contact_intervals(profile, block, LOAD / PERIOD, v)[:3]
    coarse, fine = (solve_fe_steady(profile, block, LOAD / PERIOD, v, SteadyResolution.rung(n), estimate=estimate)
                    for n in (8, 16))
    assert fine.mu == pytest.approx(truth, rel=2e-2)
    assert fine.mu_energy == pytest.approx(fine.mu, rel=2e-2)
    assert steady_estimate([coarse.mu, fine.mu], fine.mu_energy) >= abs(fine.mu / truth - 1.0)


def test_fitted_mesh_puts_the_contact_edges_on_nodes():
    """``fitted_positions``: one period, n equal elements between the two edges (both of them
    nodes), sizes growing by at most the growth away from them, at most h_max, mirror-symmetric
    about the contact's centre."""
    from labfric.contact.fe_steady import fitted_positions

    lo, hi, n, L = 0.31, 0.37, 12, 1.0
    x = fitted_positions(L, lo, hi, n, 1.3, 0.1)
    assert x[0] == pytest.approx(0.0, abs=1e-15) and x[-1] == pytest.approx(L)
    offset = lo - 0.5 * (L - (hi - lo))
    inside = x[(x + offset >= lo - 1e-12) & (x + offset <= hi + 1e-12)] + offset
    np.testing.assert_allclose(inside, np.linspace(lo, hi, n + 1), atol=1e-12)
    sizes = np.diff(x)
    assert sizes.max() <= 0.1 + 1e-12 and (sizes[1:] / sizes[:-1]).max() <= 1.3 + 1e-9
    np.testing.assert_allclose(sizes, sizes[::-1], atol=1e-12)
