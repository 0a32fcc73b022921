"""Two length scales in the heat source (labfric.models.heat_buildup, issue 19): the superposed rise
of two exponential sources against an independent method-of-lines solution of Eq. 115 and against
the steady state (1/K) int y q dy in closed form; the micro wave's power per nominal area under the
macro contact's local pressure (mu_micro sigma0 v); the single-exponential fit of the thesis'
procedure on an exact exponential (a recovered, R^2 = 1) and on a two-term sum (power kept, R^2 < 1)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.sparse import diags

from labfric.errors import InputError
from labfric.models.heat_buildup import (micro_in_macro_contact, single_exponential_fit, summed_profile,
                                         superposed_rise)

K, KAPPA = 0.23, 1.16e-7
# a macro term (0.17 mm deep, 2.3 kW/m^2) and a micro term (3 um deep, 10 kW/m^2): the multi-indenter's scales
TERMS = [(2300.0 / 1.7e-4, 1 / 1.7e-4), (1.0e4 / 3e-6, 1 / 3e-6)]


def test_superposed_rise_matches_finite_differences_and_the_steady_moment():
    n, depth, t_end = 3000, 6e-3, 2.0
    h = depth / n
    y = h * np.arange(1, n + 1)   # dT(0) = 0: the surface held by the liquid
    lap = diags([1.0, -2.0, 1.0], [-1, 0, 1], shape=(n, n)).tocsr() * (KAPPA / h**2)
    # the micro term lies within 3 um: the cell average of its source, so the grid carries its power
    source = np.zeros(n)
    for Q0, a in TERMS:
        lo, hi = y - h / 2, y + h / 2
        source += KAPPA / K * Q0 / (a * h) * (np.exp(-a * np.maximum(lo, 0)) - np.exp(-a * hi))
    sol = solve_ivp(lambda t, u: lap @ u + source, (0.0, t_end), np.zeros(n), method="BDF", t_eval=[t_end],
                    jac=lap, rtol=1e-8, atol=1e-12)
    assert sol.success
    probe = np.array([2e-4, 5e-4, 1e-3])
    fd = np.interp(probe, y, sol.y[:, 0])
    assert superposed_rise(probe, t_end, TERMS, K, KAPPA) == pytest.approx(fd, rel=0.01)
    # steady state deep in the block: (1/K) sum P_i d_i, each scale's power at its own mean depth
    late = superposed_rise(np.array([5e-2]), 1e12, TERMS, K, KAPPA)[0]   # erf(y / 2 sqrt(k t)) ~ 1e-4
    assert late == pytest.approx((2300.0 * 1.7e-4 + 1.0e4 * 3e-6) / K, rel=1e-3)


def test_micro_wave_power_under_the_local_pressure_is_mu_micro_sigma0_v():
    f, p0, v, mu, d = 0.09, 0.26e6, 0.1, 0.385, 3e-6
    p_local = p0 / f
    y = np.linspace(0.0, 60e-6, 601)
    q_local = mu * p_local * v / d * np.exp(-y / d)       # the micro solution per local contact area
    src = micro_in_macro_contact(y, q_local, mu, p_local, f, v)
    assert src["power_W_m2"] == pytest.approx(mu * p0 * v)
    assert src["Q0_W_m3"] / src["a_1_m"] == pytest.approx(mu * p0 * v)
    assert src["mean_depth_m"] == pytest.approx(d, rel=1e-3)
    assert src["unresolved_share"] < 1e-3
    with pytest.raises(InputError, match="contact fraction"):
        micro_in_macro_contact(y, q_local, mu, p_local, 0.0, v)


def test_single_exponential_fit_recovers_an_exponential_and_keeps_the_power_of_a_sum():
    y = np.geomspace(1e-6, 5e-3, 80)
    fit = single_exponential_fit(y, 3e7 * np.exp(-5000.0 * y), power_W_m2=6000.0)
    assert fit["a_1_m"] == pytest.approx(5000.0, rel=1e-9) and fit["r_squared"] == pytest.approx(1.0, abs=1e-12)
    assert fit["fitted_Q0_W_m3"] == pytest.approx(3e7, rel=1e-9) and fit["Q0_W_m3"] == pytest.approx(6000.0 * 5000.0)
    macro = (y, TERMS[0][0] * np.exp(-TERMS[0][1] * y))
    micro = (np.geomspace(1e-8, 1e-4, 50), TERMS[1][0] * np.exp(-TERMS[1][1] * np.geomspace(1e-8, 1e-4, 50)))
    ys, qs = summed_profile([macro, micro])
    i = np.searchsorted(ys, 1e-3)          # below the micro profile's last depth: the macro term alone
    assert qs[i] == pytest.approx(TERMS[0][0] * np.exp(-TERMS[0][1] * ys[i]), rel=1e-2)
    two = single_exponential_fit(ys, qs, power_W_m2=12300.0)
    assert two["Q0_W_m3"] / two["a_1_m"] == pytest.approx(12300.0)
    assert two["r_squared"] < 0.95          # two scales are not one exponential
    assert TERMS[0][1] < two["a_1_m"]       # the fit's decay lies between the two scales'
